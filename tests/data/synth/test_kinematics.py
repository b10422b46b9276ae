"""Forward kinematics of the leg: the fast chain equals the rotation product; on real data
the chain reproduces the imported shank angles."""

from __future__ import annotations

import numpy as np

from anklegait.data.dataset import Dataset
from anklegait.data.rotations import rot
from anklegait.data.synth.fit import fit_tibia_offset
from anklegait.data.synth.kinematics import CHAIN_COLUMNS, offset_matrix, tibia_orientation

AXES = ("z", "x", "y", "z", "x", "y", "z")
SIGNS = (1, 1, 1, 1, 1, 1, -1)


def test_chain_equals_the_product_of_rotations():
    q = np.random.default_rng(0).uniform(-60, 60, (50, 7))
    expected = np.tile(np.eye(3), (50, 1, 1))
    for k in range(7):
        expected = expected @ rot(AXES[k], SIGNS[k] * np.deg2rad(q[:, k]))
    np.testing.assert_allclose(tibia_orientation(q), expected, atol=1e-12)
    off = (3.0, -2.0, 5.0)
    np.testing.assert_allclose(tibia_orientation(q, off), expected @ offset_matrix(off), atol=1e-12)
    per_sample = np.tile(off, (50, 1))
    np.testing.assert_allclose(
        tibia_orientation(q, per_sample), expected @ offset_matrix(off), atol=1e-12
    )


def test_chain_reproduces_the_imported_shank_angles(real_dataset: Dataset):
    for task in ("walk", "run"):
        frame = real_dataset.frame[real_dataset.frame["task"] == task]
        assert set(CHAIN_COLUMNS) <= set(frame.columns)
        _, before, after = fit_tibia_offset(frame)
        # the sagittal shank angle is what the validation compares: within 0.5 deg RMS
        assert after[0] < 0.5, f"{task}: sagittal RMS {after[0]:.2f} deg"
        assert np.all(after < 3.0), f"{task}: RMS after the offset {after}"
        assert np.all(after <= before + 1e-9)

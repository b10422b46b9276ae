"""Opt-in coupling of the synthetic walking ankle to the subject's shank offset."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from anklegait.data.synth import load_template, synthesize_cohort
from anklegait.data.synth.coupling import couple_ankle_to_shank, shank_offsets_deg

KW = {"n_subjects": 4, "speeds_mps": (1.2, 4.0), "ramps": False, "seed": 2}


def test_offsets_are_the_subject_mean_minus_the_trial_mean() -> None:
    frame = pd.DataFrame(
        {
            "subject": ["a", "a", "b", "b"],
            "trial": ["v1", "v2", "v1", "v2"],
            "shank_angle_sagittal_deg": [-20.0, -30.0, -24.0, -30.0],
        }
    )
    # trial means -22 and -30: a is +2 and 0 (mean +1), b is -2 and 0 (mean -1)
    assert shank_offsets_deg(frame).tolist() == [1.0, 1.0, -1.0, -1.0]


def test_walking_ankle_moves_by_k_times_the_offset_and_nothing_else_changes() -> None:
    plain = synthesize_cohort(**KW)
    coupled = synthesize_cohort(**KW, ankle_shank_coupling=-2.0)
    a, b = plain.frame, coupled.frame
    shift = b["ankle_angle_deg"] - a["ankle_angle_deg"]
    walk = a["trial"] == "v1.20"
    offsets = shank_offsets_deg(a)
    assert offsets[walk].abs().max() > 0.05  # the subjects do differ
    np.testing.assert_allclose(shift[walk], -2.0 * offsets[walk], atol=1e-9)
    assert shift[~walk].abs().max() < 1e-9  # 4 m/s is running: untouched
    pd.testing.assert_frame_equal(
        a.drop(columns="ankle_angle_deg"), b.drop(columns="ankle_angle_deg")
    )
    assert coupled.provenance["ankle_shank_coupling"] == -2.0
    assert "ankle_shank_coupling" not in plain.provenance


def test_a_coupling_that_is_not_finite_is_rejected() -> None:
    frame = synthesize_cohort(n_subjects=2, speeds_mps=(1.0,), ramps=False, seed=0).frame
    with pytest.raises(ValueError, match="ankle_shank_coupling"):
        couple_ankle_to_shank(frame, float("nan"), load_template())

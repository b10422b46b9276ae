"""The built-in forward kinematics against the OpenSim package, and the simple joint chain
against the full model, on the shared recordings (skipped when the data is absent)."""

from __future__ import annotations

import numpy as np
import pytest

from anklegait.data.opensim.kinematics import (
    body_poses,
    model_for,
    opensim_available,
    resolve_engine,
)
from anklegait.data.opensim.recording import coordinates_si
from anklegait.data.opensim.storage import read_storage
from anklegait.data.rotations import euler_zxy, rot, so3_log
from tests.data.opensim._opensim_synth import SHARED

CASES = {
    "gait2392": (
        "HamnerDelp2013/subject02/ik/Run_4.mot",
        "HamnerDelp2013/subject02/model/subject02_adjusted_scaled.osim",
    ),
    "rajagopal": (
        "SchreiberMoissenet2019/2014001/ik/2014001_C3_01_ik_fulltrial.mot",
        "SchreiberMoissenet2019/2014001/model/2014001_scaledModelAdjusted.osim",
    ),
}


def _need_shared() -> None:
    if not SHARED.is_dir():
        pytest.skip(f"shared data not found at {SHARED}")


def test_resolve_engine() -> None:
    assert resolve_engine("builtin") == "builtin"
    assert resolve_engine("auto") == ("opensim" if opensim_available() else "builtin")
    with pytest.raises(ValueError, match="engine must be one of"):
        resolve_engine("simbody")


@pytest.mark.parametrize("family", sorted(CASES))
def test_builtin_agrees_with_opensim_within_1_degree(family: str) -> None:
    _need_shared()
    if not opensim_available():
        pytest.skip("the opensim package is not installed")
    ik, model_file = CASES[family]
    model = model_for(SHARED / model_file)
    q = coordinates_si(read_storage(SHARED / ik), model)
    q = {k: v[::3] for k, v in q.items()}  # every third frame keeps the test quick
    bodies = ("tibia_r", "tibia_l")
    a, _ = body_poses(model, q, bodies, "builtin")
    b, _ = body_poses(model, q, bodies, "opensim")
    for body in bodies:
        err_deg = np.rad2deg(
            np.linalg.norm(so3_log(np.swapaxes(a[body].R, 1, 2) @ b[body].R), axis=1)
        )
        assert err_deg.max() < 1.0, f"{family} {body}: {err_deg.max():.2e} deg"
        assert np.abs(a[body].p - b[body].p).max() < 1e-3


def test_simple_chain_reproduces_sagittal_shank_angle(shared_import: object) -> None:
    frame = shared_import.dataset.frame  # type: ignore[attr-defined]
    d = np.deg2rad
    R = (
        rot("z", d(frame.pelvis_tilt_deg))
        @ rot("x", d(frame.pelvis_list_deg))
        @ rot("y", d(frame.pelvis_rotation_deg))
        @ rot("z", d(frame.hip_flexion_deg))
        @ rot("x", d(frame.hip_adduction_deg))
        @ rot("y", d(frame.hip_rotation_deg))
        @ rot("z", -d(frame.knee_angle_deg))
    )
    chain = np.rad2deg(euler_zxy(R))
    planes = ["shank_angle_sagittal_deg", "shank_angle_coronal_deg", "shank_angle_transverse_deg"]
    diff = chain - frame[planes].to_numpy()
    for source in frame.source.unique():
        for side in ("right", "left"):
            sel = ((frame.source == source) & (frame.side == side)).to_numpy()
            rms = np.sqrt(np.mean(diff[sel] ** 2, axis=0))
            # measured: Gait2392 exact in all planes; Rajagopal 0.2 / 1.0 / 5.4 deg (its knee
            # adds coupled ab/adduction and rotation with flexion)
            assert rms[0] < 1.0, f"{source} {side}: sagittal RMS {rms[0]:.2f} deg"
            assert rms[1] < 2.0, f"{source} {side}: coronal RMS {rms[1]:.2f} deg"
            if source == "HamnerDelp2013":  # a pure hinge knee: the chain is exact
                assert rms.max() < 0.01, f"{source} {side}: RMS {rms}"

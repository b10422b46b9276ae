"""Fixtures of the export tests: recorded samples (the shared real data), compiled models."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from numpy.typing import NDArray

from anklegait.runtime.export.toolchain import FETCH_HINT, arm_toolchain

REAL_TRIAL = ("HamnerDelp2013", "subject01", "Run_2", 2.0)


@pytest.fixture(scope="session")
def recorded(shared_opensim_session: Path) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(time_s, imu)`` of one real recording (HamnerDelp2013 subject01, 2 m/s run, right
    shank, virtual IMU from the recorded kinematics)."""
    from anklegait.data.opensim import import_trial
    from anklegait.data.schema import IMU_COLUMNS

    dataset, subject, trial, speed = REAL_TRIAL
    root = shared_opensim_session / dataset / subject
    res = import_trial(
        root / "ik" / f"{trial}.mot",
        root / "model" / f"{subject}_adjusted_scaled.osim",
        grf=root / "grf" / f"{trial}_grf.mot",
        speed_mps=speed,
        subject=subject,
        trial=trial,
        task="run",
        engine="builtin",
        sides=("right",),
        grf_right_vy="R_ground_force_vy",
        grf_left_vy="L_ground_force_vy",
    )
    frame = res.dataset.frame.sort_values("time_s")
    return frame["time_s"].to_numpy(float), frame[list(IMU_COLUMNS)].to_numpy(float)


@pytest.fixture(scope="session")
def shared_opensim_session() -> Path:
    """The shared real recordings (session scope); skips when they are not beside the repo."""
    from tests.conftest import SHARED_OPENSIM

    if not (SHARED_OPENSIM / "MANIFEST.tsv").exists():
        pytest.skip(f"shared OpenSim recordings not found at {SHARED_OPENSIM}")
    return SHARED_OPENSIM


@pytest.fixture(scope="session")
def arm_gcc() -> Path:
    """The GNU Arm toolchain's bin folder; installed by make (scripts/fetch_arm_toolchain.sh)."""
    found = arm_toolchain()
    if found is None:
        pytest.skip(f"GNU Arm toolchain not installed (make test installs it): {FETCH_HINT}")
    return found

"""Shared fixtures: a tiny hand-made dataset, the networks' toy cohort, the baselines' gait
cohort, and the shared real recordings imported once."""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd
import pytest

from anklegait.data.dataset import Dataset
from anklegait.data.schema import IMU_COLUMNS
from tests._cache import cached
from tests.models.baselines.gaitdata import SPEEDS, gait_cohort
from tests.models.models_toydata import toy_cohort

if TYPE_CHECKING:
    from anklegait.data.opensim import ImportResult

REPO = Path(__file__).resolve().parents[1]
SHARED_OPENSIM = REPO.parent / "shared" / "data" / "opensim"


def sine_trial(
    subject: str = "s1",
    trial: str = "t1",
    speed_mps: float = 1.2,
    cadence_spm: float = 55.0,
    duration_s: float = 6.0,
    rate_hz: float = 100.0,
    side: str = "right",
) -> pd.DataFrame:
    """A simple periodic 'gait': known phase, sinusoidal shank and ankle signals."""
    t = np.arange(0.0, duration_s, 1.0 / rate_hz)
    f = cadence_spm / 60.0
    cycles = f * t + 0.2
    phase = (cycles % 1.0) * 100.0
    valid = (cycles >= 1.0) & (cycles < np.floor(cycles[-1]))
    w = 2 * np.pi * cycles
    frame = pd.DataFrame(
        {
            "subject": subject,
            "trial": trial,
            "task": "walk" if speed_mps < 2 else "run",
            "side": side,
            "time_s": t,
            IMU_COLUMNS[0]: 20 * np.sin(w),
            IMU_COLUMNS[1]: 2 * np.sin(w + 0.5),
            IMU_COLUMNS[2]: 3 * np.cos(w),
            IMU_COLUMNS[3]: 20 * 2 * np.pi * f * np.cos(w),
            IMU_COLUMNS[4]: 2 * 2 * np.pi * f * np.cos(w + 0.5),
            IMU_COLUMNS[5]: -3 * 2 * np.pi * f * np.sin(w),
            "phase_pct": np.where(valid, phase, np.nan),
            "speed_mps": speed_mps,
            "ankle_angle_deg": 10 * np.sin(w + 1.0),
            "ankle_velocity_dps": 10 * 2 * np.pi * f * np.cos(w + 1.0),
            "stride_valid": valid,
        }
    )
    return frame


@pytest.fixture
def tiny_frame() -> pd.DataFrame:
    """Two subjects, two speeds each."""
    parts = [
        sine_trial("s1", "slow", 1.0, 50.0),
        sine_trial("s1", "fast", 3.0, 80.0),
        sine_trial("s2", "slow", 1.0, 52.0),
        sine_trial("s2", "fast", 3.0, 82.0, side="left"),
    ]
    return pd.concat(parts, ignore_index=True)


@pytest.fixture(scope="session")
def shared_import() -> ImportResult:
    """The shared recordings imported with the built-in engine, once: cached on disk for every
    xdist worker and later runs until the data or ``anklegait.data`` changes; skips when the
    recordings are not beside the repo."""
    if not (SHARED_OPENSIM / "MANIFEST.tsv").exists():
        pytest.skip(f"shared OpenSim recordings not found at {SHARED_OPENSIM}")
    from anklegait.data.opensim import import_manifest

    def compute() -> ImportResult:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return import_manifest(SHARED_OPENSIM, engine="builtin")

    return cached("shared-import", [SHARED_OPENSIM, REPO / "src" / "anklegait" / "data"], compute)


@pytest.fixture(scope="session")
def real_dataset(shared_import: ImportResult) -> Dataset:
    """The imported shared recordings as a dataset (see :func:`shared_import`)."""
    return shared_import.dataset


@pytest.fixture(scope="session")
def gait_train() -> Dataset:
    """Training subjects of the baseline and event-timer tests (from ``gaitdata``)."""
    return gait_cohort(["a", "b", "c"], SPEEDS, seed=1)


@pytest.fixture(scope="session")
def gait_test() -> Dataset:
    """Held-out subjects of the baseline and event-timer tests."""
    return gait_cohort(["x", "y"], SPEEDS, seed=2)


@pytest.fixture
def cohort() -> Dataset:
    """Four toy subjects at 1 and 3 m/s (the network and cross-validation tests)."""
    return toy_cohort()

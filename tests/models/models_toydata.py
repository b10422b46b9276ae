"""A tiny labelled cohort for the network tests: subjects differ in amplitude and offset."""

from __future__ import annotations

import numpy as np
import pandas as pd

from anklegait.data.dataset import Dataset
from anklegait.data.schema import IMU_COLUMNS


def toy_trial(
    subject: str,
    speed_mps: float,
    gain: float = 1.0,
    offset_deg: float = 0.0,
    duration_s: float = 6.0,
    rate_hz: float = 100.0,
    side: str = "right",
    seed: int = 0,
) -> pd.DataFrame:
    """A periodic gait whose cadence, shank amplitude and ankle depend on speed."""
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, duration_s, 1.0 / rate_hz)
    f = 0.7 + 0.25 * speed_mps
    cycles = f * t + 0.3
    w = 2 * np.pi * cycles
    amp = gain * (20 + 4 * speed_mps)
    ankle = gain * 10 * np.sin(w + 1.0) * (1 + 0.1 * speed_mps) + offset_deg
    return pd.DataFrame(
        {
            "subject": subject,
            "trial": f"v{speed_mps:g}",
            "task": "walk" if speed_mps < 2 else "run",
            "side": side,
            "time_s": t,
            IMU_COLUMNS[0]: amp * np.sin(w) + 4 * np.sin(2 * w) + rng.normal(0, 0.2, t.size),
            IMU_COLUMNS[1]: 2 * np.sin(w + 0.5),
            IMU_COLUMNS[2]: 3 * np.cos(w),
            IMU_COLUMNS[3]: 2 * np.pi * f * (amp * np.cos(w) + 8 * np.cos(2 * w)),
            IMU_COLUMNS[4]: 2 * 2 * np.pi * f * np.cos(w + 0.5),
            IMU_COLUMNS[5]: -3 * 2 * np.pi * f * np.sin(w),
            "phase_pct": (cycles % 1.0) * 100.0,
            "speed_mps": speed_mps,
            "ankle_angle_deg": ankle,
            "ankle_velocity_dps": np.gradient(ankle, t),
            "stride_valid": True,
            "source": "toy",
        }
    )


def toy_cohort(
    n_subjects: int = 4, speeds: tuple[float, ...] = (1.0, 3.0), seed: int = 0
) -> Dataset:
    """``n_subjects`` subjects x ``speeds``, seeded."""
    rng = np.random.default_rng(seed)
    parts = []
    for i in range(n_subjects):
        gain, offset = 1 + 0.1 * rng.standard_normal(), 2 * rng.standard_normal()
        for j, v in enumerate(speeds):
            parts.append(toy_trial(f"p{i}", v, gain, offset, seed=seed + 10 * i + j))
    return Dataset(pd.concat(parts, ignore_index=True), {"generator": "toy", "seed": seed})


def stand_in_real(n: int = 4) -> Dataset:
    """Synthetic subjects relabelled as a lab's recordings (walking and running): the strict
    protocol's tests need real (non-synthetic) rows."""
    from anklegait.data.synth import synthesize_cohort

    ds = synthesize_cohort(n_subjects=n, speeds_mps=(1.2, 3.0), ramps=False, seed=5)
    frame = ds.frame.assign(source="lab", subject=lambda f: "r" + f["subject"].astype(str))
    return Dataset(frame)

"""The shank-IMU signals a simulated IMU streams: a synthetic or recorded trial."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from anklegait.data.dataset import Dataset
from anklegait.data.schema import IMU_COLUMNS
from anklegait.errors import AnkleGaitError

Array = NDArray[np.float64]


@dataclass(frozen=True)
class ImuTrial:
    """Samples at ``rate_hz``: shank angles (deg) and rates (deg/s), n × 3 each, with labels.

    ``ankle_angle_deg``, ``phase_pct`` and ``speed_mps`` are the trial's ground truth (NaN
    where unlabelled), kept for the log, never sent on the wire.
    """

    name: str
    rate_hz: float
    angles_deg: Array
    rates_dps: Array
    ankle_angle_deg: Array
    phase_pct: Array
    speed_mps: Array

    def __post_init__(self) -> None:
        n = self.angles_deg.shape[0]
        if n < 2 or self.angles_deg.shape != (n, 3) or self.rates_dps.shape != (n, 3):
            raise AnkleGaitError(f"trial '{self.name}': need n x 3 angles and rates, n >= 2")
        if not (np.isfinite(self.angles_deg).all() and np.isfinite(self.rates_dps).all()):
            raise AnkleGaitError(f"trial '{self.name}': IMU signals must be finite")
        if not self.rate_hz > 0:
            raise AnkleGaitError(f"trial '{self.name}': rate_hz must be > 0")

    @property
    def n(self) -> int:
        """Number of samples."""
        return int(self.angles_deg.shape[0])

    def labels(self) -> Array:
        """``(n, 4)``: phase (%), speed (m/s), ankle angle (deg) and its forward-difference
        velocity (deg/s, the trial repeating): what a label-replay estimator plays back."""
        vel = (np.roll(self.ankle_angle_deg, -1) - self.ankle_angle_deg) * self.rate_hz
        return np.column_stack([self.phase_pct, self.speed_mps, self.ankle_angle_deg, vel])

    def index_at(self, t_s: float) -> int:
        """Sample index at time ``t_s`` (the trial repeats)."""
        return int(t_s * self.rate_hz) % self.n


def trial_from_frame(frame: object, name: str) -> ImuTrial:
    """An :class:`ImuTrial` from one trial's rows of a dataset frame."""
    import pandas as pd

    assert isinstance(frame, pd.DataFrame)
    t = frame["time_s"].to_numpy(float)
    rate = float(np.round(1.0 / np.median(np.diff(t)))) if t.size > 1 else 100.0
    cols = frame[list(IMU_COLUMNS)].to_numpy(float)
    return ImuTrial(
        name,
        rate,
        cols[:, :3].copy(),
        cols[:, 3:].copy(),
        frame["ankle_angle_deg"].to_numpy(float),
        frame["phase_pct"].to_numpy(float),
        frame["speed_mps"].to_numpy(float),
    )


def first_trial(dataset: Dataset) -> ImuTrial:
    """The first trial of a dataset (e.g. a recorded one read with ``read_dataset``)."""
    for key, rows in dataset.trials():
        return trial_from_frame(rows, "/".join(key))
    raise AnkleGaitError("dataset: has no trials")


def synthetic_trial(speed_mps: float, duration_s: float, seed: int = 0) -> ImuTrial:
    """One constant-speed synthetic trial of the default cohort generator (100 Hz)."""
    from anklegait.data.synth import synthesize_cohort

    if not 0.3 <= speed_mps <= 6.0:
        raise AnkleGaitError(f"--speed: {speed_mps} m/s is outside 0.3-6.0 m/s")
    ds = synthesize_cohort(
        n_subjects=1,
        speeds_mps=(speed_mps,),
        ramps=False,
        duration_s=max(duration_s, 2.0),
        seed=seed,
    )
    trial = first_trial(ds)
    return ImuTrial(f"synthetic v{speed_mps:.2f} seed {seed}", *list(trial.__dict__.values())[1:])

"""High level: the gait estimator behind a small streaming interface.

``update(imu_row) -> GaitEstimate`` once per IMU sample (100 Hz). With a trained model the
real-time estimator of ``anklegait.runtime`` runs through :class:`RuntimeEstimator`; without
one :class:`LabelReplayEstimator` stands in: it replays the trial's recorded labels with a
stated delay and a smooth Gaussian error (seeded).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, NamedTuple, Protocol

import numpy as np
from numpy.typing import NDArray
from scipy.signal import lfilter

from anklegait.errors import AnkleGaitError

Array = NDArray[np.float64]


class EstimatorError(AnkleGaitError):
    """The estimator cannot run on this input."""


class GaitEstimate(NamedTuple):
    """One estimate: gait phase (%), speed (m/s), ankle angle (deg) and velocity (deg/s)."""

    phase_pct: float
    speed_mps: float
    ankle_angle_deg: float
    ankle_velocity_dps: float


class StreamingEstimator(Protocol):
    """What the middle level needs from the high level."""

    name: str

    def reset(self) -> None:
        """Forget the history."""

    def update(self, imu_row: Array) -> GaitEstimate:
        """One IMU sample (the six shank signals) in, one estimate out."""


class LabelReplayEstimator:
    """Stand-in estimator: the recorded labels, delayed by ``delay_s`` with Gaussian noise.

    Defaults: 20 ms delay (two samples at 100 Hz: one IMU frame + one network evaluation on
    the STM32), angle error 1° and velocity error 10 °/s (sd), low-pass filtered with a
    ``noise_time_constant_s`` of 50 ms (a network's error wanders smoothly with its smooth
    IMU inputs; white noise at 100 Hz would not) — ASSUMPTIONS of a good estimator, well
    below the seed's 5° / 53 °/s RMSE, so that the field test isolates the actuator.
    """

    name = "label replay"

    def __init__(
        self,
        labels: Array,
        rate_hz: float = 100.0,
        delay_s: float = 0.02,
        angle_noise_deg: float = 1.0,
        velocity_noise_dps: float = 10.0,
        seed: int = 0,
        noise_time_constant_s: float = 0.05,
    ) -> None:
        self.noise_time_constant_s = noise_time_constant_s
        self.labels = labels
        self.rate_hz = rate_hz
        self.delay_s = delay_s
        self.angle_noise_deg = angle_noise_deg
        self.velocity_noise_dps = velocity_noise_dps
        self.seed = seed
        if labels.ndim != 2 or labels.shape[1] != 4 or labels.shape[0] < 2:
            raise EstimatorError(
                f"labels: need an (n >= 2, 4) array of phase, speed, angle, velocity, got "
                f"{labels.shape}"
            )
        self.reset()

    def reset(self) -> None:
        """Back to the first sample, same noise sequence."""
        self._k = 0
        rng = np.random.default_rng(self.seed)
        n = self.labels.shape[0]
        a = math.exp(-1.0 / (self.rate_hz * max(self.noise_time_constant_s, 1e-9)))
        white = rng.standard_normal((n, 2)) * math.sqrt(1.0 - a * a)
        white[0] = rng.standard_normal(2)
        # AR(1) z[k] = a·z[k−1] + w[k]: unit variance, correlation time noise_time_constant_s
        z = lfilter([1.0], [1.0, -a], white, axis=0)
        self._noise = z * [self.angle_noise_deg, self.velocity_noise_dps]

    def update(self, imu_row: Array) -> GaitEstimate:
        """The label ``delay_s`` ago plus noise (the IMU row is not used)."""
        lag = round(self.delay_s * self.rate_hz)
        k = min(max(self._k - lag, 0), self.labels.shape[0] - 1)
        self._k += 1
        ph, v, a, w = self.labels[k]
        na, nw = self._noise[k]
        return GaitEstimate(float(ph), float(v), float(a + na), float(w + nw))


def estimate_all(est: StreamingEstimator, imu: Array) -> Array:
    """Run ``est`` over every row of ``imu``; (n, 4) array of estimates (NaN kept)."""
    est.reset()
    out = np.empty((imu.shape[0], 4))
    for k in range(imu.shape[0]):
        e = est.update(imu[k])
        out[k] = (e.phase_pct, e.speed_mps, e.ankle_angle_deg, e.ankle_velocity_dps)
    return out


def finite(e: GaitEstimate) -> bool:
    """True when every field of ``e`` is finite."""
    return all(math.isfinite(v) for v in e)


class RuntimeEstimator:
    """The real-time estimator of ``anklegait.runtime`` behind the small interface.

    ``model``: a ``RuntimeModel``, a model folder or a ``.npz`` runtime model. Samples are
    time-stamped at ``rate_hz``; while the runtime's health is ``stale`` the estimate is NaN,
    so the middle level holds its last reference instead of moving the motor.
    """

    name = "runtime streaming estimator"

    def __init__(self, model: Any, rate_hz: float = 100.0) -> None:
        from anklegait.runtime.spec import RuntimeModel, load_runtime_model
        from anklegait.runtime.stream import StreamingEstimator as _Runtime

        if not isinstance(model, RuntimeModel):
            path = Path(model)
            if not path.exists():
                raise EstimatorError(f"{path}: no such model folder or runtime model file")
            model = RuntimeModel.from_model_dir(path) if path.is_dir() else load_runtime_model(path)
        self.model = model
        self.rate_hz = rate_hz
        self._rt = _Runtime(model, rate_hz=rate_hz)
        self._k = 0

    def reset(self) -> None:
        """Restart the stream."""
        self._rt.reset()
        self._k = 0

    def update(self, imu_row: Array) -> GaitEstimate:
        """One sample through the runtime; NaN while its health is stale."""
        from anklegait.runtime.health import Health

        e = self._rt.step(self._k / self.rate_hz, imu_row)
        self._k += 1
        if e.health == Health.STALE:
            nan = math.nan
            return GaitEstimate(nan, nan, nan, nan)
        v = e.values
        return GaitEstimate(float(v[0]), float(v[1]), float(v[2]), float(v[3]))

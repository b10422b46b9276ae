"""The one streaming-estimator contract of the control stack, and the label-replay stand-in.

Every consumer of gait estimates (the simulated field test, the hardware loop, the Open-Source
Leg adapter) talks to a :class:`GaitEstimator`: ``step(time_s, imu6)`` once per IMU sample
(100 Hz) returns an :class:`~anklegait.runtime.stream.Estimate` (phase %, speed m/s, ankle
angle deg, ankle velocity deg/s, and a :class:`~anklegait.runtime.health.Health`), and
``health_at(now_s)`` says between samples whether the latest estimate may still be used. The
runtime's :class:`~anklegait.runtime.stream.StreamingEstimator` (a trained network) is one
(:func:`load_streaming_estimator`); :class:`LabelReplayEstimator` replays recorded labels with
a stated delay and a smooth, seeded error, so that a test isolates the actuator or exercises
the loop and its safety without a trained model (it measures nothing about estimation).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray
from scipy.signal import lfilter

from anklegait.errors import AnkleGaitError
from anklegait.runtime.health import Health, SampleFlag
from anklegait.runtime.stream import STREAM_OUTPUTS, Estimate, StreamingEstimator

Array = NDArray[np.float64]

__all__ = [
    "STREAM_OUTPUTS",
    "Estimate",
    "EstimatorError",
    "GaitEstimator",
    "Health",
    "LabelReplayEstimator",
    "estimate_all",
    "load_streaming_estimator",
]


class EstimatorError(AnkleGaitError):
    """The estimator cannot run on this input."""


class GaitEstimator(Protocol):
    """What the middle level and the loops need from the high level."""

    name: str

    def reset(self) -> None:
        """Forget the history (a restart)."""
        ...

    def step(self, time_s: float, imu: Sequence[float] | Array) -> Estimate:
        """One IMU sample (six shank signals, deg and deg/s) taken at ``time_s`` (s)."""
        ...

    def health_at(self, now_s: float) -> Health:
        """Health of the latest estimate at ``now_s`` (stale when nothing came for long)."""
        ...


def load_streaming_estimator(
    model: Any, rate_hz: float = 100.0, stage2: str = "network"
) -> StreamingEstimator:
    """The runtime's streaming estimator of ``model``: a ``RuntimeModel``, a model folder or
    a ``.npz`` runtime model (with the post-filter, event timer and normative table it
    carries); ``"default"`` is the shipped model. ``stage2``: as ``StreamingEstimator``'s."""
    from anklegait.models.pretrained import resolve_model
    from anklegait.runtime.spec import RuntimeModel, load_runtime_model

    if not isinstance(model, RuntimeModel):
        path = resolve_model(model)
        if not path.exists():
            raise EstimatorError(f"{path}: no such model folder or runtime model file")
        model = RuntimeModel.from_model_dir(path) if path.is_dir() else load_runtime_model(path)
    return StreamingEstimator(model, rate_hz=rate_hz, stage2=stage2)


class LabelReplayEstimator:
    """Stand-in estimator: the recorded labels ``delay_s`` late, plus smooth Gaussian noise.

    ``labels``: ``(n, 4)`` phase (%), speed (m/s), ankle angle (deg), velocity (deg/s) at
    ``rate_hz``; sample ``k`` is the one at ``t0_s + k / rate_hz``. Past the last label the
    replay holds it, or starts over when ``wrap`` (a looped trial). A non-finite IMU sample
    makes the estimate ``degraded`` (the last values held); no sample for ``stale_after_s``
    makes :meth:`health_at` ``stale``.

    Noise defaults: angle 1° and velocity 10 °/s (sd), low-pass filtered with a 50 ms
    ``noise_time_constant_s`` (a network's error wanders smoothly with its smooth IMU inputs;
    white noise at 100 Hz would not); delay 20 ms (one IMU frame + one network evaluation on
    the STM32). These are ASSUMPTIONS of a good estimator, well below the seed's 5° / 53 °/s,
    so that the field test isolates the actuator.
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
        *,
        t0_s: float = 0.0,
        wrap: bool = False,
        stale_after_s: float = 0.05,
    ) -> None:
        self.labels = np.asarray(labels, dtype=np.float64)
        self.rate_hz = rate_hz
        self.delay_s = delay_s
        self.angle_noise_deg = angle_noise_deg
        self.velocity_noise_dps = velocity_noise_dps
        self.seed = seed
        self.noise_time_constant_s = noise_time_constant_s
        self.t0_s = t0_s
        self.wrap = wrap
        self.stale_after_s = stale_after_s
        if self.labels.ndim != 2 or self.labels.shape[1] != 4 or self.labels.shape[0] < 2:
            raise EstimatorError(
                f"labels: need an (n >= 2, 4) array of phase, speed, angle, velocity, got "
                f"{self.labels.shape}"
            )
        self.reset()

    @property
    def latency_s(self) -> float:
        """How late the estimates are (s): the replay's delay."""
        return self.delay_s

    def reset(self) -> None:
        """Back to the first sample, same noise sequence; stale until a sample comes."""
        n = self.labels.shape[0]
        self._noise = np.zeros((n, 4))
        if self.angle_noise_deg or self.velocity_noise_dps:
            rng = np.random.default_rng(self.seed)
            a = math.exp(-1.0 / (self.rate_hz * max(self.noise_time_constant_s, 1e-9)))
            white = rng.standard_normal((n, 2)) * math.sqrt(1.0 - a * a)
            white[0] = rng.standard_normal(2)
            # AR(1) z[k] = a·z[k−1] + w[k]: unit variance, correlation time noise_time_constant_s
            z = lfilter([1.0], [1.0, -a], white, axis=0)
            self._noise[:, 2:] = z * [self.angle_noise_deg, self.velocity_noise_dps]
        self._last_good_s = -math.inf
        self._last = self._estimate(math.nan, np.zeros(4), Health.STALE, SampleFlag.NONE)

    @staticmethod
    def _estimate(time_s: float, values: Array, health: Health, flags: SampleFlag) -> Estimate:
        return Estimate(time_s, values, values.copy(), math.nan, health, flags)

    def _index(self, time_s: float) -> int:
        n = self.labels.shape[0]
        k = round((time_s - self.t0_s) * self.rate_hz) - round(self.delay_s * self.rate_hz)
        return k % n if self.wrap else min(max(k, 0), n - 1)

    def step(self, time_s: float, imu: Sequence[float] | Array) -> Estimate:
        """The label of the sample at ``time_s`` ``delay_s`` ago plus noise (the IMU only
        sets the health)."""
        held = self._last.values.copy()
        if not all(math.isfinite(x) for x in imu):
            self._last = self._estimate(time_s, held, Health.DEGRADED, SampleFlag.NONFINITE)
            return self._last
        k = self._index(time_s)
        values = self.labels[k] + self._noise[k]
        if not np.isfinite(values).all():  # a gap in the recording: hold, no velocity
            values = np.array([held[0], held[1], held[2], 0.0])
        self._last_good_s = time_s
        self._last = self._estimate(time_s, values, Health.OK, SampleFlag.NONE)
        return self._last

    def health_at(self, now_s: float) -> Health:
        """``stale`` after ``stale_after_s`` without a good sample, else the last health."""
        if now_s - self._last_good_s > self.stale_after_s:
            return Health.STALE
        return self._last.health

    def estimate_batch(self, imu: Array, rate_hz: float) -> Array | None:
        """What :func:`estimate_all` gets by stepping, in one vectorised pass, for a clean
        stream at this replay's own rate (every IMU row finite, the labels finite); None
        otherwise (the caller then steps)."""
        if rate_hz != self.rate_hz or not np.isfinite(imu).all():
            return None
        if not np.isfinite(self.labels).all():
            return None
        self.reset()
        t = np.arange(imu.shape[0]) / rate_hz
        k = np.rint((t - self.t0_s) * self.rate_hz).astype(np.int64) - round(
            self.delay_s * self.rate_hz
        )
        n = self.labels.shape[0]
        k = np.mod(k, n) if self.wrap else np.clip(k, 0, n - 1)
        out = np.asarray(self.labels[k] + self._noise[k], dtype=np.float64)
        if imu.shape[0]:
            self._last_good_s = float(t[-1])
            self._last = self._estimate(float(t[-1]), out[-1].copy(), Health.OK, SampleFlag.NONE)
        return out


def estimate_all(est: GaitEstimator, imu: Array, rate_hz: float = 100.0) -> Array:
    """Run ``est`` from a reset over every row of ``imu`` (sample ``k`` at ``k / rate_hz``);
    ``(n, 4)`` estimates, NaN where the estimate is stale (the middle level then holds).
    An estimator with ``estimate_batch`` (the label replay) answers in one causal batch."""
    batch = getattr(est, "estimate_batch", None)
    if batch is not None:
        got = batch(imu, rate_hz)
        if got is not None:
            return np.asarray(got, dtype=np.float64)
    est.reset()
    out = np.empty((imu.shape[0], 4))
    for k in range(imu.shape[0]):
        e = est.step(k / rate_hz, imu[k])
        out[k] = math.nan if e.health in (Health.STALE, Health.WARMING) else e.values
    return out

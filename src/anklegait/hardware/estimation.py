"""The estimator interface the control loop needs, and the label-replay stand-in.

The loop feeds every IMU sample to ``step(time_s, imu6)`` and asks ``health_at(now_s)``
between samples; an estimate carries ``phase_pct``, ``speed_mps``, ``ankle_angle_deg``,
``ankle_velocity_dps`` and a ``health`` whose value is ``"ok"``, ``"degraded"`` or
``"stale"``. ``anklegait.runtime.StreamingEstimator`` (a trained network) satisfies it;
:class:`LabelReplayEstimator` replays a simulated trial's own labels and exists to exercise
the loop, the devices and the safety logic without a trained model (it measures nothing
about estimation).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Protocol

from anklegait.hardware.sim.trial import ImuTrial

HEALTH_CODES = {"ok": 0, "degraded": 1, "stale": 2}


def health_name(h: Any) -> str:
    """``"ok"``/``"degraded"``/``"stale"`` from a string or a str-valued enum."""
    return str(getattr(h, "value", h))


class EstimateLike(Protocol):
    """What the loop reads from an estimate."""

    @property
    def phase_pct(self) -> float: ...
    @property
    def speed_mps(self) -> float: ...
    @property
    def ankle_angle_deg(self) -> float: ...
    @property
    def ankle_velocity_dps(self) -> float: ...
    @property
    def health(self) -> Any: ...


class OnlineEstimator(Protocol):
    """One IMU sample in (six signals, deg and deg/s), an estimate out."""

    def step(self, time_s: float, imu: Sequence[float]) -> EstimateLike:
        """Feed one sample taken at ``time_s``."""
        ...

    def health_at(self, now_s: float) -> Any:
        """Health of the latest estimate at ``now_s`` (stale when nothing came for long)."""
        ...


@dataclass(frozen=True)
class ReplayEstimate:
    """An estimate of :class:`LabelReplayEstimator`."""

    phase_pct: float
    speed_mps: float
    ankle_angle_deg: float
    ankle_velocity_dps: float
    health: str


class LabelReplayEstimator:
    """Stand-in estimator: the trial's labels at the sample's time; health from the input.

    A non-finite input sample makes the estimate ``degraded`` (the last good labels are
    held); no sample for ``stale_after_s`` makes it ``stale``.
    """

    def __init__(self, trial: ImuTrial, *, t0_s: float = 0.0, stale_after_s: float = 0.05):
        self.trial = trial
        self.t0_s = t0_s
        self.stale_after_s = stale_after_s
        self._last_good = -math.inf
        self._last = ReplayEstimate(0.0, 0.0, 0.0, 0.0, "stale")

    def step(self, time_s: float, imu: Sequence[float]) -> ReplayEstimate:
        """The labels of the sample at ``time_s`` (or the held ones for a bad sample)."""
        if not all(math.isfinite(x) for x in imu):
            last = self._last
            self._last = ReplayEstimate(
                last.phase_pct, last.speed_mps, last.ankle_angle_deg, last.ankle_velocity_dps,
                "degraded",
            )  # fmt: skip
            return self._last
        tr = self.trial
        k = round((time_s - self.t0_s) * tr.rate_hz) % tr.n
        k1 = (k + 1) % tr.n
        vel = (tr.ankle_angle_deg[k1] - tr.ankle_angle_deg[k]) * tr.rate_hz
        vals = (tr.phase_pct[k], tr.speed_mps[k], tr.ankle_angle_deg[k], vel)
        if not all(math.isfinite(v) for v in vals):
            vals = (
                self._last.phase_pct, self._last.speed_mps, self._last.ankle_angle_deg, 0.0,
            )  # fmt: skip
        self._last_good = time_s
        ph, sp, an, ve = (float(v) for v in vals)
        self._last = ReplayEstimate(ph, sp, an, ve, "ok")
        return self._last

    def health_at(self, now_s: float) -> str:
        """``stale`` after ``stale_after_s`` without a good sample, else the last health."""
        if now_s - self._last_good > self.stale_after_s:
            return "stale"
        return self._last.health

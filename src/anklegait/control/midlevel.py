"""Middle level (100 Hz): desired ankle angle and velocity from the gait estimate.

The estimator's ankle angle is rate-limited to the actuator's peak speed and clamped to the
motion range (±50°, Table 1); the desired velocity is the estimator's, clipped to the same
rate limit and zeroed at the range limits. A non-finite estimate never reaches the motor:
the last valid reference is held (velocity 0) and the event is counted.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from anklegait.errors import AnkleGaitError

Array = NDArray[np.float64]


class MidLevelError(AnkleGaitError):
    """Invalid middle-level parameter."""


class MidLevel:
    """Reference generator: ``step(angle_deg, velocity_dps) -> (angle_rad, velocity_rad_s)``."""

    def __init__(
        self, rate_limit_rad_s: float, range_deg: float = 50.0, rate_hz: float = 100.0
    ) -> None:
        if not (rate_limit_rad_s > 0 and 0 < range_deg <= 180 and rate_hz > 0):
            raise MidLevelError(
                f"MidLevel: rate_limit_rad_s={rate_limit_rad_s}, range_deg={range_deg}, "
                f"rate_hz={rate_hz} must be positive (range <= 180)"
            )
        self.rate_limit_rad_s = rate_limit_rad_s
        self.range_rad = math.radians(range_deg)
        self.rate_hz = rate_hz
        self.rejected = 0
        self._last: float | None = None

    def reset(self, angle_rad: float | None = None) -> None:
        """Forget the last reference (or start from ``angle_rad``)."""
        self._last = angle_rad
        self.rejected = 0

    def step(self, angle_deg: float, velocity_dps: float) -> tuple[float, float]:
        """One 100 Hz update."""
        lim = self.rate_limit_rad_s
        if not (math.isfinite(angle_deg) and math.isfinite(velocity_dps)):
            self.rejected += 1
            return (0.0 if self._last is None else self._last), 0.0
        a = math.radians(angle_deg)
        if self._last is not None:
            d = lim / self.rate_hz
            a = min(max(a, self._last - d), self._last + d)
        a = min(max(a, -self.range_rad), self.range_rad)
        w = min(max(math.radians(velocity_dps), -lim), lim)
        if (a >= self.range_rad and w > 0) or (a <= -self.range_rad and w < 0):
            w = 0.0
        self._last = a
        return a, w

    def run(self, estimates: Array) -> Array:
        """References for (n, 4) estimates → (n, 2) angle (rad), velocity (rad/s)."""
        out = np.empty((estimates.shape[0], 2))
        for k in range(estimates.shape[0]):
            out[k] = self.step(float(estimates[k, 2]), float(estimates[k, 3]))
        return out

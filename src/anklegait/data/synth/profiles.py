"""Speed profiles of synthetic trials: constant speed, linear ramps and smoothed steps."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from anklegait.errors import ParameterError

Array = NDArray[np.float64]

#: The seed paper's 14 speeds (m/s).
DEFAULT_SPEEDS: tuple[float, ...] = (
    0.5, 0.8, 1.25, 1.5, 1.8, 2.0, 2.5, 2.8, 3.0, 3.3, 3.5, 4.0, 4.5, 5.0,
)  # fmt: skip
#: Duration (s) of the smoothed transition of a speed step.
STEP_TRANSITION_S = 1.0


@dataclass(frozen=True)
class SpeedProfile:
    """Speed (m/s) as a function of trial time (s): piecewise between knots.

    Segment ``i`` runs from ``times_s[i]`` to ``times_s[i+1]``; ``smooth[i]`` selects a
    smoothstep (speed steps, zero acceleration at both ends) instead of a linear ramp.
    Before the first and after the last knot the speed is held.
    """

    name: str
    times_s: tuple[float, ...]
    speeds_mps: tuple[float, ...]
    smooth: tuple[bool, ...] = ()

    def __post_init__(self) -> None:
        t, v = np.asarray(self.times_s, float), np.asarray(self.speeds_mps, float)
        if t.size < 1 or t.size != v.size:
            raise ParameterError(f"profile '{self.name}': need as many times as speeds (>= 1)")
        if t[0] != 0.0 or np.any(np.diff(t) <= 0):
            raise ParameterError(f"profile '{self.name}': times must start at 0 and increase")
        if np.any(v <= 0) or np.any(v > 8):
            raise ParameterError(f"profile '{self.name}': speeds must be in (0, 8] m/s")
        smooth = self.smooth or (False,) * max(t.size - 1, 0)
        if len(smooth) != max(t.size - 1, 0):
            raise ParameterError(f"profile '{self.name}': need one 'smooth' flag per segment")
        object.__setattr__(self, "smooth", tuple(bool(s) for s in smooth))

    @property
    def duration_s(self) -> float:
        """Time of the last knot (s)."""
        return float(self.times_s[-1])

    @property
    def is_constant(self) -> bool:
        """True when the speed never changes."""
        return len(set(self.speeds_mps)) == 1

    def mean_speed_mps(self) -> float:
        """Time-averaged speed over the knots (m/s)."""
        if len(self.times_s) == 1:
            return float(self.speeds_mps[0])
        t = np.linspace(0.0, self.duration_s, 2001)
        return float(self.evaluate(t)[0].mean())

    def evaluate(self, time_s: Array) -> tuple[Array, Array]:
        """Speed (m/s) and acceleration (m/s²) at ``time_s``."""
        t = np.asarray(time_s, dtype=float)
        kt, kv = np.asarray(self.times_s, float), np.asarray(self.speeds_mps, float)
        if kt.size == 1:
            return np.full_like(t, kv[0]), np.zeros_like(t)
        seg = np.clip(np.searchsorted(kt, t, side="right") - 1, 0, kt.size - 2)
        dt = kt[seg + 1] - kt[seg]
        x = np.clip((t - kt[seg]) / dt, 0.0, 1.0)
        inside = (t >= kt[0]) & (t <= kt[-1])
        smooth = np.asarray(self.smooth, dtype=bool)[seg]
        h = np.where(smooth, x * x * (3 - 2 * x), x)
        dh = np.where(smooth, 6 * x * (1 - x), 1.0) / dt
        dv = kv[seg + 1] - kv[seg]
        return kv[seg] + h * dv, np.where(inside, dh * dv, 0.0)


def constant(speed_mps: float, duration_s: float) -> SpeedProfile:
    """A constant-speed profile named like ``v1.25``."""
    return SpeedProfile(f"v{speed_mps:.2f}", (0.0, duration_s), (speed_mps, speed_mps))


def ramp(name: str, speeds_mps: tuple[float, ...], hold_s: float, ramp_s: float) -> SpeedProfile:
    """Holds of ``hold_s`` at each speed joined by linear ramps of ``ramp_s``."""
    times, vals = [0.0], [speeds_mps[0]]
    for i, v in enumerate(speeds_mps):
        if i:
            times.append(times[-1] + ramp_s)
            vals.append(v)
        times.append(times[-1] + hold_s)
        vals.append(v)
    return SpeedProfile(name, tuple(times), tuple(vals))


def steps(name: str, speeds_mps: tuple[float, ...], hold_s: float) -> SpeedProfile:
    """Holds of ``hold_s`` joined by smoothed steps of :data:`STEP_TRANSITION_S`."""
    base = ramp(name, speeds_mps, hold_s, STEP_TRANSITION_S)
    return SpeedProfile(name, base.times_s, base.speeds_mps, (True,) * (len(base.times_s) - 1))


#: Speed-change trials of the default cohort (the seed claims continuous speed changes).
DEFAULT_RAMPS: tuple[SpeedProfile, ...] = (
    ramp("ramp-walk-0.5-1.8", (0.5, 1.8), hold_s=4.0, ramp_s=12.0),
    ramp("ramp-run-2.5-5.0", (2.5, 5.0), hold_s=3.0, ramp_s=10.0),
    ramp("ramp-walk-run-1.2-3.5-1.2", (1.2, 3.5, 1.2), hold_s=3.0, ramp_s=10.0),
    steps("steps-0.8-1.5-3.0-4.0-2.0", (0.8, 1.5, 3.0, 4.0, 2.0), hold_s=4.0),
)

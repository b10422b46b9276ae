"""Causal smoothing of the slow outputs: walking speed and the phase's rate.

A network estimates speed from 0.4 s of shank signal, so its speed estimate scatters within
a stride even when the wearer walks at a constant speed; walking speed changes slowly (a
person needs about a second to change it by a step), so a causal low-pass removes most of
that scatter at the cost of a short lag. The phase advances at a slowly changing rate; an
alpha-beta tracker on the circle (value and rate, residual wrapped into [-50, 50)) smooths
its jitter and keeps it continuous across 100 % -> 0 %.

:class:`CausalSmoother` runs sample by sample (:meth:`CausalSmoother.step`) or offline over
a prediction frame (:func:`smooth_predictions`, trial by trial in time order, the same
arithmetic), so ``anklegait evaluate`` scores the estimator as it runs. Its speed half,
:class:`SpeedAverage`, is what the streaming runtime (``runtime.stream``) and the generated
C stream apply to the speed they output. It lives in ``streaming`` (below both ``models``
and ``runtime``) so that the evaluation of a model and the runtime use one implementation
(dependencies point data -> streaming -> models -> runtime).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
import pandas as pd

from anklegait.data.schema import ESTIMATE_RANGES
from anklegait.errors import ParameterError
from anklegait.streaming.windows import trial_order


@dataclass(frozen=True)
class SmootherConfig:
    """Causal smoother settings (defaults chosen in ``docs/models.md``).

    speed_tau_s: time constant (s) of the exponential smoothing of speed (0: off).
    phase_gain: alpha gain of the phase tracker per sample at 100 Hz (1: off).
    phase_rate_gain: beta gain of the phase tracker (its rate's correction per sample).
    warmup_s: the first ``warmup_s`` of a trial (the network's input history is still
        filling: its estimates are poor) pass unsmoothed and do not enter the smoother's
        state; after it the speed is a running mean until ``speed_tau_s`` has passed, then
        an exponential average (so the start-up estimates do not linger).
    """

    speed_tau_s: float = 1.5
    phase_gain: float = 1.0
    phase_rate_gain: float = 0.0
    warmup_s: float = 0.4

    def __post_init__(self) -> None:
        if not (math.isfinite(self.speed_tau_s) and self.speed_tau_s >= 0):
            raise ParameterError(f"speed_tau_s must be finite and >= 0, got {self.speed_tau_s}")
        if not 0.0 < self.phase_gain <= 1.0:
            raise ParameterError(f"phase_gain must be in (0, 1], got {self.phase_gain}")
        if not 0.0 <= self.phase_rate_gain < 2.0:
            raise ParameterError(f"phase_rate_gain must be in [0, 2), got {self.phase_rate_gain}")
        if self.warmup_s < 0:
            raise ParameterError(f"warmup_s must be >= 0, got {self.warmup_s}")

    def to_dict(self) -> dict[str, Any]:
        """JSON form."""
        return asdict(self)


#: A sample within this of the warm-up's end counts as after it (a 100 Hz clock that does
#: not start at 0 puts ``t - t0`` a rounding error below 0.4 s; the C stream's integer
#: microseconds have no such error).
_TIE_S = 1e-9


class SpeedAverage:
    """The causal speed average of :class:`SmootherConfig` (``speed_tau_s``, ``warmup_s``).

    :meth:`step` takes a raw speed (m/s) at ``time_s`` and returns the smoothed speed: the
    raw value during the first ``warmup_s`` after :meth:`reset` (not stored), then a running
    mean, then (once ``speed_tau_s`` has passed) an exponential average with that time
    constant; a non-finite raw value returns the last average unchanged (NaN before any).
    ``speed_tau_s`` = 0 passes the raw value.
    """

    def __init__(self, speed_tau_s: float = 1.5, warmup_s: float = 0.4) -> None:
        SmootherConfig(speed_tau_s=speed_tau_s, warmup_s=warmup_s)  # validates
        self.speed_tau_s = float(speed_tau_s)
        self.warmup_s = float(warmup_s)
        self.reset()

    def reset(self) -> None:
        """Forget the state (a new trial or a restart)."""
        self._t0 = math.nan
        self._t = math.nan
        self.value = math.nan
        self._n = 0  # samples averaged since the warm-up

    def warm(self, time_s: float) -> bool:
        """Whether ``time_s`` is still in the warm-up (starts the clock on the first call)."""
        if math.isnan(self._t0):
            self._t0 = time_s
        return time_s - self._t0 < self.warmup_s - _TIE_S

    def step(self, time_s: float, speed_mps: float, warm: bool | None = None) -> float:
        """The smoothed speed (m/s) after the raw ``speed_mps`` at ``time_s``. ``warm``:
        whether this sample is in the warm-up (default: :meth:`warm`)."""
        warm = self.warm(time_s) if warm is None else warm
        dt = time_s - self._t if math.isfinite(self._t) else math.nan
        self._t = time_s
        tau, z = self.speed_tau_s, speed_mps
        if tau == 0 or warm:
            return z  # passes; the state starts after the warm-up
        if not math.isfinite(z):
            return self.value
        self._n += 1
        if math.isnan(self.value):
            self.value = z
            return z
        a = 1.0 - math.exp(-dt / tau) if dt > 0 else 0.0
        a = max(a, 1.0 / self._n)
        self.value += a * (z - self.value)
        return self.value


class CausalSmoother:
    """One trial's smoother state; :meth:`step` takes one raw estimate, returns the smoothed.

    ``config``: :class:`SmootherConfig`. :meth:`reset` starts a new trial.
    """

    def __init__(self, config: SmootherConfig | None = None) -> None:
        self.config = config or SmootherConfig()
        self.reset()

    def reset(self) -> None:
        """Forget the state (a new trial or a restart)."""
        self._t = math.nan
        self._speed = SpeedAverage(self.config.speed_tau_s, self.config.warmup_s)
        self._phase = math.nan
        self._rate = math.nan  # %/s

    def step(self, time_s: float, phase_pct: float, speed_mps: float) -> tuple[float, float]:
        """Smoothed ``(phase %, speed m/s)`` after the raw estimate at ``time_s``.

        A non-finite raw value leaves that output's state unchanged (the phase coasts at its
        rate), so one bad sample never propagates.
        """
        dt = time_s - self._t if math.isfinite(self._t) else math.nan
        self._t = time_s
        warm = self._speed.warm(time_s)
        speed = self._speed.step(time_s, speed_mps, warm)
        self._phase = self._track_phase(phase_pct, dt, warm)
        return self._phase, speed

    def _track_phase(self, z: float, dt: float, warm: bool) -> float:
        cfg = self.config
        x, rate = self._phase, self._rate
        if math.isnan(x):
            return z if math.isfinite(z) else x
        if not (dt > 0):
            return x
        if math.isfinite(z) and (warm or cfg.phase_gain >= 1.0):
            step = _wrap(z - x)
            if step > 0:  # the rate from consecutive estimates while warming up
                new = step / dt
                self._rate = new if math.isnan(rate) else rate + 0.1 * (new - rate)
            return z
        pred = x + (0.0 if math.isnan(rate) else rate) * dt
        if not math.isfinite(z):
            return pred % 100.0
        r = _wrap(z - pred)
        k = dt * 100.0  # gains are per 10 ms sample
        g = 1.0 - (1.0 - cfg.phase_gain) ** k
        if math.isfinite(rate):
            self._rate = rate + cfg.phase_rate_gain * r / dt
        return (pred + g * r) % 100.0


def _wrap(d: float) -> float:
    """A phase difference (percentage points) wrapped into [-50, 50)."""
    return (d + 50.0) % 100.0 - 50.0


def clamp_estimates(pred: pd.DataFrame) -> pd.DataFrame:
    """A copy of ``pred`` with speed, ankle angle and velocity clipped to
    ``ESTIMATE_RANGES``, as the streaming runtime clamps them (NaN stays NaN)."""
    out = pred.copy()
    for col, (lo, hi) in ESTIMATE_RANGES.items():
        if col in out.columns:
            out[col] = out[col].clip(lo, hi)
    return out


def smooth_predictions(
    frame: pd.DataFrame, pred: pd.DataFrame, config: SmootherConfig | None = None
) -> pd.DataFrame:
    """``pred`` clamped as the device clamps it (:func:`clamp_estimates`), then
    ``phase_pct`` and ``speed_mps`` run through :class:`CausalSmoother`, trial by trial in
    time order (``frame`` gives the trials and ``time_s``; same rows)."""
    cfg = config or SmootherConfig()
    out = clamp_estimates(pred)
    order, start, _ = trial_order(frame)
    t = frame["time_s"].to_numpy(dtype=float)[order]
    has_phase = "phase_pct" in out.columns
    has_speed = "speed_mps" in out.columns
    n = len(order)
    phase = out["phase_pct"].to_numpy(dtype=float)[order] if has_phase else np.full(n, np.nan)
    speed = out["speed_mps"].to_numpy(dtype=float)[order] if has_speed else np.full(n, np.nan)
    sm = CausalSmoother(cfg)
    new_p, new_v = np.empty(n), np.empty(n)
    for i in range(n):
        if start[i] == i:
            sm.reset()
        new_p[i], new_v[i] = sm.step(float(t[i]), float(phase[i]), float(speed[i]))
    if has_phase:
        col = np.empty(n)
        col[order] = new_p
        out["phase_pct"] = col
    if has_speed:
        col = np.empty(n)
        col[order] = new_v
        out["speed_mps"] = col
    return out

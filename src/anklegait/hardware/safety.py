"""Safety of the control loop: the command limiter and the supervisor's state machine.

States: ``run`` (commands follow the estimate), ``safe`` (also at start-up, until every
check has passed for ``recover_after_s``) (hold the measured angle or zero
current, configurable; left automatically once every check has passed for
``recover_after_s``), ``stop`` (zero current, latched until restart: motor fault code,
over-current, over-temperature). Checks, each evaluated every tick:

- ``imu-stale``: no IMU sample for more than ``imu_stale_s`` (silence, garbage, lost link);
- ``imu-invalid``: the latest sample is not finite (a NaN never reaches the motor);
- ``estimator-unhealthy``: the estimator's health is not ``ok`` for ``unhealthy_ticks``
  ticks in a row, or ``stale`` now;
- ``motor-stale``: no motor feedback for more than ``motor_stale_s``;
- ``motor-fault`` / ``over-current`` / ``over-temperature`` → ``stop``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import Enum

from anklegait._checks import check_positive


class LoopState(Enum):
    """Supervisor state (value: the code written to the log)."""

    RUN = 0
    SAFE = 1
    STOP = 2


REASONS = (
    "",
    "imu-stale",
    "imu-invalid",
    "estimator-unhealthy",
    "motor-stale",
    "motor-fault",
    "over-current",
    "over-temperature",
    "shutdown",
    "startup",
)
STOP_REASONS = frozenset({"motor-fault", "over-current", "over-temperature"})


@dataclass(frozen=True)
class SafetyConfig:
    """Limits and timings of the supervisor (deg, deg/s, A, °C, s)."""

    max_angle_deg: float = 50.0
    max_rate_dps: float = 600.0
    imu_stale_s: float = 0.05
    motor_stale_s: float = 0.1
    unhealthy_ticks: int = 2
    max_current_a: float = 60.0
    max_temperature_c: float = 80.0
    recover_after_s: float = 0.2
    safe_mode: str = "hold"

    def __post_init__(self) -> None:
        if self.safe_mode not in ("hold", "zero-current"):
            raise ValueError("SafetyConfig.safe_mode: must be 'hold' or 'zero-current'")
        if not 0 < self.imu_stale_s <= 0.05:
            raise ValueError("SafetyConfig.imu_stale_s: must be in (0, 0.05] s")
        check_positive(self, ("max_angle_deg", "max_rate_dps", "max_current_a", "recover_after_s"))
        if self.unhealthy_ticks < 1:
            raise ValueError("SafetyConfig.unhealthy_ticks: must be >= 1")


class CommandLimiter:
    """Clamps the angle command to ±``max_angle_deg`` and its rate to ``max_rate_dps``."""

    def __init__(self, max_angle_deg: float, max_rate_dps: float) -> None:
        self.max_angle_deg, self.max_rate_dps = max_angle_deg, max_rate_dps
        self.last_deg: float | None = None

    def reset(self, angle_deg: float) -> None:
        """Start from ``angle_deg`` (the measured angle when (re)entering run)."""
        self.last_deg = max(-self.max_angle_deg, min(self.max_angle_deg, angle_deg))

    def __call__(self, desired_deg: float, dt_s: float) -> float:
        """The limited command for a non-NaN ``desired_deg`` (NaN raises: never sent)."""
        if not math.isfinite(desired_deg):
            raise ValueError(f"CommandLimiter: desired angle must be finite, got {desired_deg}")
        target = max(-self.max_angle_deg, min(self.max_angle_deg, desired_deg))
        if self.last_deg is None:
            self.last_deg = target
            return target
        step = self.max_rate_dps * dt_s
        self.last_deg += max(-step, min(step, target - self.last_deg))
        return self.last_deg


@dataclass
class FaultEvent:
    """One departure from ``run``: why, when detected, when the safe command went out, when
    ``run`` resumed (None while it has not)."""

    reason: str
    detected_s: float
    safe_state_s: float | None = None
    recovered_s: float | None = None


@dataclass
class Inputs:
    """What the supervisor looks at in one tick."""

    imu_age_s: float
    imu_finite: bool
    health: str
    motor_age_s: float
    motor_fault: int
    motor_current_a: float
    motor_temperature_c: float


@dataclass
class Supervisor:
    """The state machine (see the module docstring)."""

    config: SafetyConfig
    state: LoopState = LoopState.SAFE
    reason: str = "startup"
    events: list[FaultEvent] = field(default_factory=lambda: [FaultEvent("startup", 0.0)])
    _bad_health: int = 0
    _clear_since: float | None = None

    def problems(self, x: Inputs) -> list[str]:
        """Every check that fails now, most severe first."""
        c = self.config
        out = []
        if x.motor_fault:
            out.append("motor-fault")
        if math.isfinite(x.motor_current_a) and abs(x.motor_current_a) > c.max_current_a:
            out.append("over-current")
        if math.isfinite(x.motor_temperature_c) and x.motor_temperature_c > c.max_temperature_c:
            out.append("over-temperature")
        if x.motor_age_s > c.motor_stale_s:
            out.append("motor-stale")
        if x.imu_age_s > c.imu_stale_s:
            out.append("imu-stale")
        if not x.imu_finite:
            out.append("imu-invalid")
        self._bad_health = self._bad_health + 1 if x.health != "ok" else 0
        if x.health == "stale" or self._bad_health >= c.unhealthy_ticks:
            out.append("estimator-unhealthy")
        return out

    def update(self, t_s: float, x: Inputs) -> LoopState:
        """Advance the state machine at loop time ``t_s``; return the new state."""
        problems = self.problems(x)
        if self.state is LoopState.STOP:
            return self.state
        stops = [p for p in problems if p in STOP_REASONS]
        if stops:
            self._enter(LoopState.STOP, stops[0], t_s)
        elif problems:
            self._clear_since = None
            if self.state is LoopState.RUN:
                self._enter(LoopState.SAFE, problems[0], t_s)
        elif self.state is LoopState.SAFE:
            if self._clear_since is None:
                self._clear_since = t_s
            if t_s - self._clear_since >= self.config.recover_after_s:
                self.state, self.reason = LoopState.RUN, ""
                self.events[-1].recovered_s = t_s
        return self.state

    def _enter(self, state: LoopState, reason: str, t_s: float) -> None:
        self.state, self.reason = state, reason
        self.events.append(FaultEvent(reason, t_s))

    def safe_command_sent(self, t_s: float) -> None:
        """The safe command of the current event reached the link at ``t_s``."""
        if self.events and self.events[-1].safe_state_s is None and self.state is not LoopState.RUN:
            self.events[-1].safe_state_s = t_s

    def shutdown(self, t_s: float) -> None:
        """Enter ``stop`` for a requested shutdown (SIGINT/SIGTERM or end of run)."""
        if self.state is not LoopState.STOP:
            self._enter(LoopState.STOP, "shutdown", t_s)

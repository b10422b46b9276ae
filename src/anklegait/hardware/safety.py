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
- ``imu-link-lost`` / ``motor-link-lost``: the device's port is closed (a failed read or
  write; re-opened every 50 ms);
- ``motor-fault`` / ``over-current`` / ``over-temperature`` → ``stop``.

Every problem that appears is an event (:class:`FaultEvent`), also while already ``safe`` or
``stopped`` (a second fault during the first, or during start-up: problems present at the
first tick belong to ``startup``): when detected, when the motor was safe, when ``run``
resumed. The motor is safe when a safe command went out on the link, or, while the motor's
link is down, when its driver's own command timeout (``driver_timeout_s``) released it:
:meth:`Supervisor.driver_released`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import Enum

from anklegait._checks import check_positive
from anklegait.errors import ParameterError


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
    "imu-link-lost",
    "motor-link-lost",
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
    #: The motor driver's command timeout (s): with no command for this long it releases
    #: the motor (zero current). ASSUMPTION: hardware.md says nothing about a timeout of the
    #: AK10-9's UART servo mode; CubeMars drivers can be set (R-Link / upper computer) to
    #: release the motor when commands stop, and this must be set to match the driver's
    #: setting (the simulated motor models it with the same value).
    driver_timeout_s: float = 0.05

    def __post_init__(self) -> None:
        if self.safe_mode not in ("hold", "zero-current"):
            raise ParameterError("SafetyConfig.safe_mode: must be 'hold' or 'zero-current'")
        if not 0 < self.imu_stale_s <= 0.05:
            raise ParameterError("SafetyConfig.imu_stale_s: must be in (0, 0.05] s")
        check_positive(
            self,
            (
                "max_angle_deg",
                "max_rate_dps",
                "max_current_a",
                "recover_after_s",
                "driver_timeout_s",
            ),
        )
        if self.unhealthy_ticks < 1:
            raise ParameterError("SafetyConfig.unhealthy_ticks: must be >= 1")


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
            raise ParameterError(f"CommandLimiter: desired angle must be finite, got {desired_deg}")
        target = max(-self.max_angle_deg, min(self.max_angle_deg, desired_deg))
        if self.last_deg is None:
            self.last_deg = target
            return target
        step = self.max_rate_dps * dt_s
        self.last_deg += max(-step, min(step, target - self.last_deg))
        return self.last_deg


@dataclass
class FaultEvent:
    """One problem's onset: why, when detected, when the motor was safe (``safe_by``:
    ``command``, a safe command went out on the link, or the link is down and the last
    command it took was a safe one; ``driver-timeout``, the link was down after a ``run``
    command and the driver released the motor on its own), when ``run`` resumed (None while it has
    not; s of loop time)."""

    reason: str
    detected_s: float
    safe_state_s: float | None = None
    recovered_s: float | None = None
    safe_by: str | None = None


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
    imu_link_up: bool = True
    motor_link_up: bool = True


@dataclass
class Supervisor:
    """The state machine (see the module docstring)."""

    config: SafetyConfig
    state: LoopState = LoopState.SAFE
    reason: str = "startup"
    events: list[FaultEvent] = field(default_factory=lambda: [FaultEvent("startup", 0.0)])
    _bad_health: int = 0
    _clear_since: float | None = None
    _active: frozenset[str] | None = None  # the previous tick's problems (None: no tick yet)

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
        if not x.motor_link_up:
            out.append("motor-link-lost")
        if x.motor_age_s > c.motor_stale_s:
            out.append("motor-stale")
        if not x.imu_link_up:
            out.append("imu-link-lost")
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
        new = [] if self._active is None else [p for p in problems if p not in self._active]
        self._active = frozenset(problems)
        stops = [p for p in problems if p in STOP_REASONS]
        if self.state is not LoopState.STOP and stops:
            self.state, self.reason = LoopState.STOP, stops[0]
            new = [stops[0], *(p for p in new if p != stops[0])]
        elif self.state is LoopState.RUN and problems:
            self.state, self.reason = LoopState.SAFE, problems[0]
            new = [problems[0], *(p for p in new if p != problems[0])]
        for p in new:
            self.events.append(FaultEvent(p, t_s))
        if self.state is LoopState.STOP:
            return self.state
        if problems:
            self._clear_since = None
        elif self.state is LoopState.SAFE:
            if self._clear_since is None:
                self._clear_since = t_s
            if t_s - self._clear_since >= self.config.recover_after_s:
                self.state, self.reason = LoopState.RUN, ""
                for e in self.events:
                    if e.recovered_s is None and e.reason != "shutdown":
                        e.recovered_s = t_s
        return self.state

    def _enter(self, state: LoopState, reason: str, t_s: float) -> None:
        self.state, self.reason = state, reason
        self.events.append(FaultEvent(reason, t_s))

    def _open(self) -> list[FaultEvent]:
        """Events of the current departure from ``run`` whose safe time is not known."""
        if self.state is LoopState.RUN:
            return []
        return [e for e in self.events if e.safe_state_s is None and e.recovered_s is None]

    def safe_command_sent(self, t_s: float) -> None:
        """The safe command of the current events reached the link at ``t_s``."""
        for e in self._open():
            e.safe_state_s, e.safe_by = t_s, "command"

    def driver_released(self, t_s: float) -> None:
        """The motor's link is down and its driver's command timeout released the motor at
        ``t_s`` (the last command written plus ``driver_timeout_s``)."""
        for e in self._open():
            e.safe_state_s, e.safe_by = t_s, "driver-timeout"

    def shutdown(self, t_s: float) -> None:
        """Enter ``stop`` for a requested shutdown (SIGINT/SIGTERM or end of run)."""
        if self.state is not LoopState.STOP:
            self._enter(LoopState.STOP, "shutdown", t_s)

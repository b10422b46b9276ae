"""The 100 Hz soft real-time control loop: IMU → estimator → desired angle → motor.

Each tick (absolute schedule ``t0 + k·T``, so timing errors do not accumulate):

1. read the IMU; feed every new sample to the estimator;
2. read the motor's feedback (pipelined, one period old at most) and request the next;
3. the supervisor checks IMU age and validity, estimator health, motor feedback age, fault
   code, current and temperature (:mod:`anklegait.hardware.safety`);
4. ``run``: the estimate's ankle angle, clamped and rate-limited, goes to the motor's own
   position loop; ``safe``: hold the measured angle or zero current; ``stop``: zero current;
5. log the tick; sleep to the next slot.

``request_stop()`` (from a SIGINT/SIGTERM handler) ends the loop after the current tick with
the motor sent to zero current first. Timing statistics: tick start lag behind its slot
(jitter), step time, overruns (a step longer than the period, or a slot missed entirely).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from anklegait.control.estimator import GaitEstimator
from anklegait.errors import ParameterError
from anklegait.hardware.devices.base import CONTROL_MODES
from anklegait.hardware.devices.imu import WitImu
from anklegait.hardware.devices.motor import CubeMarsActuator
from anklegait.hardware.log import TickLog
from anklegait.hardware.safety import (
    REASONS,
    CommandLimiter,
    Inputs,
    LoopState,
    SafetyConfig,
    Supervisor,
)
from anklegait.runtime.health import HEALTH_CODES as RUNTIME_HEALTH_CODES

#: The estimate's health as the tick log stores it.
HEALTH_CODES = RUNTIME_HEALTH_CODES


def health_name(h: Any) -> str:
    """``"ok"``/``"degraded"``/``"stale"``/``"warming"`` from a string or a str enum."""
    return str(getattr(h, "value", h))


LOG_COLUMNS: tuple[str, ...] = (
    "t_s", "tick", "lag_ms", "step_ms", "imu_age_ms",
    "shank_angle_sagittal_deg", "shank_angle_coronal_deg", "shank_angle_transverse_deg",
    "shank_rate_sagittal_dps", "shank_rate_coronal_dps", "shank_rate_transverse_dps",
    "est_phase_pct", "est_speed_mps", "est_ankle_angle_deg", "est_ankle_velocity_dps",
    "est_health", "desired_deg", "command_deg", "command_sent", "measured_deg",
    "motor_current_a", "motor_temperature_c", "motor_fault", "state", "reason",
    "imu_parse_errors", "imu_resyncs", "truth_ankle_angle_deg",
)  # fmt: skip


#: Controllers ``run`` can carry out. The motor's driver closes the loop itself at its own
#: rate: the position PID (servo mode) for "pid"/"pid-ff", MIT mode for "impedance" (the
#: host sends the phase region's stiffness, damping, equilibrium and feed-forward each
#: tick). "cascade" needs the spring's deflection in a 1 kHz torque loop, which neither the
#: driver nor this 100 Hz host loop has: simulate only.
RUN_CONTROLLERS = ("pid", "pid-ff", "impedance")


@dataclass(frozen=True)
class LoopConfig:
    """Loop rate (Hz), duration (s; None: until stopped), dry run (no motor commands) and the
    controller: "pid" sends the estimated angle, "pid-ff" sends it previewed by the
    estimator's stated latency plus one tick along the load model
    (:func:`anklegait.control.reference.preview`), "impedance" the fitted phase-indexed
    impedance (:func:`anklegait.control.controllers.impedance.impedance_setpoint`) of the
    ``actuator``'s drive train for a wearer of ``body_mass_kg`` (kg), previewed the same way
    plus half a tick (the driver holds each set point for a tick)."""

    rate_hz: float = 100.0
    duration_s: float | None = 30.0
    dry_run: bool = False
    safety: SafetyConfig = field(default_factory=SafetyConfig)
    controller: str = "pid"
    actuator: str = "rigid"
    body_mass_kg: float = 75.0

    def __post_init__(self) -> None:
        if self.controller not in RUN_CONTROLLERS:
            raise ParameterError(
                f"LoopConfig.controller: {self.controller!r} cannot run on the motor over "
                f"serial (cascade needs the spring's deflection in a 1 kHz torque loop: try "
                f"it in `anklegait simulate`); one of {', '.join(RUN_CONTROLLERS)}"
            )
        if self.actuator not in ("rigid", "sea"):
            raise ParameterError(f"LoopConfig.actuator: rigid or sea, got {self.actuator!r}")
        if not 20.0 <= self.body_mass_kg <= 200.0:
            raise ParameterError(
                f"LoopConfig.body_mass_kg: must be 20-200 kg, got {self.body_mass_kg}"
            )
        if not 10.0 <= self.rate_hz <= 1000.0:
            raise ParameterError(f"LoopConfig.rate_hz: must be 10-1000 Hz, got {self.rate_hz}")
        if self.duration_s is not None and not self.duration_s > 0:
            raise ParameterError("LoopConfig.duration_s: must be > 0 s")

    @property
    def period_s(self) -> float:
        """Tick period (s)."""
        return 1.0 / self.rate_hz


def _fitted_impedance(config: LoopConfig) -> Any:
    """The impedance controller fitted to the loop's drive train and wearer (seeded
    optimisation over the reserved training strides; a few seconds, before the loop)."""
    from anklegait.control.controllers import fitted
    from anklegait.sim.components import default_prosthesis

    p = default_prosthesis(config.actuator)  # type: ignore[arg-type]
    return fitted("impedance", p, config.body_mass_kg)


@dataclass
class TickView:
    """The latest tick, for the dashboards (read-only there): deg, deg/s, m/s, A, Nm, °C;
    ``torque_nm`` is the ankle torque from Iq and Kt; ``motor_fault`` the driver's code."""

    t_s: float = 0.0
    phase_pct: float = math.nan
    speed_mps: float = math.nan
    desired_deg: float = math.nan
    measured_deg: float = math.nan
    current_a: float = math.nan
    torque_nm: float = math.nan
    temperature_c: float = math.nan
    motor_fault: int = 0
    health: str = "stale"
    state: str = "run"
    reason: str = ""
    overruns: int = 0


@dataclass
class LoopStats:
    """Timing and counters of a finished run (ms, counts)."""

    ticks: int = 0
    overruns: int = 0
    missed_slots: int = 0
    lag_ms: list[float] = field(default_factory=list)
    step_ms: list[float] = field(default_factory=list)
    step_cpu_ms: list[float] = field(default_factory=list)
    track_err_deg: list[float] = field(default_factory=list)
    max_command_deg: float = 0.0
    commands_sent: int = 0

    def timing(self) -> dict[str, float]:
        """p50/p99/max of step time (wall and this thread's CPU) and of start lag (jitter),
        ms. Wall minus CPU is time the OS did not run the loop (a busy machine)."""
        s, lag = np.asarray(self.step_ms), np.asarray(self.lag_ms)
        cpu = np.asarray(self.step_cpu_ms)
        if s.size == 0:
            return {}
        return {
            "p50_step_cpu_ms": float(np.percentile(cpu, 50)),
            "p99_step_cpu_ms": float(np.percentile(cpu, 99)),
            "p50_step_ms": float(np.percentile(s, 50)),
            "p99_step_ms": float(np.percentile(s, 99)),
            "max_step_ms": float(s.max()),
            "p50_lag_ms": float(np.percentile(lag, 50)),
            "p99_lag_ms": float(np.percentile(lag, 99)),
            "max_lag_ms": float(lag.max()),
        }

    def tracking_rmse_deg(self) -> float:
        """RMS of command − measured angle over ``run`` ticks (deg; NaN if none)."""
        e = np.asarray(self.track_err_deg)
        return float(np.sqrt(np.mean(e**2))) if e.size else math.nan


class ControlLoop:
    """Ties an IMU, an estimator and a motor together (see the module docstring)."""

    def __init__(
        self,
        imu: WitImu,
        motor: CubeMarsActuator,
        estimator: GaitEstimator,
        config: LoopConfig = LoopConfig(),
        log: TickLog | None = None,
        clock: Callable[[], float] = time.monotonic,
        truth_deg: Callable[[float], float] | None = None,
        on_tick: Callable[[TickView], None] | None = None,
    ) -> None:
        self.imu, self.motor, self.estimator = imu, motor, estimator
        self.config = config
        self.log = log
        self.clock = clock
        self.truth_deg = truth_deg
        self.on_tick = on_tick
        self.on_start: Callable[[float], None] | None = None
        self.supervisor = Supervisor(config.safety)
        self.limiter = CommandLimiter(config.safety.max_angle_deg, config.safety.max_rate_dps)
        self.stats = LoopStats()
        self.view = TickView()
        self.t0 = math.nan
        self._stop_requested: str | None = None
        self._estimate: Any = None
        self._motor_seen = -math.inf
        self._motor_count = 0
        self._hold_deg: float | None = None
        self._resume = True
        self._last_written_s = math.nan  # loop time of the last command the link took
        # whether that command was a safe one; before any, the motor has had no command from
        # this loop (its driver powers up idle), so it is as safe as after a safe command:
        # without this a link lost from the first tick left the start-up event unsafe until
        # the link came back (a race on loaded machines; the fault matrix's start-up rows)
        self._last_written_safe = True
        self._lead_s = 0.0
        if config.controller in ("pid-ff", "impedance"):
            self._lead_s = float(getattr(estimator, "latency_s", 0.0)) + config.period_s
        self._impedance = _fitted_impedance(config) if config.controller == "impedance" else None
        if self._impedance is not None:
            self._lead_s += 0.5 * config.period_s
        self._tick_table: Any = None
        if self._lead_s != 0.0:
            self._table()  # before the loop's first tick

    def request_stop(self, why: str = "stop requested") -> None:
        """End the loop after the current tick (safe from a signal handler)."""
        self._stop_requested = why

    @property
    def stop_reason(self) -> str | None:
        """Why the loop was asked to stop (None: it ran its duration)."""
        return self._stop_requested

    # --- one tick ----------------------------------------------------------------------------
    def _sense(self, t: float) -> tuple[bool, float]:
        finite = True
        for s in self.imu.update():
            imu6 = (*s.angles_deg, *s.rates_dps)
            finite = s.finite
            self._estimate = self.estimator.step(s.time_s - self.t0, imu6)
        if self.imu.sample is not None and not self.imu.new_samples:
            finite = self.imu.sample.finite
        self.motor.update()
        if self.motor.values_received != self._motor_count:
            self._motor_count, self._motor_seen = self.motor.values_received, t
        return finite, self.motor.output_position

    def _inputs(self, t: float, finite: bool) -> Inputs:
        m = self.motor
        health = self._health(t)
        temp = max(m.winding_temperature, m.case_temperature) if m.values else math.nan
        return Inputs(
            imu_age_s=self.imu.age_s(),
            imu_finite=finite,
            health=health,
            motor_age_s=t - self._motor_seen,
            motor_fault=m.fault,
            motor_current_a=m.motor_current,
            motor_temperature_c=temp,
            imu_link_up=self.imu.link_ok,
            motor_link_up=m.link_ok or self.config.dry_run,
        )

    def _health(self, t: float) -> str:
        """The worse of the estimator's health now (staleness) and that of its last estimate
        (a flagged sample: degraded)."""
        if self._estimate is None:
            return "stale"
        now = health_name(self.estimator.health_at(t))
        last = health_name(self._estimate.health)
        return now if now != "ok" else last

    def _act(self, t: float, state: LoopState, measured_rad: float) -> tuple[float, float, bool]:
        """Send this tick's command; return (desired deg, commanded deg, sent)."""
        m, dt = self.motor, self.config.period_s
        measured_deg = math.degrees(measured_rad)
        desired = math.nan
        if state is LoopState.RUN and self._estimate is not None:
            ahead = self._previewed()
            desired = float(ahead[2])
            if self._resume:
                self.limiter.reset(measured_deg if math.isfinite(measured_deg) else 0.0)
                m.set_control_mode(CONTROL_MODES.POSITION)
                self._resume = False
            cmd = self.limiter(desired, dt) if math.isfinite(desired) else math.nan
            if not math.isfinite(cmd):  # cannot happen past the supervisor; never sent
                return desired, math.nan, False
            self._hold_deg = None
            if self._impedance is not None:
                return desired, cmd, self._send_impedance(cmd, ahead)
            sent = m.set_output_position(math.radians(cmd))
            return desired, cmd, sent
        self._resume = True
        if state is LoopState.SAFE and self.config.safety.safe_mode == "hold":
            if self._hold_deg is None and math.isfinite(measured_deg):
                self._hold_deg = measured_deg
            if self._hold_deg is not None:
                m.set_control_mode(CONTROL_MODES.POSITION)
                hold = max(
                    -self.config.safety.max_angle_deg,
                    min(self.config.safety.max_angle_deg, self._hold_deg),
                )
                sent = m.set_output_position(math.radians(hold))
                if sent:
                    self.supervisor.safe_command_sent(t)
                return desired, hold, sent
        sent = m.zero_current()
        if sent:
            self.supervisor.safe_command_sent(t)
        return desired, math.nan, sent

    def _send_impedance(self, cmd_deg: float, ahead: tuple[float, float, float, float]) -> bool:
        """This tick's impedance about the limited equilibrium ``cmd_deg`` (MIT mode), at the
        estimate already previewed by ``_lead_s`` (``ahead``, :meth:`_previewed`)."""
        from anklegait.control.controllers.impedance import impedance_setpoint

        m, ctrl = self.motor, self._impedance
        assert ctrl is not None  # only called with the impedance controller
        sp = impedance_setpoint(ctrl, self._table(), self.config.body_mass_kg, ahead, 0.0)
        velocity = sp.velocity_dps if math.isfinite(sp.velocity_dps) else 0.0
        if m.mode is not CONTROL_MODES.IMPEDANCE:
            m.set_control_mode(CONTROL_MODES.IMPEDANCE)
        return m.set_output_impedance(
            math.radians(cmd_deg), math.radians(velocity), sp.stiffness_nm_per_rad,
            sp.damping_nm_s_per_rad, sp.feedforward_nm,
        )  # fmt: skip

    def _table(self) -> Any:
        """The load model as a tick-rate table (built once, on first use)."""
        if self._tick_table is None:
            from anklegait.control.ticktable import TickTable
            from anklegait.sim.ankle_load import load_ankle_load

            self._tick_table = TickTable(load_ankle_load())
        return self._tick_table

    def _previewed(self) -> tuple[float, float, float, float]:
        """The estimate (phase %, speed m/s, angle deg, velocity deg/s), previewed by
        ``_lead_s`` with "pid-ff"/"impedance" (as estimated with "pid"): once per tick."""
        e = self._estimate
        row = (e.phase_pct, e.speed_mps, e.ankle_angle_deg, e.ankle_velocity_dps)
        return row if self._lead_s == 0.0 else self._table().preview(row, self._lead_s)

    def _account_link(self, t: float, state: LoopState, sent: bool) -> None:
        """Track the last command the motor's link took. While it takes none: if that last
        command was a safe one (the motor already held or released, as during start-up), the
        motor is safe now; else the driver's own timeout releases the motor
        ``driver_timeout_s`` after it (the time the motor is really safe when the link
        cannot carry the safe command)."""
        if sent and not self.config.dry_run:
            self._last_written_s, self._last_written_safe = t, state is not LoopState.RUN
            return
        if state is LoopState.RUN or sent:
            return
        if self._last_written_safe:
            self.supervisor.safe_command_sent(t)
            return
        release = self._last_written_s + self.config.safety.driver_timeout_s
        if t >= release:
            self.supervisor.driver_released(release)

    def step(self, k: int, t: float, lag_ms: float) -> None:
        """One tick at loop time ``t`` (s)."""
        start, cpu0 = self.clock(), time.thread_time()
        finite, measured = self._sense(t)
        state = self.supervisor.update(t, self._inputs(t, finite))
        desired, cmd, sent = self._act(t, state, measured)
        self._account_link(t, state, sent)
        step_ms = (self.clock() - start) * 1e3
        self.stats.step_cpu_ms.append((time.thread_time() - cpu0) * 1e3)
        self._record(k, t, lag_ms, step_ms, desired, cmd, sent, measured, state)

    def _record(
        self, k: int, t: float, lag_ms: float, step_ms: float, desired: float, cmd: float,
        sent: bool, measured: float, state: LoopState,
    ) -> None:  # fmt: skip
        st, m, e = self.stats, self.motor, self._estimate
        st.ticks += 1
        st.lag_ms.append(lag_ms)
        st.step_ms.append(step_ms)
        st.commands_sent += int(sent)
        measured_deg = math.degrees(measured)
        if math.isfinite(cmd):
            st.max_command_deg = max(st.max_command_deg, abs(cmd))
            if state is LoopState.RUN and math.isfinite(measured_deg):
                st.track_err_deg.append(cmd - measured_deg)
        if step_ms > self.config.period_s * 1e3:
            st.overruns += 1
        s = self.imu.sample
        imu6 = (*s.angles_deg, *s.rates_dps) if s is not None else (math.nan,) * 6
        est = (
            (e.phase_pct, e.speed_mps, e.ankle_angle_deg, e.ankle_velocity_dps)
            if e is not None
            else (math.nan,) * 4
        )
        health = self._health(t)
        sup = self.supervisor
        v = self.view
        v.t_s, v.phase_pct, v.speed_mps = t, est[0], est[1]
        v.desired_deg, v.measured_deg = (cmd if math.isfinite(cmd) else desired), measured_deg
        v.current_a, v.temperature_c = m.motor_current, m.winding_temperature
        v.torque_nm, v.motor_fault = m.output_torque, m.fault
        v.health, v.state, v.reason, v.overruns = (
            health,
            state.name.lower(),
            sup.reason,
            st.overruns,
        )
        if self.log is not None:
            ps = self.imu.stats
            truth = self.truth_deg(t) if self.truth_deg is not None else math.nan
            self.log.append(
                (
                    t, k, lag_ms, step_ms, self.imu.age_s() * 1e3, *imu6, *est,
                    HEALTH_CODES.get(health, 2), desired, cmd, float(sent), measured_deg,
                    m.motor_current, m.winding_temperature, m.fault, state.value,
                    REASONS.index(sup.reason) if sup.reason in REASONS else -1,
                    ps.checksum_errors + ps.implausible, ps.resyncs, truth,
                )
            )  # fmt: skip
        if self.on_tick is not None:
            self.on_tick(v)

    # --- the loop ------------------------------------------------------------------------------
    def run(self) -> LoopStats:
        """Tick until the duration is over or a stop is requested; then zero the motor."""
        period = self.config.period_s
        self.t0 = self.clock()
        if self.on_start is not None:
            self.on_start(self.t0)
        self._motor_seen = 0.0
        k = 0
        try:
            while self._stop_requested is None:
                slot = self.t0 + k * period
                now = self.clock()
                if now < slot:
                    time.sleep(slot - now)
                    now = self.clock()
                t = now - self.t0
                dur = self.config.duration_s
                if dur is not None and t >= dur:
                    break
                self.step(k, t, (now - slot) * 1e3)
                k += 1
                behind = int((self.clock() - self.t0) / period) - k
                if behind > 0:  # slots missed entirely: skip them, count them
                    self.stats.missed_slots += behind
                    self.stats.overruns += behind
                    k += behind
        finally:
            self._shutdown()
        return self.stats

    def _shutdown(self) -> None:
        t = self.clock() - self.t0
        self.supervisor.shutdown(t)
        if self.motor.is_streaming and self.motor.zero_current():
            self.supervisor.safe_command_sent(t)
        if self.log is not None:
            self.log.flush()

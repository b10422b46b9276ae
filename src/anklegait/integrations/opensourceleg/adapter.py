"""The ankle controller inside the Open-Source Leg SDK's ``SoftRealtimeLoop``.

Each tick of the SDK's loop (``dt = 1 / rate_hz``; the SDK handles SIGINT/SIGTERM):

1. read the IMU source; feed every new sample to the :class:`GaitEstimator`;
2. ``actuator.update()`` (the SDK's ``TMotorServoActuator``: the latest status frame its CAN
   listener parsed); our listener on the SDK's notifier times the status frames;
3. our :class:`~anklegait.hardware.safety.Supervisor` checks IMU age and validity,
   estimator health, motor feedback age, fault code, current, temperature;
4. ``run``: the estimate's ankle angle through the middle level (range, the actuator's peak
   speed) and the safety's command limiter goes to the motor's own position loop
   (``set_output_position``, POSITION mode); ``safe``: hold the measured angle or zero current;
   ``stop``: zero current (CURRENT mode) — the SDK raises on a command invalid in the mode;
5. the tick is kept (and, if asked, the SDK's ``LOGGER`` tracks it into its CSV).

The SDK's ``gear_ratio`` is the whole transmission, rotor to ankle (9 × 83/18), so the
SDK's ``output_position`` is the ankle angle. The SDK's own temperature stop
(``max_temperature``, it raises from ``update()``) is set above our supervisor's limit as a
backstop. In the SDK's offline mode (no CAN) the motor checks are off and commands go to
the SDK's stubs: the estimator, middle level and supervisor are what runs.
"""

from __future__ import annotations

import math
import signal
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from anklegait.control.estimator import GaitEstimator
from anklegait.control.midlevel import MidLevel
from anklegait.errors import ParameterError
from anklegait.hardware.protocols import can_servo as servo
from anklegait.hardware.safety import (
    REASONS,
    CommandLimiter,
    FaultEvent,
    Inputs,
    LoopState,
    SafetyConfig,
    Supervisor,
)
from anklegait.hardware.simulated.motor import BELT_RATIO, GEAR_RATIO
from anklegait.integrations.opensourceleg._sdk import sdk
from anklegait.integrations.opensourceleg.imu import ImuSource

#: Rotor to ankle: the AK10-9's planetary times the 83:18 belt (the SDK's ``gear_ratio``).
TRANSMISSION_RATIO = GEAR_RATIO * BELT_RATIO
#: Peak ankle speed (rad/s, Table 1): the middle level's rate limit.
PEAK_ANKLE_SPEED_RAD_S = 5.65
#: The columns of :attr:`OslRunResult.rows`.
ROW_COLUMNS = (
    "t_s", "state", "reason", "est_phase_pct", "est_speed_mps", "est_ankle_angle_deg",
    "desired_deg", "command_deg", "measured_deg", "motor_current_a", "motor_temperature_c",
    "truth_ankle_angle_deg", "step_ms",
)  # fmt: skip


@dataclass(frozen=True)
class OslAnkleConfig:
    """Loop rate (Hz), duration (s; None: until SIGINT), the supervisor's limits, the middle
    level's rate limit (rad/s) and range (deg), the SDK's temperature backstop above ours (°C)."""

    rate_hz: float = 100.0
    duration_s: float | None = 10.0
    safety: SafetyConfig = field(default_factory=SafetyConfig)
    rate_limit_rad_s: float = PEAK_ANKLE_SPEED_RAD_S
    range_deg: float = 50.0
    sdk_temperature_margin_c: float = 10.0

    def __post_init__(self) -> None:
        if not 10.0 <= self.rate_hz <= 1000.0:
            raise ParameterError(f"OslAnkleConfig.rate_hz: must be 10-1000 Hz, got {self.rate_hz}")
        if self.duration_s is not None and not self.duration_s > 0:
            raise ParameterError("OslAnkleConfig.duration_s: must be > 0 s")


def ak10_9(
    motor_id: int = 1, offline: bool = False, config: OslAnkleConfig = OslAnkleConfig()
) -> Any:
    """The SDK's ``TMotorServoActuator`` for an AK10-9 driving the ankle through the belt."""
    tm = sdk("opensourceleg.actuators.tmotor")
    return tm.TMotorServoActuator(
        tag="ankle",
        motor_type="AK10-9",
        motor_id=motor_id,
        gear_ratio=TRANSMISSION_RATIO,
        frequency=int(config.rate_hz),
        offline=offline,
        max_temperature=config.safety.max_temperature_c + config.sdk_temperature_margin_c,
    )


class StatusMonitor:
    """A listener on the SDK's CAN notifier: counts and times this motor's status frames."""

    def __init__(self, motor_id: int, clock: Callable[[], float] = time.monotonic) -> None:
        self.motor_id, self.clock = motor_id, clock
        self.frames = 0
        self.last_s = -math.inf

    def __call__(self, msg: Any) -> None:
        self.on_message_received(msg)

    def on_message_received(self, msg: Any) -> None:
        """Count a status frame of this motor."""
        packet, motor_id = servo.split_id(msg.arbitration_id)
        if msg.is_extended_id and packet == servo.STATUS_PACKET and motor_id == self.motor_id:
            self.frames += 1
            self.last_s = self.clock()

    def on_error(self, exc: Exception) -> None:
        """The notifier's error hook (nothing to do)."""

    def stop(self) -> None:
        """The notifier's stop hook (nothing to do)."""


@dataclass
class OslRunResult:
    """What a run did: counts, the supervisor's events, the ticks (:data:`ROW_COLUMNS`)."""

    offline: bool
    rate_hz: float
    rows: np.ndarray
    events: list[FaultEvent]
    imu_samples: int
    status_frames: int
    commands_sent: int
    mode_switches: list[str]
    sdk_errors: list[str]
    estimator: str

    def column(self, name: str) -> np.ndarray:
        """One column of :attr:`rows`."""
        return self.rows[:, ROW_COLUMNS.index(name)]

    @property
    def ticks(self) -> int:
        """Number of ticks."""
        return int(self.rows.shape[0])

    def state_seconds(self) -> dict[str, float]:
        """Time (s) in each supervisor state."""
        st = self.column("state")
        return {s.name.lower(): float(np.sum(st == s.value)) / self.rate_hz for s in LoopState}

    def _run_rms(self, a: str, b: str) -> float:
        run = self.column("state") == LoopState.RUN.value
        e = (self.column(a) - self.column(b))[run]
        e = e[np.isfinite(e)]
        return float(np.sqrt(np.mean(e**2))) if e.size else math.nan

    def tracking_rmse_deg(self) -> float:
        """RMS of command − measured angle over ``run`` ticks (deg)."""
        return self._run_rms("command_deg", "measured_deg")

    def truth_rmse_deg(self) -> float:
        """RMS of measured − the trial's true ankle angle over ``run`` ticks (deg)."""
        return self._run_rms("measured_deg", "truth_ankle_angle_deg")

    def summary(self) -> dict[str, str]:
        """The lines the example prints."""
        sec = self.state_seconds()
        step = self.column("step_ms")
        cmd = np.abs(self.column("command_deg"))
        cmd = cmd[np.isfinite(cmd)]
        return {
            "mode": "SDK offline mode" if self.offline else "CAN servo mode",
            "estimator": self.estimator,
            "ticks": f"{self.ticks} at {self.rate_hz:g} Hz",
            "time run / safe / stop (s)": " / ".join(
                f"{sec[k]:.2f}" for k in ("run", "safe", "stop")
            ),
            "events": ", ".join(f"{e.reason}@{e.detected_s:.2f}s" for e in self.events) or "none",
            "imu samples": str(self.imu_samples),
            "status frames received": str(self.status_frames),
            "commands sent": str(self.commands_sent),
            "mode switches": " -> ".join(self.mode_switches) or "none",
            "max |command| (deg)": f"{cmd.max():.2f}" if cmd.size else "nan",
            "tracking rmse command-measured (deg)": f"{self.tracking_rmse_deg():.3f}",
            "rmse measured-truth (deg)": f"{self.truth_rmse_deg():.3f}",
            "step p99 (ms)": f"{np.percentile(step, 99):.3f}" if step.size else "nan",
            "sdk errors": "; ".join(self.sdk_errors) or "none",
        }


class OslAnkleController:
    """The SDK actuator, an IMU source and an estimator in one loop (module docstring)."""

    def __init__(
        self,
        actuator: Any,
        imu: ImuSource,
        estimator: GaitEstimator,
        config: OslAnkleConfig = OslAnkleConfig(),
        truth_deg: Callable[[float], float] | None = None,
        track_in_sdk_logger: bool = False,
    ) -> None:
        self.actuator, self.imu, self.estimator, self.config = actuator, imu, estimator, config
        self.truth_deg = truth_deg
        self.track_in_sdk_logger = track_in_sdk_logger
        self.tm = sdk("opensourceleg.actuators.tmotor")
        self.modes = sdk("opensourceleg.actuators.base").CONTROL_MODES
        self.offline = bool(actuator.is_offline)
        self.supervisor = Supervisor(config.safety)
        self.limiter = CommandLimiter(config.safety.max_angle_deg, config.safety.max_rate_dps)
        self.midlevel = MidLevel(config.rate_limit_rad_s, config.range_deg, config.rate_hz)
        self.monitor: StatusMonitor | None = None
        self.on_start: Callable[[float], None] | None = None
        self.t0 = math.nan
        self._estimate: Any = None
        self._imu_seen = -math.inf
        self._imu_samples = 0
        self._finite = True
        self._resume = True
        self._hold_deg: float | None = None
        self._rows: list[tuple[float, ...]] = []
        self._commands = 0
        self._switches: list[str] = []
        self._sdk_errors: list[str] = []
        self._started = False
        self._t = 0.0

    # --- lifecycle -------------------------------------------------------------------------
    def start(self) -> None:
        """Start the actuator (SDK: power on, wait for status), listen to its status frames,
        command zero current."""
        if not self.offline:
            self.monitor = StatusMonitor(self.actuator.motor_id)
            self.tm.CANManagerServo().notifier.add_listener(self.monitor)
        self.actuator.start()
        self._started = True
        self._zero_current()

    def stop(self) -> None:
        """Zero current, then stop the actuator (SDK: power off)."""
        if not self._started:
            return
        self._zero_current()
        self.actuator.stop()
        if self.monitor is not None:
            self.tm.CANManagerServo().notifier.remove_listener(self.monitor)
        self._started = False

    def __enter__(self) -> OslAnkleController:
        self.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()

    # --- commands ----------------------------------------------------------------------------
    def _mode(self, mode: Any) -> None:
        if self.actuator.mode != mode:
            self.actuator.set_control_mode(mode)
            self._switches.append(mode.name.lower())

    def _zero_current(self) -> bool:
        self._mode(self.modes.CURRENT)
        self.actuator.set_motor_current(0.0)
        self._commands += 1
        return True

    def _position(self, deg: float) -> bool:
        self._mode(self.modes.POSITION)
        self.actuator.set_output_position(math.radians(deg))
        self._commands += 1
        return True

    # --- one tick ----------------------------------------------------------------------------
    def _sense(self, t: float) -> float:
        for ts, imu6 in self.imu.read(t):
            self._finite = all(math.isfinite(x) for x in imu6)
            self._estimate = self.estimator.step(ts, imu6)
            self._imu_seen = t
            self._imu_samples += 1
        try:
            self.actuator.update()
        except RuntimeError as exc:  # the SDK's own temperature stop
            if str(exc) not in self._sdk_errors:
                self._sdk_errors.append(str(exc))
        return math.degrees(self.actuator.output_position)

    def _inputs(self, t: float) -> Inputs:
        a = self.actuator
        if self.offline:  # no motor to hear from: its checks are off
            age, fault, cur, temp = 0.0, 0, 0.0, math.nan
        else:
            seen = self.monitor.last_s - self.t0 if self.monitor is not None else -math.inf
            info = a.error_info
            age, fault = t - seen, (info[0] if info else 0)
            cur, temp = a.motor_current, max(a.case_temperature, a.winding_temperature)
        return Inputs(
            imu_age_s=t - self._imu_seen,
            imu_finite=self._finite,
            health=self._health(t),
            motor_age_s=age,
            motor_fault=fault,
            motor_current_a=cur,
            motor_temperature_c=temp,
            imu_link_up=self.imu.link_ok,
        )

    def _health(self, t: float) -> str:
        if self._estimate is None:
            return "stale"
        now = str(getattr(self.estimator.health_at(t), "value", "ok"))
        last = str(getattr(self._estimate.health, "value", self._estimate.health))
        return now if now != "ok" else last

    def _act(self, state: LoopState, measured_deg: float) -> tuple[float, float]:
        """Send this tick's command; (desired deg from the middle level, command deg)."""
        e, dt = self._estimate, 1.0 / self.config.rate_hz
        if state is LoopState.RUN and e is not None:
            if self._resume:
                start = measured_deg if math.isfinite(measured_deg) else 0.0
                self.limiter.reset(start)
                self.midlevel.reset(math.radians(start))
                self._resume = False
            ref_rad, _ = self.midlevel.step(e.ankle_angle_deg, e.ankle_velocity_dps)
            desired = math.degrees(ref_rad)
            cmd = self.limiter(desired, dt)
            self._hold_deg = None
            self._position(cmd)
            return desired, cmd
        self._resume = True
        if state is LoopState.SAFE and self.config.safety.safe_mode == "hold":
            if self._hold_deg is None and math.isfinite(measured_deg):
                lim = self.config.safety.max_angle_deg
                self._hold_deg = max(-lim, min(lim, measured_deg))
            if self._hold_deg is not None:
                self._position(self._hold_deg)
                self.supervisor.safe_command_sent(self._t)
                return math.nan, self._hold_deg
        self._zero_current()
        self.supervisor.safe_command_sent(self._t)
        return math.nan, math.nan

    def step(self, t: float) -> None:
        """One tick at loop time ``t`` (s)."""
        start = time.perf_counter()
        self._t = t
        measured = self._sense(t)
        state = self.supervisor.update(t, self._inputs(t))
        desired, cmd = self._act(state, measured)
        step_ms = (time.perf_counter() - start) * 1e3
        self._record(t, state, desired, cmd, measured, step_ms)

    def _record(
        self, t: float, state: LoopState, desired: float, cmd: float, measured: float,
        step_ms: float,
    ) -> None:  # fmt: skip
        e, a = self._estimate, self.actuator
        est = (e.phase_pct, e.speed_mps, e.ankle_angle_deg) if e is not None else (math.nan,) * 3
        reason = self.supervisor.reason
        truth = self.truth_deg(t) if self.truth_deg is not None else math.nan
        temp = a.case_temperature
        self._rows.append(
            (
                t, float(state.value), float(REASONS.index(reason)) if reason in REASONS else -1.0,
                *est, desired, cmd, measured, a.motor_current, temp, truth, step_ms,
            )
        )  # fmt: skip

    # --- the SDK's loop ------------------------------------------------------------------------
    def run(self) -> OslRunResult:
        """Tick in the SDK's ``SoftRealtimeLoop`` until the duration or a signal; then zero
        current and enter ``stop``. The SDK's signal handlers are removed afterwards."""
        srl = sdk("opensourceleg.utilities.softrealtimeloop")
        saved = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)}
        logger = self._track() if self.track_in_sdk_logger else None
        loop = srl.SoftRealtimeLoop(
            dt=1.0 / self.config.rate_hz, report=False, maintain_original_phase=True
        )
        try:
            for t in loop:
                if self.t0 != self.t0:  # first tick: the loop's start on time.monotonic
                    self.t0 = loop.loop_start_time
                    if self.on_start is not None:
                        self.on_start(self.t0)
                dur = self.config.duration_s
                if dur is not None and t >= dur:
                    break
                self.step(t)
                if logger is not None:
                    logger.update()
        finally:
            self.supervisor.shutdown(self._rows[-1][0] if self._rows else 0.0)
            if self._started:
                self._zero_current()
            for s, h in saved.items():
                signal.signal(s, h)
            if logger is not None:
                logger.flush_buffer()
        return self.result()

    def _track(self) -> Any:
        """Track the tick in the SDK's logger (its CSV, beside its .log)."""
        logger = sdk("opensourceleg.logging.logger").LOGGER
        logger.reset()  # forget variables of an earlier run (the logger is a singleton)
        for i, name in enumerate(ROW_COLUMNS):
            logger.track_function(lambda i=i: self._rows[-1][i] if self._rows else math.nan, name)
        return logger

    def result(self) -> OslRunResult:
        """What the run did so far."""
        rows = np.asarray(self._rows, dtype=float).reshape(-1, len(ROW_COLUMNS))
        return OslRunResult(
            offline=self.offline,
            rate_hz=self.config.rate_hz,
            rows=rows,
            events=list(self.supervisor.events),
            imu_samples=self._imu_samples,
            status_frames=self.monitor.frames if self.monitor is not None else 0,
            commands_sent=self._commands,
            mode_switches=list(self._switches),
            sdk_errors=list(self._sdk_errors),
            estimator=str(getattr(self.estimator, "name", type(self.estimator).__name__)),
        )

"""The CubeMars AK10-9 over serial as an actuator (Open-Source Leg ``ActuatorBase`` names).

Positions and velocities: ``motor_*`` at the AK10-9's output shaft (after its 9:1 planetary,
where its encoder reports), ``output_*`` at the ankle after the belt (``gear_ratio``, 83:18).
Feedback is pipelined: each ``update()`` reads the reply to the previous tick's "get all
values" request and sends the next request, so it is at most one period old and the loop
never waits on the motor. Commands that are invalid in the present mode raise
:class:`ControlModeError` and are not sent.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from anklegait.errors import ParameterError
from anklegait.hardware.devices.base import CONTROL_MODES, ControlModeError, LinkedDevice
from anklegait.hardware.protocols import cubemars as cm
from anklegait.hardware.protocols.stats import ParserStats
from anklegait.hardware.transport import Transport


@dataclass(frozen=True)
class MotorConstants:
    """Motor figures (see ``docs/hardware.md``: Kt is uncertain, 0.16 Nm/A is the paper's)."""

    kt_nm_per_a: float = 0.16
    planetary_ratio: float = 9.0
    belt_ratio: float = 83.0 / 18.0
    max_current_a: float = 30.0
    max_winding_temperature_c: float = 80.0
    max_case_temperature_c: float = 80.0

    def __post_init__(self) -> None:
        for name, value in self.__dict__.items():
            if not (math.isfinite(value) and value > 0):
                raise ParameterError(f"MotorConstants.{name} must be finite and > 0, got {value}")

    @property
    def output_nm_per_a(self) -> float:
        """Torque at the motor's output shaft per amp of Iq (Nm/A)."""
        return self.kt_nm_per_a * self.planetary_ratio


_MODE_OF = {
    "set_motor_current": {CONTROL_MODES.CURRENT},
    "set_motor_torque": {CONTROL_MODES.CURRENT, CONTROL_MODES.TORQUE},
    "set_output_torque": {CONTROL_MODES.CURRENT, CONTROL_MODES.TORQUE},
    "set_motor_position": {CONTROL_MODES.POSITION},
    "set_output_position": {CONTROL_MODES.POSITION},
    "set_motor_velocity": {CONTROL_MODES.VELOCITY},
    "set_motor_voltage": {CONTROL_MODES.VOLTAGE},
    "set_motor_impedance": {CONTROL_MODES.IMPEDANCE},
    "set_output_impedance": {CONTROL_MODES.IMPEDANCE},
}


class CubeMarsActuator(LinkedDevice):
    """An AK-series motor on a serial transport."""

    def __init__(
        self,
        transport: Transport,
        *,
        tag: str = "motor",
        framing: cm.Framing = cm.Framing.V3,
        constants: MotorConstants = MotorConstants(),
        offline: bool = False,
    ) -> None:
        super().__init__(transport, tag)
        self.framing = framing
        self.constants = constants
        self.offline = offline
        self.parser = cm.CubeMarsParser()
        self.values: cm.MotorValues | None = None
        self.values_received = 0
        self.commands_sent = 0
        self._mode = CONTROL_MODES.IDLE
        self.last_command: tuple[str, float] | None = None

    @property
    def stats(self) -> ParserStats:
        """Parser counters of the reply stream."""
        return self.parser.stats

    @property
    def gear_ratio(self) -> float:
        """Motor output shaft to ankle (the belt)."""
        return self.constants.belt_ratio

    @property
    def mode(self) -> CONTROL_MODES:
        """The active control mode."""
        return self._mode

    # --- lifecycle -------------------------------------------------------------------------
    def start(self) -> None:
        """Open the link and ask for the first state."""
        self._open()
        self._send(cm.get_values(self.framing), count=False)

    def stop(self) -> None:
        """Zero current (limp) if the link is up and not offline (dry run), then close."""
        if self._started and self.transport.is_open and not self.offline:
            self._send(cm.set_current(0.0, self.framing), count=False)
        self._mode = CONTROL_MODES.IDLE
        self._close()

    def update(self) -> cm.MotorValues | None:
        """Read replies that arrived; send the next state request; return the latest state."""
        self._require_started()
        for frame in self.parser.feed(self.read_link()):
            if frame.command == cm.command_id("get_values", frame.framing):
                v = cm.decode_values(frame.payload)
                if v is not None:
                    self.values = v
                    self.values_received += 1
        self._send(cm.get_values(self.framing), count=False)
        return self.values

    def _send(self, frame: bytes, count: bool = True) -> bool:
        ok = self.write_link(frame)
        self.commands_sent += int(ok and count)
        return ok

    # --- modes and commands ----------------------------------------------------------------
    def set_control_mode(self, mode: CONTROL_MODES) -> None:
        """Switch mode; entering IDLE sends zero current."""
        self._mode = mode
        if mode is CONTROL_MODES.IDLE and self._started:
            self._send(cm.set_current(0.0, self.framing))

    def _guard(self, method: str) -> None:
        self._require_started()
        if self._mode not in _MODE_OF[method]:
            allowed = ", ".join(sorted(m.name for m in _MODE_OF[method]))
            raise ControlModeError(
                f"{self.tag}.{method}: not allowed in mode {self._mode.name} (needs {allowed})"
            )

    def _finite(self, method: str, value: float) -> None:
        if not math.isfinite(value):
            raise ParameterError(f"{self.tag}.{method}: value must be finite, got {value}")

    def _command(self, method: str, value: float, frame: bytes) -> bool:
        self.last_command = (method, value)
        return True if self.offline else self._send(frame)

    def _current(self, value: float) -> bool:
        lim = self.constants.max_current_a
        value = max(-lim, min(lim, value))
        return self._command("set_motor_current", value, cm.set_current(value, self.framing))

    def set_motor_current(self, value: float) -> bool:
        """Iq current (A, clamped to the limit); CURRENT mode. False if the link is down."""
        self._guard("set_motor_current")
        self._finite("set_motor_current", value)
        return self._current(value)

    def set_motor_torque(self, value: float) -> bool:
        """Torque at the motor output shaft (Nm) through Kt; CURRENT or TORQUE mode."""
        self._guard("set_motor_torque")
        self._finite("set_motor_torque", value)
        return self._current(value / self.constants.output_nm_per_a)

    def set_output_torque(self, value: float) -> bool:
        """Ankle torque (Nm); CURRENT or TORQUE mode."""
        self._guard("set_output_torque")
        return self.set_motor_torque(value / self.gear_ratio)

    def set_motor_position(self, value: float) -> bool:
        """Output-shaft position (rad) for the motor's own position PID; POSITION mode."""
        self._guard("set_motor_position")
        self._finite("set_motor_position", value)
        frame = cm.set_position(math.degrees(value), self.framing)
        return self._command("set_motor_position", value, frame)

    def set_output_position(self, value: float) -> bool:
        """Ankle position (rad); POSITION mode."""
        self._guard("set_output_position")
        self._finite("set_output_position", value)
        return self.set_motor_position(value * self.gear_ratio)

    def set_motor_velocity(self, value: float) -> bool:
        """Output-shaft velocity (rad/s), sent as ERPM; VELOCITY mode."""
        self._guard("set_motor_velocity")
        self._finite("set_motor_velocity", value)
        erpm = value * self.constants.planetary_ratio * cm.POLE_PAIRS * 60 / (2 * math.pi)
        return self._command("set_motor_velocity", value, cm.set_speed(erpm, self.framing))

    def set_motor_voltage(self, value: float) -> bool:
        """Duty cycle as a fraction of the bus (-1..1); VOLTAGE mode."""
        self._guard("set_motor_voltage")
        self._finite("set_motor_voltage", value)
        value = max(-1.0, min(1.0, value))
        return self._command("set_motor_voltage", value, cm.set_duty(value, self.framing))

    def set_motor_impedance(
        self, position_rad: float, velocity_rad_s: float, kp_nm_per_rad: float,
        kd_nm_s_per_rad: float, feedforward_nm: float = 0.0,
    ) -> bool:  # fmt: skip
        """Impedance about a set point at the motor's output shaft, closed by the driver's
        MIT mode (UART command 0x60, V3 framing only): ``τ = kp·(p − θ) + kd·(v − ω) + ff``
        (Nm, rad, rad/s); the feed-forward goes as current through Kt; IMPEDANCE mode.
        ASSUMPTION: the driver takes kp and kd in Nm/rad and Nm·s/rad at the output shaft
        and converts torque to current with its own Kt (hardware.md gives no units)."""
        self._guard("set_motor_impedance")
        values = (position_rad, velocity_rad_s, kp_nm_per_rad, kd_nm_s_per_rad, feedforward_nm)
        for v in values:
            self._finite("set_motor_impedance", v)
        if kp_nm_per_rad < 0 or kd_nm_s_per_rad < 0:
            raise ParameterError(
                f"{self.tag}.set_motor_impedance: kp and kd must be >= 0, got "
                f"{kp_nm_per_rad}, {kd_nm_s_per_rad}"
            )
        if self.framing is not cm.Framing.V3:
            raise ControlModeError(
                f"{self.tag}.set_motor_impedance: MIT mode over UART needs the V3 framing"
            )
        lim = self.constants.max_current_a
        i_ff = max(-lim, min(lim, feedforward_nm / self.constants.output_nm_per_a))
        frame = cm.mit_command(position_rad, velocity_rad_s, i_ff, kp_nm_per_rad,
                               kd_nm_s_per_rad)  # fmt: skip
        return self._command("set_motor_impedance", position_rad, frame)

    def set_output_impedance(
        self, position_rad: float, velocity_rad_s: float, stiffness_nm_per_rad: float,
        damping_nm_s_per_rad: float, feedforward_nm: float = 0.0,
    ) -> bool:  # fmt: skip
        """Impedance at the ankle (rad, rad/s, Nm/rad, Nm·s/rad, Nm), referred through the
        belt to the motor's output shaft; IMPEDANCE mode."""
        self._guard("set_output_impedance")
        n = self.gear_ratio
        return self.set_motor_impedance(
            position_rad * n, velocity_rad_s * n, stiffness_nm_per_rad / n**2,
            damping_nm_s_per_rad / n**2, feedforward_nm / n,
        )  # fmt: skip

    def brake(self, current_a: float) -> bool:
        """Current brake (A): allowed in any mode, used by the safety stop."""
        self._require_started()
        self._mode = CONTROL_MODES.IDLE
        return self._command("brake", current_a, cm.set_brake_current(current_a, self.framing))

    def zero_current(self) -> bool:
        """Zero current (limp): allowed in any mode, switches to IDLE."""
        self._require_started()
        self._mode = CONTROL_MODES.IDLE
        return self._command("zero_current", 0.0, cm.set_current(0.0, self.framing))

    def home(self, permanent: bool = False) -> bool:
        """Make the present position the origin."""
        self._require_started()
        return self._send(cm.set_origin(permanent, self.framing))

    # --- state (SI units) ------------------------------------------------------------------
    def _v(self, name: str) -> float:
        return float(getattr(self.values, name)) if self.values is not None else math.nan

    @property
    def motor_position(self) -> float:
        """Output-shaft position (rad)."""
        return math.radians(self._v("position_deg"))

    @property
    def output_position(self) -> float:
        """Ankle position (rad)."""
        return self.motor_position / self.gear_ratio

    @property
    def motor_velocity(self) -> float:
        """Output-shaft velocity (rad/s)."""
        v = self.values
        return v.output_speed_rad_s(gear=self.constants.planetary_ratio) if v else math.nan

    @property
    def output_velocity(self) -> float:
        """Ankle velocity (rad/s)."""
        return self.motor_velocity / self.gear_ratio

    @property
    def motor_current(self) -> float:
        """Iq (A)."""
        return self._v("iq_current_a")

    @property
    def motor_voltage(self) -> float:
        """Bus voltage (V)."""
        return self._v("input_voltage_v")

    @property
    def motor_torque(self) -> float:
        """Output-shaft torque from Iq and Kt (Nm)."""
        return self.motor_current * self.constants.output_nm_per_a

    @property
    def output_torque(self) -> float:
        """Ankle torque (Nm)."""
        return self.motor_torque * self.gear_ratio

    @property
    def case_temperature(self) -> float:
        """MOSFET temperature (°C)."""
        return self._v("mosfet_temperature_c")

    @property
    def winding_temperature(self) -> float:
        """Motor temperature (°C)."""
        return self._v("motor_temperature_c")

    @property
    def max_case_temperature(self) -> float:
        """Case (MOSFET) temperature limit (°C)."""
        return self.constants.max_case_temperature_c

    @property
    def max_winding_temperature(self) -> float:
        """Winding temperature limit (°C)."""
        return self.constants.max_winding_temperature_c

    @property
    def is_offline(self) -> bool:
        """True in a dry run: commands are computed and checked, never sent."""
        return self.offline

    @property
    def fault(self) -> int:
        """The reply's fault code (0: none)."""
        return int(self.values.fault_code) if self.values is not None else 0

"""Simulated AK10-9 in CubeMars servo mode on a python-can bus, its state driven by a plant.

The device side of :mod:`anklegait.hardware.protocols.can_servo`: it decodes the host's
extended-id frames (current, speed, position, origin, the SDK's power on/off and mode
switch), runs the driver's loop for the active mode at 1 kHz on the prosthesis plant
(:class:`anklegait.sim.plant.Plant`; position through the tuned driver PID of
:func:`anklegait.hardware.simulated.prosthesis.plant_and_pid`, speed through a
proportional loop, current directly) and uploads a status frame at ``status_rate_hz`` once
powered on. Status units follow the SDK's reading: position in degrees and speed in ERPM,
both of the rotor (the plant's ``motor_angle_rad``), relative to the origin; current A;
the plant's winding temperature °C.

As in CubeMars' table, a set-point packet selects its mode; the SDK's packet-7 mode switch
is not a CubeMars command and is only recorded (:attr:`SimulatedServoMotor.mode_requests`),
so "idle" through the SDK releases nothing: zero current must be commanded. With
``command_timeout_s`` set, no set-point for that long releases the motor (ASSUMPTION, as for
the serial motor: a driver setting, off by default here).

Run it on a thread (:meth:`start` / :meth:`stop`, or as a context manager) against wall
time, or step it by hand (:meth:`handle` and :meth:`tick` with any clock) in tests.
"""

from __future__ import annotations

import math
import threading
import time
from collections import deque
from collections.abc import Callable
from typing import Any

from anklegait.errors import ParameterError
from anklegait.hardware.protocols import can_servo as servo
from anklegait.hardware.simulated.motor import BELT_RATIO, DRIVER_DT_S, GEAR_RATIO
from anklegait.hardware.simulated.plant_api import PidLike, PlantLike, advance_plant

#: Proportional gain of the driver's speed loop (A per rotor rad/s), as the serial motor's.
SPEED_GAIN_A_S_PER_RAD = 0.05


class SimulatedServoMotor:
    """The device side of a simulated servo-mode AK10-9 (see the module docstring)."""

    def __init__(
        self,
        bus: Any,
        plant: PlantLike,
        pid: PidLike,
        *,
        motor_id: int = 1,
        load_torque_nm: Callable[[float], float] | None = None,
        current_limit_a: float = 30.0,
        status_rate_hz: float = 500.0,
        position_scale: float = servo.SDK_POSITION_SCALE,
        command_timeout_s: float | None = None,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        if not status_rate_hz > 0:
            raise ParameterError(f"status_rate_hz: must be > 0, got {status_rate_hz}")
        self.bus, self.plant, self.pid = bus, plant, pid
        self.motor_id = motor_id
        self.load_torque_nm = load_torque_nm or (lambda t: 0.0)
        self.current_limit_a = current_limit_a
        self.status_period_s = 1.0 / status_rate_hz
        self.position_scale = position_scale
        self.command_timeout_s = command_timeout_s
        self.clock = clock
        self.powered = False
        self.mode = "idle"
        self.setpoint = 0.0
        self.origin_rad = 0.0  # rotor angle of the origin
        self.error_code = 0  # a test may set a fault code the status then carries
        self.received: deque[tuple[float, servo.ServoCommand]] = deque(maxlen=100_000)
        self.mode_requests: list[str] = []
        self.status_sent = 0
        self.current_cmd_a = 0.0
        self._t_plant: float | None = None
        self._next_status: float | None = None
        self._last_setpoint_s: float | None = None
        self._thread: threading.Thread | None = None
        self._stop = threading.Event()
        self._lock = threading.Lock()

    # --- protocol ------------------------------------------------------------------------
    def handle(self, msg: Any, now_s: float) -> None:
        """Apply one host frame (other motors' frames and status frames are ignored)."""
        if not msg.is_extended_id:
            return
        motor_id, cmd = servo.decode_command(msg.arbitration_id, msg.data, self.position_scale)
        if cmd is None or motor_id != self.motor_id:
            return
        self.received.append((now_s, cmd))
        with self._lock:
            self._apply(cmd, now_s)

    def _apply(self, cmd: servo.ServoCommand, now_s: float) -> None:
        kind = cmd.kind
        if kind == "power-on":
            self.powered, self._next_status = True, now_s
        elif kind == "power-off":
            self.powered, self.mode, self.setpoint = False, "idle", 0.0
        elif kind == "mode":
            self.mode_requests.append(str(cmd.value))
        elif kind == "origin":
            self.origin_rad = self.plant.state.motor_angle_rad
        elif kind in ("current", "rpm", "position") and self.powered:
            if kind == "position" and self.mode != "position":
                self.pid.reset(self._ankle_rad())
            self.mode, self.setpoint = kind, float(cmd.value)  # type: ignore[arg-type]
            self._last_setpoint_s = now_s

    def _ankle_rad(self) -> float:
        """The ankle angle as the encoder sees it (rotor / planetary / belt)."""
        return self.plant.state.motor_angle_rad / GEAR_RATIO / BELT_RATIO

    def status(self) -> servo.ServoStatus:
        """The status frame's fields for the present plant state."""
        st = self.plant.state
        return servo.ServoStatus(
            position_deg=math.degrees(st.motor_angle_rad - self.origin_rad),
            speed_erpm=servo.erpm_from_rad_s(st.motor_velocity_rad_s),
            current_a=st.current_a,
            temperature_c=st.winding_temp_c,
            error=self.error_code,
        )

    def _send_status(self) -> None:
        import can

        data = servo.pack_status(self.status())
        arb = servo.arbitration_id(servo.STATUS_PACKET, self.motor_id)
        self.bus.send(can.Message(arbitration_id=arb, data=data, is_extended_id=True))
        self.status_sent += 1

    # --- driver and plant ------------------------------------------------------------------
    def _driver_period(self, t_s: float) -> None:
        """One 1 ms driver period at plant time ``t_s``: the current command, the plant step."""
        self.current_cmd_a = self.driver_current_a()
        self.plant.step(self.current_cmd_a, DRIVER_DT_S, self.load_torque_nm(t_s))

    def driver_current_a(self) -> float:
        """The current the driver asks of the plant in the active mode (A, limited)."""
        st, lim = self.plant.state, self.current_limit_a
        if not self.powered or self.mode == "idle":
            return 0.0
        if self.mode == "current":
            i = self.setpoint
        elif self.mode == "rpm":
            w_ref = servo.rad_s_from_erpm(self.setpoint)
            i = SPEED_GAIN_A_S_PER_RAD * (w_ref - st.motor_velocity_rad_s)
        else:  # position: rotor degrees from the origin, to the ankle frame of the PID
            ref = (math.radians(self.setpoint) + self.origin_rad) / GEAR_RATIO / BELT_RATIO
            y = self._ankle_rad()
            i = self.pid.step(ref, 0.0, y, y)
        return max(-lim, min(lim, i))

    def tick(self, now_s: float) -> None:
        """Step the plant to ``now_s`` in 1 ms driver periods; upload the status when due."""
        with self._lock:
            last, timeout = self._last_setpoint_s, self.command_timeout_s
            if timeout is not None and last is not None and now_s - last >= timeout:
                self.mode, self.setpoint, self._last_setpoint_s = "idle", 0.0, None
            self._t_plant = advance_plant(self._t_plant, now_s, DRIVER_DT_S, self._driver_period)
            due = self.powered and self._next_status is not None and now_s >= self._next_status
        if due:
            self._send_status()
            assert self._next_status is not None
            self._next_status = max(self._next_status + self.status_period_s, now_s)

    # --- thread --------------------------------------------------------------------------
    def _run(self) -> None:
        while not self._stop.is_set():
            msg = self.bus.recv(DRIVER_DT_S / 2)
            now = self.clock()
            while msg is not None:
                self.handle(msg, now)
                msg = self.bus.recv(0.0)
            self.tick(now)

    def start(self) -> SimulatedServoMotor:
        """Serve the bus on a daemon thread against ``clock`` (wall time)."""
        if self._thread is None:
            self._stop.clear()
            self._thread = threading.Thread(target=self._run, name="sim-ak10-9", daemon=True)
            self._thread.start()
        return self

    def stop(self) -> None:
        """Stop the thread (the bus stays open: its owner shuts it down)."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=2.0)
            self._thread = None

    def __enter__(self) -> SimulatedServoMotor:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()

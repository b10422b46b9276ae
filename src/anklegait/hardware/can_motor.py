"""AK10-9 in MIT mode on a CAN bus (python-can, the ``hardware`` extra), for users on CAN.

The bus is any ``can.BusABC`` (SocketCAN, a USB adapter, or the ``virtual`` interface the
tests use). Commands go to arbitration id ``motor_id``; replies carry the id in byte 0.
"""

from __future__ import annotations

from typing import Any

from anklegait.hardware.protocols import can_mit as mit


def _message(arbitration_id: int, data: bytes) -> Any:
    from anklegait._extras import require

    can = require("can", "hardware")
    return can.Message(arbitration_id=arbitration_id, data=data, is_extended_id=False)


class MitCanMotor:
    """Host side of one motor: enter/exit/zero, send set-points, read state replies."""

    def __init__(self, bus: Any, motor_id: int, limits: mit.MitLimits = mit.AK10_9) -> None:
        self.bus = bus
        self.motor_id = motor_id
        self.limits = limits
        self.last_reply: mit.MitReply | None = None

    def _send(self, data: bytes) -> None:
        self.bus.send(_message(self.motor_id, data))

    def enter(self) -> None:
        """Enter MIT mode."""
        self._send(mit.ENTER)

    def exit(self) -> None:
        """Leave MIT mode (the motor goes limp)."""
        self._send(mit.EXIT)

    def zero(self) -> None:
        """Make the present position zero."""
        self._send(mit.ZERO)

    def command(self, cmd: mit.MitCommand) -> None:
        """Send one set-point."""
        self._send(mit.pack_command(cmd, self.limits))

    def poll(self, timeout_s: float = 0.0) -> mit.MitReply | None:
        """The next reply from this motor (None on timeout)."""
        msg = self.bus.recv(timeout_s)
        while msg is not None:
            reply = mit.unpack_reply(bytes(msg.data), self.limits)
            if reply is not None and reply.motor_id == self.motor_id:
                self.last_reply = reply
                return reply
            msg = self.bus.recv(0.0)
        return None


def serve_mit_once(bus: Any, state: mit.MitReply, timeout_s: float = 0.1) -> mit.MitCommand | None:
    """Device side (tests, simulations): read one command, answer with ``state``."""
    msg = bus.recv(timeout_s)
    if msg is None or len(msg.data) != 8:
        return None
    cmd = mit.unpack_command(bytes(msg.data))
    bus.send(_message(state.motor_id, mit.pack_reply(state)))
    return cmd

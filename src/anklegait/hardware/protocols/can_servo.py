"""CubeMars AK-series servo mode over CAN (1 Mbit/s, extended ids): commands and status.

``docs/hardware.md`` has no servo-mode CAN tables; this module follows the packing of the
Open-Source Leg SDK (``opensourceleg.actuators.tmotor.CANManagerServo``, 3.5.0), so that our
driver and the SDK speak to the same motor the same way:

* every frame has an extended id ``(packet << 8) | motor_id``;
* commands (big-endian int32 payloads): set current ``A × 1000`` (packet 1), set speed
  ``ERPM`` (packet 3), set position ``degrees × position_scale`` (packet 4; the SDK packs
  ``× 10``, 0.1° steps, and notes that the manufacturer's table gives ``× 1,000,000``: keep
  the scale a parameter), set origin (packet 5, one byte: 0 temporary, 1 permanent);
* status (8 bytes, big-endian): position int16 ``× 0.1`` degrees, speed int16 ``× 10`` ERPM,
  current int16 ``× 0.01`` A, temperature int8 °C, error code uint8; the motor sends it with
  packet id :data:`STATUS_PACKET` (ASSUMPTION: 0x29, CubeMars' upload id; the SDK reads only
  the low byte of the id);
* the SDK's own extras, decoded here because the SDK sends them: power on / off as the
  8-byte ``FF×7 FC`` / ``FF×7 FD`` on packet 0, and a mode switch on packet 7 with one byte
  (the mode: 1 current, 3 velocity, 4 position, 7 idle), which is not in CubeMars' table.

Units follow the SDK's reading of the status: position and speed are of the shaft the SDK
calls the motor (the rotor side; the SDK divides both by its ``gear_ratio``), ERPM is
electrical rpm (mechanical rpm × pole pairs).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import IntEnum

from anklegait.errors import ParameterError
from anklegait.hardware.protocols.can_mit import CommandValueError


class Packet(IntEnum):
    """Servo-mode packet ids (the high bits of the extended id)."""

    SET_DUTY = 0
    SET_CURRENT = 1
    SET_CURRENT_BRAKE = 2
    SET_RPM = 3
    SET_POS = 4
    SET_ORIGIN_HERE = 5
    SET_POS_SPD = 6
    SET_MODE = 7  # the SDK's mode switch (not a CubeMars packet)


#: Packet id of the status frame the motor uploads (ASSUMPTION, see the module docstring).
STATUS_PACKET = 0x29
#: Control modes of the SDK's mode switch (``ServoControlMode`` values).
MODES = {1: "current", 3: "velocity", 4: "position", 7: "idle"}
POWER_ON = bytes([0xFF] * 7 + [0xFC])
POWER_OFF = bytes([0xFF] * 7 + [0xFD])
#: The SDK's position scale (0.1° per count).
SDK_POSITION_SCALE = 10.0
#: AK10-9 pole pairs (``docs/hardware.md`` §3).
POLE_PAIRS = 21
_INT16 = (-(1 << 15), (1 << 15) - 1)
_INT32 = (-(1 << 31), (1 << 31) - 1)


def arbitration_id(packet: int, motor_id: int) -> int:
    """The extended id ``(packet << 8) | motor_id``."""
    if not 0 <= motor_id <= 0xFF:
        raise ParameterError(f"motor_id: must be 0-255, got {motor_id}")
    return (int(packet) << 8) | motor_id


def split_id(arb_id: int) -> tuple[int, int]:
    """``(packet, motor_id)`` of an extended id."""
    return (arb_id >> 8) & 0xFFFFF, arb_id & 0xFF


def _int(x: float, what: str, bounds: tuple[int, int]) -> int:
    if not math.isfinite(x):
        raise CommandValueError(f"servo {what}: {x} is not a finite value to encode")
    code = int(x)  # the SDK truncates toward zero (int()), so do we
    if not bounds[0] <= code <= bounds[1]:
        raise CommandValueError(f"servo {what}: {x} is outside the field's range")
    return code


def pack_int32(code: int) -> bytes:
    """Big-endian two's-complement int32."""
    return int(code).to_bytes(4, "big", signed=True)


def current_payload(current_a: float) -> bytes:
    """Set current: A × 1000 (mA) as int32."""
    return pack_int32(_int(current_a * 1000.0, "current", _INT32))


def rpm_payload(erpm: float) -> bytes:
    """Set speed: electrical rpm as int32."""
    return pack_int32(_int(erpm, "speed", _INT32))


def position_payload(deg: float, scale: float = SDK_POSITION_SCALE) -> bytes:
    """Set position: degrees × ``scale`` as int32."""
    return pack_int32(_int(deg * scale, "position", _INT32))


@dataclass(frozen=True)
class ServoCommand:
    """A decoded host frame: ``kind`` (current, rpm, position, origin, mode, power-on,
    power-off, duty, brake, pos-spd) and its value (A, ERPM, deg, origin byte, mode name)."""

    kind: str
    value: float | str | None = None


def decode_command(
    arb_id: int, data: bytes, scale: float = SDK_POSITION_SCALE
) -> tuple[int, ServoCommand | None]:
    """``(motor_id, command)`` of a host frame (None: not a servo-mode command)."""
    packet, motor_id = split_id(arb_id)
    d = bytes(data)
    if packet == Packet.SET_DUTY and d in (POWER_ON, POWER_OFF):
        return motor_id, ServoCommand("power-on" if d == POWER_ON else "power-off")
    value = int.from_bytes(d[:4], "big", signed=True) if len(d) >= 4 else None
    if packet == Packet.SET_MODE and len(d) == 1:
        return motor_id, ServoCommand("mode", MODES.get(d[0], f"unknown-{d[0]}"))
    if packet == Packet.SET_ORIGIN_HERE and len(d) == 1:
        return motor_id, ServoCommand("origin", float(d[0]))
    if value is None:
        return motor_id, None
    kinds = {
        Packet.SET_CURRENT: ("current", value / 1000.0),
        Packet.SET_RPM: ("rpm", float(value)),
        Packet.SET_POS: ("position", value / scale),
        Packet.SET_DUTY: ("duty", value / 100000.0),
        Packet.SET_CURRENT_BRAKE: ("brake", value / 1000.0),
        Packet.SET_POS_SPD: ("pos-spd", value / 10000.0),
    }
    if packet not in kinds:
        return motor_id, None
    kind, v = kinds[Packet(packet)]
    return motor_id, ServoCommand(kind, v)


@dataclass(frozen=True)
class ServoStatus:
    """A status frame: position (deg), speed (ERPM), current (A), temperature (°C), error."""

    position_deg: float
    speed_erpm: float
    current_a: float
    temperature_c: float
    error: int = 0


def _clamp16(x: float) -> int:
    if not math.isfinite(x):
        raise CommandValueError(f"servo status: {x} is not finite")
    return max(_INT16[0], min(_INT16[1], round(x)))


def pack_status(s: ServoStatus) -> bytes:
    """The 8 status bytes (each field rounded to its step and clamped to int16)."""
    return (
        _clamp16(s.position_deg * 10.0).to_bytes(2, "big", signed=True)
        + _clamp16(s.speed_erpm / 10.0).to_bytes(2, "big", signed=True)
        + _clamp16(s.current_a * 100.0).to_bytes(2, "big", signed=True)
        + bytes([max(-128, min(127, round(s.temperature_c))) & 0xFF, s.error & 0xFF])
    )


def unpack_status(data: bytes) -> ServoStatus | None:
    """The status of 8 bytes (None for another length); the inverse of :func:`pack_status`
    to the field's step (0.1°, 10 ERPM, 0.01 A, 1 °C)."""
    d = bytes(data)
    if len(d) != 8:
        return None
    temp = d[6] - 256 if d[6] > 127 else d[6]
    return ServoStatus(
        int.from_bytes(d[0:2], "big", signed=True) * 0.1,
        int.from_bytes(d[2:4], "big", signed=True) * 10.0,
        int.from_bytes(d[4:6], "big", signed=True) * 0.01,
        float(temp),
        d[7],
    )


def erpm_from_rad_s(rotor_rad_s: float, pole_pairs: int = POLE_PAIRS) -> float:
    """Electrical rpm of a rotor speed (rad/s)."""
    return rotor_rad_s * 60.0 / (2.0 * math.pi) * pole_pairs


def rad_s_from_erpm(erpm: float, pole_pairs: int = POLE_PAIRS) -> float:
    """Rotor speed (rad/s) of an electrical rpm."""
    return erpm * 2.0 * math.pi / (60.0 * pole_pairs)

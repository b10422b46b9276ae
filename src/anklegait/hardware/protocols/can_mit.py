"""CubeMars AK10-9 MIT mode over CAN (1 Mbit/s): the 8-byte command and 6-byte reply.

Command (older firmware order): position 16 bits, velocity 12, Kp 12, Kd 12, torque 12,
packed ``P[15:8] P[7:0] V[11:4] V[3:0]|Kp[11:8] Kp[7:0] Kd[11:4] Kd[3:0]|T[11:8] T[7:0]``.
V3 firmware reorders the fields to Kp, Kd, P, V, T (same widths, same nibble packing).
Reply (public driver code, not in the manual excerpt): ``id, P[15:8], P[7:0], V[11:4],
V[3:0]|T[11:8], T[7:0]`` plus, on newer firmware, temperature (°C + 40) and error bytes.
``float_to_uint(x) = (x − min) × ((1 << bits) / span)`` as in ``docs/hardware.md``
(clamped to the top code; the mini-cheetah code divides by ``(1 << bits) − 1`` instead —
the ``full_scale`` parameter picks either).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from anklegait._checks import check_positive
from anklegait.errors import AnkleGaitError, ParameterError


class CommandValueError(AnkleGaitError, ValueError):
    """A command value cannot be encoded (not finite, or outside the field's range)."""


ENTER = bytes([0xFF] * 7 + [0xFC])
EXIT = bytes([0xFF] * 7 + [0xFD])
ZERO = bytes([0xFF] * 7 + [0xFE])


@dataclass(frozen=True)
class MitLimits:
    """Ranges of the MIT-mode fields (AK10-9 defaults): rad, rad/s, Nm, Nm/rad, Nm·s/rad.

    ``temperature_offset_c``: what the reply's temperature byte carries above the winding
    temperature (°C). Default 0, the manufacturer's: the AK Series Actuator Driver Manual
    V1.0.8 (whose MIT layout this module implements and whose module table lists the AK10-9)
    defines the 6-byte MIT reply's DATA[6] as "motor temperature" with no offset, and its
    CAN receive routine reads ``motor_temp = Data[6]`` as it is. It is also the fail-safe
    choice: should a firmware send °C + 40, a raw reading is 40 °C high and the
    over-temperature stop comes early, never late. 40 (byte = °C + 40) remains for firmware
    documented that way; check a reply against a known temperature on yours.
    """

    position_rad: float = 12.5
    velocity_rad_s: float = 50.0
    torque_nm: float = 65.0
    kp_max: float = 500.0
    kd_max: float = 5.0
    full_scale: str = "pow2"
    temperature_offset_c: float = 0.0

    def __post_init__(self) -> None:
        offset = self.temperature_offset_c
        if not 0.0 <= offset <= 255.0:
            raise ParameterError(
                f"MitLimits.temperature_offset_c: must be in [0, 255], got {offset}"
            )
        if self.full_scale not in ("pow2", "pow2_minus_1"):
            raise ParameterError("MitLimits.full_scale must be 'pow2' or 'pow2_minus_1'")
        check_positive(self, ("position_rad", "velocity_rad_s", "torque_nm", "kp_max", "kd_max"))


#: The MIT reply's temperature offsets and their sources, by firmware (docs/hardware.md).
TEMPERATURE_OFFSET_SOURCES: dict[float, str] = {
    0.0: (
        "byte = degC raw: the AK Series Actuator Driver Manual V1.0.8, MIT reply DATA[6] "
        "'motor temperature' (no offset) and its receive routine (Data[6] as it is); the "
        "widely used public AK-series CAN driver reads it so too"
    ),
    40.0: (
        "byte = degC + 40: a layout some public driver code assumes for other firmware; "
        "check a reply at a known temperature before relying on it"
    ),
}


def temperature_source(limits: MitLimits) -> str:
    """Which offset ``limits`` reads the MIT reply's temperature byte with, and its source."""
    offset = limits.temperature_offset_c
    source = TEMPERATURE_OFFSET_SOURCES.get(offset, "set by the user")
    return f"MIT reply temperature offset {offset:g} degC ({source})"


AK10_9 = MitLimits()


def _steps(bits: int, limits: MitLimits) -> int:
    return (1 << bits) - (0 if limits.full_scale == "pow2" else 1)


def float_to_uint(
    x: float, lo: float, hi: float, bits: int, limits: MitLimits = AK10_9, what: str = "value"
) -> int:
    """Quantise ``x`` in [lo, hi] to an unsigned ``bits``-bit code (clamped); a non-finite
    ``x`` raises :class:`CommandValueError` naming ``what``."""
    if not math.isfinite(x):
        raise CommandValueError(f"MIT {what}: {x} is not a finite value to encode")
    span = hi - lo
    # multiply before dividing, as the manufacturer's driver does: (hi - lo) * steps / span
    # is then exactly steps (Kp 500 of 500 -> 4095, not 4094 from 500 * (4095 / 500))
    code = int((min(max(x, lo), hi) - lo) * _steps(bits, limits) / span)
    return min(code, (1 << bits) - 1)


def uint_to_float(code: int, lo: float, hi: float, bits: int, limits: MitLimits = AK10_9) -> float:
    """The value of an unsigned ``bits``-bit code in [lo, hi]."""
    return code * (hi - lo) / _steps(bits, limits) + lo


@dataclass(frozen=True)
class MitCommand:
    """One MIT-mode set-point: position (rad), velocity (rad/s), gains, feed-forward (Nm)."""

    position_rad: float
    velocity_rad_s: float
    kp: float
    kd: float
    torque_nm: float

    def __post_init__(self) -> None:
        for name in ("position_rad", "velocity_rad_s", "kp", "kd", "torque_nm"):
            value = getattr(self, name)
            if not math.isfinite(value):
                raise CommandValueError(f"MitCommand.{name}: {value} is not finite")


def _codes(cmd: MitCommand, lim: MitLimits) -> tuple[int, int, int, int, int]:
    return (
        float_to_uint(cmd.position_rad, -lim.position_rad, lim.position_rad, 16, lim),
        float_to_uint(cmd.velocity_rad_s, -lim.velocity_rad_s, lim.velocity_rad_s, 12, lim),
        float_to_uint(cmd.kp, 0.0, lim.kp_max, 12, lim),
        float_to_uint(cmd.kd, 0.0, lim.kd_max, 12, lim),
        float_to_uint(cmd.torque_nm, -lim.torque_nm, lim.torque_nm, 12, lim),
    )


def pack_command(cmd: MitCommand, limits: MitLimits = AK10_9, v3: bool = False) -> bytes:
    """The 8 data bytes of an MIT command (``v3`` selects the Kp, Kd, P, V, T order)."""
    p, v, kp, kd, t = _codes(cmd, limits)
    if v3:
        return bytes(
            [
                kp >> 4,
                ((kp & 0xF) << 4) | (kd >> 8),
                kd & 0xFF,
                p >> 8,
                p & 0xFF,
                v >> 4,
                ((v & 0xF) << 4) | (t >> 8),
                t & 0xFF,
            ]
        )
    return bytes(
        [
            p >> 8,
            p & 0xFF,
            v >> 4,
            ((v & 0xF) << 4) | (kp >> 8),
            kp & 0xFF,
            kd >> 4,
            ((kd & 0xF) << 4) | (t >> 8),
            t & 0xFF,
        ]
    )


def unpack_command(data: bytes, limits: MitLimits = AK10_9, v3: bool = False) -> MitCommand:
    """Inverse of :func:`pack_command` (to the quantisation step)."""
    if len(data) != 8:
        raise ParameterError(f"data: an MIT command has 8 bytes, got {len(data)}")
    d = data
    if v3:
        kp = (d[0] << 4) | (d[1] >> 4)
        kd = ((d[1] & 0xF) << 8) | d[2]
        p = (d[3] << 8) | d[4]
        v = (d[5] << 4) | (d[6] >> 4)
        t = ((d[6] & 0xF) << 8) | d[7]
    else:
        p = (d[0] << 8) | d[1]
        v = (d[2] << 4) | (d[3] >> 4)
        kp = ((d[3] & 0xF) << 8) | d[4]
        kd = (d[5] << 4) | (d[6] >> 4)
        t = ((d[6] & 0xF) << 8) | d[7]
    lim = limits
    return MitCommand(
        uint_to_float(p, -lim.position_rad, lim.position_rad, 16, lim),
        uint_to_float(v, -lim.velocity_rad_s, lim.velocity_rad_s, 12, lim),
        uint_to_float(kp, 0.0, lim.kp_max, 12, lim),
        uint_to_float(kd, 0.0, lim.kd_max, 12, lim),
        uint_to_float(t, -lim.torque_nm, lim.torque_nm, 12, lim),
    )


@dataclass(frozen=True)
class MitReply:
    """The motor's MIT-mode state reply (rad, rad/s, Nm, °C, error code)."""

    motor_id: int
    position_rad: float
    velocity_rad_s: float
    torque_nm: float
    temperature_c: float | None = None
    error_code: int | None = None


def pack_reply(reply: MitReply, limits: MitLimits = AK10_9) -> bytes:
    """The reply bytes (6, or 8 with temperature and error)."""
    lim = limits
    p = float_to_uint(
        reply.position_rad, -lim.position_rad, lim.position_rad, 16, lim, "MitReply.position_rad"
    )
    v = float_to_uint(
        reply.velocity_rad_s, -lim.velocity_rad_s, lim.velocity_rad_s, 12, lim,
        "MitReply.velocity_rad_s",
    )  # fmt: skip
    t = float_to_uint(reply.torque_nm, -lim.torque_nm, lim.torque_nm, 12, lim, "MitReply.torque_nm")
    if reply.temperature_c is not None and not math.isfinite(reply.temperature_c):
        raise CommandValueError(f"MitReply.temperature_c: {reply.temperature_c} is not finite")
    out = bytes([reply.motor_id, p >> 8, p & 0xFF, v >> 4, ((v & 0xF) << 4) | (t >> 8), t & 0xFF])
    if reply.temperature_c is not None:
        byte = round(reply.temperature_c + lim.temperature_offset_c)
        out += bytes([min(max(byte, 0), 255), reply.error_code or 0])
    return out


def unpack_reply(data: bytes, limits: MitLimits = AK10_9) -> MitReply | None:
    """The reply, or None for a frame of the wrong length."""
    if len(data) not in (6, 8):
        return None
    lim, d = limits, data
    p = (d[1] << 8) | d[2]
    v = (d[3] << 4) | (d[4] >> 4)
    t = ((d[4] & 0xF) << 8) | d[5]
    temp = float(d[6] - lim.temperature_offset_c) if len(d) == 8 else None
    err = d[7] if len(d) == 8 else None
    return MitReply(
        d[0],
        uint_to_float(p, -lim.position_rad, lim.position_rad, 16, lim),
        uint_to_float(v, -lim.velocity_rad_s, lim.velocity_rad_s, 12, lim),
        uint_to_float(t, -lim.torque_nm, lim.torque_nm, 12, lim),
        temp,
        err,
    )

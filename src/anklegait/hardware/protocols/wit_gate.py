"""A plausibility gate for WIT packets: what the vendor's 1-byte checksum lets through.

The WIT checksum is the sum of ten bytes modulo 256, so two flipped bits of the same weight
in opposite directions (or two top bits) cancel: about 0.7 % of frames with 1-4 flipped bits
pass it. No range check on the words helps for the motion channels, because the int16
scalings span exactly the sensor's full scale (±16 g, ±2000 °/s, ±180°): every word decodes
to a possible value. What a flipped bit does produce is a *jump*: a top bit of a word moves
the value by a large fraction of full scale from one frame to the next, which neither a body
nor a chip can do in one period. :class:`WitGate` therefore rejects

- a frame whose temperature word is outside the chip's operating range (−40 to 85 °C) or
  moves by more than ``temperature_jump_c`` since the last accepted frame of its type,
- an acceleration, angular rate, angle (wrapped at ±180°), supply voltage or firmware
  version word that moves by more than its bound per period since the last accepted frame of
  its type (the version word not at all),
- a quaternion whose norm is not 1 within ``quaternion_norm_tol``, and a time packet whose
  fields are not a time of day and date.

Bounds are per output period of the IMU; the defaults are for 100 Hz (at 200 Hz they are
looser than they need to be, never tighter; :meth:`WitGateConfig.for_rate` scales the motion
bounds up for a slower rate), and they grow with the number of periods since the reference
frame, counted from the bytes between the two frames. Where a
body really moved that far (a gap in the stream the gate did not see), the frame after a
rejected one that agrees with it is accepted and becomes the reference: a real jump costs one
frame, a flipped frame is never followed by one that agrees with it. Frames whose three
channel words are all 0x8000 (a saturated or failing channel: the device reads them as
invalid, which the loop's guards must see) pass unchecked and clear the reference.

Measured on the shared recordings (100 Hz, walking to 5 m/s running), the largest change in
one period is 8.1° of shank angle and 221 °/s of shank rate; the defaults (20° = the gyro's
full scale for one period, 800 °/s, 12 g, 1 °C, 1 V) reject none of those frames. The
acceleration bound is an ASSUMPTION: the recordings carry no measured accelerations (impacts
at heel strike reach several g within a period); 12 g per period still rejects every flip of
an acceleration word's sign bit (16 g).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from anklegait._checks import check_positive
from anklegait.errors import ParameterError
from anklegait.hardware.protocols.wit import (
    ACCEL_FULL_SCALE_G,
    ANGLE_FULL_SCALE_DEG,
    FRAME_LEN,
    GYRO_FULL_SCALE_DPS,
)

Words = tuple[int, int, int, int]

#: The word a saturated or failing channel carries (the device reads it as invalid).
INVALID_WORD = -32768


@dataclass(frozen=True)
class WitGateConfig:
    """The gate's bounds (see the module docstring), per output period (defaults: 100 Hz)."""

    angle_jump_deg: float = 20.0
    rate_jump_dps: float = 800.0
    accel_jump_g: float = 12.0
    temperature_jump_c: float = 1.0
    temperature_range_c: tuple[float, float] = (-40.0, 85.0)
    voltage_jump_v: float = 1.0
    quaternion_norm_tol: float = 0.02

    def __post_init__(self) -> None:
        check_positive(self)
        lo, hi = self.temperature_range_c
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise ParameterError("WitGateConfig.temperature_range_c: must be finite, low < high")

    @classmethod
    def for_rate(cls, rate_hz: float) -> WitGateConfig:
        """The defaults for an IMU streaming at ``rate_hz``: the motion bounds grow by
        100 / ``rate_hz`` below 100 Hz (a period is longer), and stay above it."""
        if not (math.isfinite(rate_hz) and rate_hz > 0):
            raise ParameterError(f"rate_hz: must be finite and > 0, got {rate_hz}")
        k = max(1.0, 100.0 / rate_hz)
        d = cls()
        return replace(
            d,
            angle_jump_deg=d.angle_jump_deg * k,
            rate_jump_dps=d.rate_jump_dps * k,
            accel_jump_g=d.accel_jump_g * k,
        )


class WitGate:
    """Stateful plausibility check of WIT frames (see the module docstring)."""

    def __init__(self, config: WitGateConfig = WitGateConfig()) -> None:
        self.config = config
        c = config
        #: per type: the bound of the three channel words and of the fourth, in counts
        self._limits: dict[int, tuple[float, float]] = {
            0x51: (c.accel_jump_g * 32768.0 / ACCEL_FULL_SCALE_G, c.temperature_jump_c * 100),
            0x52: (c.rate_jump_dps * 32768.0 / GYRO_FULL_SCALE_DPS, c.voltage_jump_v * 100),
            0x53: (c.angle_jump_deg * 32768.0 / ANGLE_FULL_SCALE_DEG, 0.0),
            0x54: (math.inf, c.temperature_jump_c * 100),
        }
        self._ref: dict[int, tuple[Words, int]] = {}  # type -> words, byte position
        self._pending: dict[int, tuple[Words, int]] = {}
        self._types: set[int] = set()
        self.rejected = 0

    def reset(self) -> None:
        """Forget every reference frame (after a gap the gate could not see: a link loss,
        a silent sensor)."""
        self._ref.clear()
        self._pending.clear()

    def _absolute_ok(self, ptype: int, w: Words) -> bool:
        c = self.config
        if ptype in (0x51, 0x54):
            lo, hi = c.temperature_range_c
            return lo <= w[3] / 100.0 <= hi
        if ptype == 0x59:
            norm = math.sqrt(sum((x / 32768.0) ** 2 for x in w))
            return abs(norm - 1.0) <= c.quaternion_norm_tol
        if ptype == 0x50:
            b = [(x & 0xFFFF) for x in w]
            month, day = b[0] >> 8, b[1] & 0xFF
            hour, minute = b[1] >> 8, b[2] & 0xFF
            second, ms = b[2] >> 8, b[3]
            return (
                1 <= month <= 12 and 1 <= day <= 31 and hour < 24 and minute < 60
                and second < 60 and ms < 1000
            )  # fmt: skip
        return True

    def _close(self, ptype: int, w: Words, ref: Words, periods: float) -> bool:
        """Whether ``w`` is within the bounds of ``ref`` after ``periods`` periods."""
        lim = self._limits.get(ptype)
        if lim is None:
            return True
        m, last = lim[0] * periods, lim[1] * periods
        if ptype == 0x53:  # angles wrap at ±180° (65536 counts); the version word is fixed
            return (
                w[3] == ref[3]
                and abs((w[0] - ref[0] + 32768) % 65536 - 32768) <= m
                and abs((w[1] - ref[1] + 32768) % 65536 - 32768) <= m
                and abs((w[2] - ref[2] + 32768) % 65536 - 32768) <= m
            )
        return (
            abs(w[0] - ref[0]) <= m
            and abs(w[1] - ref[1]) <= m
            and abs(w[2] - ref[2]) <= m
            and abs(w[3] - ref[3]) <= last
        )

    def check(self, ptype: int, w: Words, pos: int) -> bool:
        """Whether the frame of type ``ptype`` with words ``w``, which ends at byte ``pos``
        of the stream, is plausible; an accepted frame becomes its type's reference."""
        if w[0] == w[1] == w[2] == INVALID_WORD:
            self._ref.pop(ptype, None)
            self._pending.pop(ptype, None)
            return True
        if not self._absolute_ok(ptype, w):
            self.rejected += 1
            return False
        self._types.add(ptype)
        ref = self._ref.get(ptype)
        if ref is not None:
            periods = self._periods(pos - ref[1])
            if not self._close(ptype, w, ref[0], periods):
                pend = self._pending.get(ptype)
                if pend is None or not self._close(ptype, w, pend[0], self._periods(pos - pend[1])):
                    self._pending[ptype] = (w, pos)
                    self.rejected += 1
                    return False
        self._ref[ptype] = (w, pos)
        self._pending.pop(ptype, None)
        return True

    def _periods(self, nbytes: int) -> float:
        """Periods between two frames of one type ``nbytes`` apart (one type per frame slot,
        the types seen so far sharing a period)."""
        return max(1.0, nbytes / (FRAME_LEN * max(1, len(self._types))))

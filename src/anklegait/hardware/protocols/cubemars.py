"""CubeMars AK-series serial (UART) protocol, both firmware framings.

Frame: start byte, N (= 1 + payload length), command id, big-endian payload, CRC-16/XMODEM
(high, low) over command + payload, end byte. Older firmware (manual V1.0.8) uses
``0x02 … 0x03`` and its own command ids; V3 firmware (manual V3.0.1) uses ``0xAA … 0xBB``.
:class:`CubeMarsParser` accepts both on one stream, keeps partial frames across reads and
never raises on bad bytes. Scalings follow ``docs/hardware.md``.
"""

from __future__ import annotations

import binascii
import math
import struct
from dataclasses import dataclass, fields
from enum import Enum, IntEnum

from anklegait.errors import AnkleGaitError, ParameterError
from anklegait.hardware.protocols.stats import ParserStats, SyncTracker


class EncodeError(AnkleGaitError, ValueError):
    """A value a frame cannot carry (not finite, or beyond its integer field); the message
    names the field."""


class Framing(Enum):
    """The two framing generations: ``(start byte, end byte)``."""

    OLD = (0x02, 0x03)
    V3 = (0xAA, 0xBB)

    @property
    def start(self) -> int:
        """Start-of-frame byte."""
        return self.value[0]

    @property
    def end(self) -> int:
        """End-of-frame byte."""
        return self.value[1]


_BY_START = {f.start: f for f in Framing}

#: Function → (old firmware id, V3 id); ``None`` where a generation lacks the command.
COMMANDS: dict[str, tuple[int | None, int]] = {
    "get_values": (0x04, 0x45),
    "set_duty": (0x05, 0x46),
    "set_current": (0x06, 0x47),
    "set_brake_current": (0x07, 0x48),
    "set_speed": (0x08, 0x49),
    "set_position": (0x09, 0x4A),
    "position_stream": (0x0B, 0x4C),
    "position_reply": (0x16, 0x57),
    "set_origin": (0x5F, 0x40),
    "mit": (None, 0x60),
}

#: Largest N (command + payload bytes) a frame may announce; the values reply has 0x49.
MAX_LENGTH = 0x60
POSITION_STREAM_ARG = 0x04


def command_id(name: str, framing: Framing) -> int:
    """The command id of function ``name`` in ``framing``."""
    old, v3 = COMMANDS[name]
    cid = v3 if framing is Framing.V3 else old
    if cid is None:
        raise ParameterError(f"command '{name}' does not exist in the {framing.name} framing")
    return cid


#: N (command + payload bytes) each known function's frames announce: the values request
#: (1) and reply (1 + 72), int32 set-points and the position reply (5), one-byte arguments
#: (2), MIT mode's five int32 values (21).
_FUNCTION_LENGTHS: dict[str, frozenset[int]] = {
    "get_values": frozenset({1, 0x49}),
    "set_duty": frozenset({5}),
    "set_current": frozenset({5}),
    "set_brake_current": frozenset({5}),
    "set_speed": frozenset({5}),
    "set_position": frozenset({5}),
    "position_stream": frozenset({2}),
    "position_reply": frozenset({5}),
    "set_origin": frozenset({2}),
    "mit": frozenset({21}),
}


def known_lengths(start: int, command: int) -> frozenset[int] | None:
    """The lengths N a frame with this start byte and command id may announce (None for a
    command the manuals do not list: any N is accepted)."""
    return _LENGTHS.get((start, command))


def command_name(cid: int, framing: Framing) -> str | None:
    """The function name of command id ``cid`` in ``framing`` (None if unknown)."""
    col = 1 if framing is Framing.V3 else 0
    for name, ids in COMMANDS.items():
        if ids[col] == cid:
            return name
    return None


def crc16(data: bytes) -> int:
    """CRC-16/XMODEM (poly 0x1021, init 0, no reflection, no final XOR)."""
    return binascii.crc_hqx(data, 0)


@dataclass(frozen=True)
class Frame:
    """One decoded frame: command id, raw payload and the framing it came in."""

    command: int
    payload: bytes
    framing: Framing

    @property
    def name(self) -> str | None:
        """The function name of the command id, if known."""
        return command_name(self.command, self.framing)


def encode_frame(command: int, payload: bytes, framing: Framing) -> bytes:
    """The wire bytes of one frame."""
    body = bytes([command]) + payload
    if len(body) > MAX_LENGTH:
        raise ParameterError(f"payload: {len(payload)} bytes is longer than a frame allows")
    crc = crc16(body)
    return bytes([framing.start, len(body)]) + body + bytes([crc >> 8, crc & 0xFF, framing.end])


#: :func:`known_lengths` by (start byte, command id), built once (the parser asks per frame).
_LENGTHS: dict[tuple[int, int], frozenset[int]] = {
    (f.start, cid): _FUNCTION_LENGTHS[name]
    for f in Framing
    for name in COMMANDS
    if (cid := COMMANDS[name][1 if f is Framing.V3 else 0]) is not None
}


_STARTS = frozenset(f.start for f in Framing)
_ENDS = {f.start: f.end for f in Framing}  # end byte by start byte (the parser asks per frame)


class CubeMarsParser:
    """Streaming parser for both framings: ``feed(bytes)`` returns the frames completed.

    A bad CRC or end byte costs one byte and the search restarts after the start byte. A
    known command whose length byte is not its own is rejected at once. A candidate of a
    known command with its own length is waited for (at most 101 bytes, 1.1 ms at 921,600
    baud): bytes inside its payload that happen to form a valid frame of the other framing
    are never taken for a frame. Only while a candidate of an unknown command is incomplete
    does the parser look ahead for a complete valid frame, so a corrupted length byte cannot
    hide the frames behind it.
    """

    def __init__(self) -> None:
        self.stats = ParserStats()
        self._sync = SyncTracker(self.stats)
        self._buf = bytearray()
        self._base = 0  # stream offset of self._buf[0]
        self._need = 0  # bytes the buffer must hold before a waiting known frame can end
        # the look-ahead's state, in stream offsets: the candidate it serves, the later
        # starts still incomplete, and how far starts have been enumerated
        self._cand = -1
        self._pending: list[tuple[int, int]] = []  # (stream offset, earliest end)
        self._scanned = 0
        # while waiting on the look-ahead: no frame can complete before a start byte arrives
        # (then 6 bytes after it at the earliest), so the fast path watches for one
        self._watch = False

    def _check(self, i: int) -> int:
        """At ``i``: frame length if valid, 0 if incomplete, -1 if bad, -2 if bad checksum."""
        buf = self._buf
        have = len(buf) - i
        if have < 2:
            return 0
        n = buf[i + 1]
        if n < 1 or n > MAX_LENGTH:
            return -1
        if have >= 3:
            allowed = _LENGTHS.get((buf[i], buf[i + 2]))  # known_lengths, inlined (per frame)
            if allowed is not None and n not in allowed:
                return -1
        total = n + 5
        if have < total:
            return 0
        body = bytes(buf[i + 2 : i + 2 + n])
        crc = (buf[i + 2 + n] << 8) | buf[i + 3 + n]
        if buf[i + 4 + n] != _ENDS[buf[i]] or crc16(body) != crc:
            return -2
        return total

    def _next_start(self, i: int) -> int:
        buf = self._buf
        a, b = buf.find(0x02, i), buf.find(0xAA, i)
        if a < 0:
            return b
        return a if b < 0 else min(a, b)

    def _complete_after(self, i: int) -> int:
        """Start of the first complete valid frame after ``i`` (-1 if none).

        Incremental: a start found invalid stays invalid (its bytes do not change), so each
        read re-checks only the later starts still incomplete whose earliest end has
        arrived, and the new bytes' starts.
        """
        base = self._base
        if self._cand != base + i:
            self._cand, self._pending, self._scanned = base + i, [], base + i + 1
        end = base + len(self._buf)
        still = []
        for a, due in self._pending:
            if end < due:  # it cannot have completed yet
                still.append((a, due))
                continue
            size = self._check(a - base)
            if size > 0:
                return a - base
            if size == 0:
                still.append((a, self._due(a - base)))
        self._pending = still
        j = self._next_start(self._scanned - base)
        while j >= 0:
            size = self._check(j)
            if size > 0:
                self._scanned = base + j + 1
                return j
            if size == 0:
                self._pending.append((base + j, self._due(j)))
            j = self._next_start(j + 1)
        self._scanned = end
        return -1

    def _due(self, r: int) -> int:
        """Stream offset at which the incomplete start at buffer index ``r`` can end at the
        earliest: its announced length once that has arrived, else the shortest frame."""
        buf = self._buf
        return self._base + r + (buf[r + 1] + 5 if len(buf) - r >= 2 else 6)

    def _wake(self, i: int) -> int:
        """The buffer length before which no byte can change what the look-ahead from the
        incomplete candidate at ``i`` decides: the candidate's length and command bytes, its
        end and the earliest end of each later start still incomplete. A start not yet
        arrived ends 6 bytes (the shortest frame) after it at the earliest: ``feed`` watches
        the new bytes for one (``_watch``) and brings the wake forward when it comes. Until
        then a read only appends (one byte per read through start-like noise costs a call,
        not a scan; the payload of a real frame behind a false start costs no scan at all)."""
        buf, base = self._buf, self._base
        have = len(buf) - i
        wake = i + (2 if have < 2 else 3 if have < 3 else buf[i + 1] + 5)
        for _, due in self._pending:
            wake = min(wake, due - base)
        return wake

    def _short(self, nb: int) -> bool:
        """The one-byte-per-read cases decided without a scan (True: done, wait for more):
        a lone start byte waits and any other lone byte goes; a start whose length byte is
        impossible goes; a start with a possible length waits for its command byte, and
        then, while nothing behind it can be complete, for the first byte that could
        complete it or a start behind it (the same answer as the scan, sooner)."""
        buf = self._buf
        if buf[0] not in _STARTS:
            return False
        if nb == 1:
            self._need = 2
            return True
        n = buf[1]
        if n < 1 or n > MAX_LENGTH:
            if nb == 2:
                keep = 1 if buf[1] in _STARTS else 0
                self._sync.drop(2 - keep)
                del buf[: 2 - keep]
                self._base += 2 - keep
                self._need = 2 if keep else 0
                return True
            return False
        if nb == 2:
            self._need = 3
            return True
        allowed = _LENGTHS.get((buf[0], buf[2]))
        if allowed is not None:
            if n not in allowed:
                return False
            self._need = n + 5  # a known frame: wait for all of it
            return True
        need = min(n + 5, 9)  # a start arriving next ends 6 bytes after it at the earliest
        for k in (1, 2):
            if buf[k] in _STARTS:
                need = min(need, k + 6)
        self._need = need
        return True

    def feed(self, data: bytes) -> list[Frame]:
        """Add bytes; return the frames completed, in order."""
        self.stats.bytes_in += len(data)
        buf = self._buf
        buf += data
        nb = len(buf)
        if nb < self._need:  # nothing can be decided before the buffer holds _need bytes
            # _next_start over the new bytes, inlined: this runs once per byte read (a method
            # call here cost the noisy byte-by-byte mix 15 %)
            if self._watch and (0x02 in data or 0xAA in data):
                a, b = data.find(0x02), data.find(0xAA)
                first = nb - len(data) + (b if a < 0 else a if b < 0 else min(a, b))
                self._watch = False  # a later start cannot end before this one
                if first + 6 < self._need:
                    self._need = first + 6
                if nb < self._need:
                    return []
            else:
                return []
        if 0 < nb <= 3 and self._short(nb):
            return []
        self._need = 0
        self._watch = False
        out: list[Frame] = []
        i = 0
        while True:
            j = self._next_start(i)
            if j < 0:
                self._sync.drop(len(buf) - i)
                i = len(buf)
                break
            if j > i:
                self._sync.drop(j - i)
                i = j
            size = self._check(i)
            if size == 0:
                if len(buf) - i >= 3 and known_lengths(buf[i], buf[i + 2]) is not None:
                    self._need = buf[i + 1] + 5  # a plausible known frame: wait for all of it
                    break
                later = self._complete_after(i)
                if later < 0:
                    self._need = self._wake(i) - i  # relative to the buffer kept below
                    self._watch = True
                    break
                self._sync.drop(later - i)
                i = later
                continue
            if size < 0:
                if size == -2:
                    self.stats.checksum_errors += 1
                self._sync.drop(1)
                i += 1
                continue
            n = buf[i + 1]
            out.append(Frame(buf[i + 2], bytes(buf[i + 3 : i + 2 + n]), _BY_START[buf[i]]))
            self._sync.frame()
            i += size
        del buf[:i]
        self._base += i
        return out


# --- commands (host → motor) --------------------------------------------------------------


def _int32(x: float, what: str) -> bytes:
    if not math.isfinite(x):
        raise EncodeError(f"{what}: {x} is not finite")
    v = round(x)
    if not -(2**31) <= v < 2**31:
        raise EncodeError(f"{what}: {x} does not fit the int32 payload")
    return struct.pack(">i", v)


def get_values(framing: Framing = Framing.V3) -> bytes:
    """Ask for the "all values" reply."""
    return encode_frame(command_id("get_values", framing), b"", framing)


def set_duty(duty: float, framing: Framing = Framing.V3) -> bytes:
    """Duty cycle (-1..1), sent × 100000."""
    return encode_frame(command_id("set_duty", framing), _int32(duty * 1e5, "duty"), framing)


def set_current(current_a: float, framing: Framing = Framing.V3) -> bytes:
    """Iq current (A), sent × 1000."""
    return encode_frame(
        command_id("set_current", framing), _int32(current_a * 1e3, "current_a"), framing
    )


def set_brake_current(current_a: float, framing: Framing = Framing.V3) -> bytes:
    """Braking current (A), sent × 1000."""
    cid = command_id("set_brake_current", framing)
    return encode_frame(cid, _int32(current_a * 1e3, "current_a"), framing)


def set_speed(speed_erpm: float, framing: Framing = Framing.V3) -> bytes:
    """Speed in electrical rpm."""
    return encode_frame(command_id("set_speed", framing), _int32(speed_erpm, "speed"), framing)


def set_position(position_deg: float, framing: Framing = Framing.V3) -> bytes:
    """Position (deg of the output shaft), sent × 1,000,000."""
    cid = command_id("set_position", framing)
    return encode_frame(cid, _int32(position_deg * 1e6, "position_deg"), framing)


def start_position_stream(framing: Framing = Framing.V3) -> bytes:
    """Make the motor send its position every 10 ms."""
    cid = command_id("position_stream", framing)
    return encode_frame(cid, bytes([POSITION_STREAM_ARG]), framing)


def set_origin(permanent: bool = False, framing: Framing = Framing.V3) -> bytes:
    """Make the present position the origin (temporarily or permanently)."""
    return encode_frame(command_id("set_origin", framing), bytes([int(permanent)]), framing)


def mit_command(
    position_rad: float, velocity_rad_s: float, current_a: float, kp: float, kd: float
) -> bytes:
    """MIT mode over UART (V3 only): five int32 values × 1000."""
    values = (position_rad, velocity_rad_s, current_a, kp, kd)
    payload = b"".join(_int32(v * 1e3, "mit") for v in values)
    return encode_frame(command_id("mit", Framing.V3), payload, Framing.V3)


@dataclass(frozen=True)
class Command:
    """A host command decoded on the motor side; ``value`` in SI units or degrees.

    ``name`` is the function of :data:`COMMANDS`; ``value`` is A for currents, duty as a
    fraction, ERPM for speed, degrees for position, the argument byte for stream/origin,
    a 5-tuple (rad, rad/s, A, Kp, Kd) for MIT mode and None for get_values.
    """

    name: str
    value: float | int | tuple[float, ...] | None


def decode_command(frame: Frame) -> Command | None:
    """The command carried by ``frame``, or None when its id or length is not a command."""
    name = frame.name
    p = frame.payload
    if name is None:
        return None
    if name == "get_values":
        return Command(name, None) if not p else None
    if name in ("position_stream", "set_origin"):
        return Command(name, p[0]) if len(p) == 1 else None
    if name == "mit":
        return (
            Command(name, tuple(v / 1e3 for v in struct.unpack(">5i", p))) if len(p) == 20 else None
        )
    if len(p) != 4:
        return None
    raw = struct.unpack(">i", p)[0]
    scale = {"set_duty": 1e-5, "set_current": 1e-3, "set_brake_current": 1e-3}
    scale |= {"set_speed": 1.0, "set_position": 1e-6, "position_reply": 1e-4}
    return Command(name, raw * scale[name])


# --- replies (motor → host) ---------------------------------------------------------------


class MotorFault(IntEnum):
    """Fault code byte of the "get all values" reply."""

    NONE = 0
    OVER_VOLTAGE = 1
    UNDER_VOLTAGE = 2
    DRIVER = 3
    OVER_CURRENT = 4
    MOSFET_OVER_TEMPERATURE = 5
    MOTOR_OVER_TEMPERATURE = 6


_VALUES = struct.Struct(">hhiiiihih24xBiB6xii")
POLE_PAIRS = 21
GEAR_RATIO = 9.0


@dataclass(frozen=True)
class MotorValues:
    """The "get all values" reply in SI units (°C, A, V, deg, ERPM)."""

    mosfet_temperature_c: float
    motor_temperature_c: float
    output_current_a: float
    input_current_a: float
    id_current_a: float
    iq_current_a: float
    duty: float
    speed_erpm: int
    input_voltage_v: float
    fault_code: int
    position_deg: float
    motor_id: int
    vd_v: float
    vq_v: float

    @property
    def fault(self) -> MotorFault | None:
        """The fault as an enum (None for a code the manual does not list)."""
        try:
            return MotorFault(self.fault_code)
        except ValueError:
            return None

    def output_speed_rad_s(self, pole_pairs: int = POLE_PAIRS, gear: float = GEAR_RATIO) -> float:
        """Output-shaft speed (rad/s) = ERPM / pole pairs / gear × 2π / 60."""
        return self.speed_erpm / pole_pairs / gear * 2.0 * 3.141592653589793 / 60.0


_SCALES = (10, 10, 100, 100, 100, 100, 1000, 1, 10, 1, 1e6, 1, 1000, 1000)

#: Where the temperatures the serial driver protects against come from (``run`` prints it):
#: no offset to choose here, unlike the CAN MIT reply's byte (``can_mit.MitLimits``).
TEMPERATURE_SOURCE = (
    "the serial 'get values' reply, int16 / 10 degC (MOSFET at offset 0, winding at 2; "
    "manuals V1.0.8 and V3.0.1 agree), no offset"
)


def decode_values(payload: bytes) -> MotorValues | None:
    """The "get all values" reply payload (72 bytes), or None if the length is wrong."""
    if len(payload) != _VALUES.size:
        return None
    raw = _VALUES.unpack(payload)
    vals = [r / s if s != 1 else r for r, s in zip(raw, _SCALES, strict=True)]
    return MotorValues(*vals)


def encode_values(values: MotorValues) -> bytes:
    """The 72-byte reply payload (used by the simulated motor and the tests); a value the
    field cannot hold (not finite, or beyond its integer range) raises an
    :class:`EncodeError` naming the field."""
    raw = []
    for f, s, code in zip(fields(values), _SCALES, _CODES, strict=True):
        v = getattr(values, f.name)
        if not math.isfinite(v):
            raise EncodeError(f"MotorValues.{f.name}: {v} is not finite")
        r = round(v * s)
        lo, hi = _INT_RANGE[code]
        if not lo <= r <= hi:
            raise EncodeError(f"MotorValues.{f.name}: {v} is outside what the reply can hold")
        raw.append(r)
    return _VALUES.pack(*raw)


#: The struct code of each field of the values reply (``_VALUES`` without its padding).
_CODES = "hhiiiihihBiBii"
#: Range of each struct code of the values reply.
_INT_RANGE = {"h": (-(2**15), 2**15 - 1), "i": (-(2**31), 2**31 - 1), "B": (0, 255)}


def values_reply(values: MotorValues, framing: Framing = Framing.V3) -> bytes:
    """A complete "get all values" reply frame."""
    return encode_frame(command_id("get_values", framing), encode_values(values), framing)


def position_reply(position_deg: float, framing: Framing = Framing.V3) -> bytes:
    """A position-stream reply frame (int32 degrees × 10000)."""
    cid = command_id("position_reply", framing)
    return encode_frame(cid, _int32(position_deg * 1e4, "position_deg"), framing)


def decode_position(payload: bytes) -> float | None:
    """Degrees from a position-stream reply payload, or None if the length is wrong."""
    return struct.unpack(">i", payload)[0] / 1e4 if len(payload) == 4 else None

"""WitMotion standard serial protocol, as spoken by the Yahboom CMP10A IMU.

Data packets are 11 bytes: ``0x55``, type (0x50-0x5F), four little-endian int16 words,
checksum = sum of bytes 0..9 & 0xFF. :class:`WitParser` turns any byte stream into typed
packets: it keeps partial frames across reads, resynchronises after garbage or a dropped
byte and counts what it skipped. Configuration commands are ``FF AA reg lo hi`` (no
checksum); unlock first, save last. Scalings follow ``docs/hardware.md``.
"""

from __future__ import annotations

import struct
from typing import TYPE_CHECKING, NamedTuple

from anklegait.errors import ParameterError
from anklegait.hardware.protocols.stats import ParserStats, SyncTracker

if TYPE_CHECKING:
    from anklegait.hardware.protocols.wit_gate import WitGate

HEADER = 0x55
FRAME_LEN = 11
TYPES = range(0x50, 0x60)

ACCEL_FULL_SCALE_G = 16.0
GYRO_FULL_SCALE_DPS = 2000.0
ANGLE_FULL_SCALE_DEG = 180.0

_WORDS = struct.Struct("<4h")


def _to_int16(x: float) -> int:
    return max(-32768, min(32767, round(x)))


class WitPacket(NamedTuple):
    """A packet the parser did not give a typed class: its type and four raw int16 words."""

    type: int
    words: tuple[int, int, int, int]

    def to_words(self) -> tuple[int, int, int, int]:
        """The four int16 words on the wire."""
        return self.words


class TimePacket(NamedTuple):
    """0x50: the sensor's clock (year since 2000, month, day, h, min, s, ms)."""

    year: int
    month: int
    day: int
    hour: int
    minute: int
    second: int
    millisecond: int
    type: int = 0x50

    def to_words(self) -> tuple[int, int, int, int]:
        """The four int16 words on the wire."""
        b = bytes([self.year, self.month, self.day, self.hour, self.minute, self.second])
        b += struct.pack("<H", self.millisecond)
        return _WORDS.unpack(b)


class AccelPacket(NamedTuple):
    """0x51: acceleration (g, sensor axes) and chip temperature (°C)."""

    accel_g: tuple[float, float, float]
    temperature_c: float
    type: int = 0x51

    def to_words(self) -> tuple[int, int, int, int]:
        """The four int16 words on the wire."""
        k = 32768.0 / ACCEL_FULL_SCALE_G
        a = self.accel_g
        return (
            _to_int16(a[0] * k),
            _to_int16(a[1] * k),
            _to_int16(a[2] * k),
            _to_int16(self.temperature_c * 100),
        )


class GyroPacket(NamedTuple):
    """0x52: angular rate (deg/s, sensor axes) and supply voltage (V, Bluetooth models)."""

    rate_dps: tuple[float, float, float]
    voltage_v: float
    type: int = 0x52

    def to_words(self) -> tuple[int, int, int, int]:
        """The four int16 words on the wire."""
        k = 32768.0 / GYRO_FULL_SCALE_DPS
        r = self.rate_dps
        return (
            _to_int16(r[0] * k),
            _to_int16(r[1] * k),
            _to_int16(r[2] * k),
            _to_int16(self.voltage_v * 100),
        )


class AnglePacket(NamedTuple):
    """0x53: fused roll, pitch, yaw (deg) and the firmware version word."""

    angle_deg: tuple[float, float, float]
    version: int
    type: int = 0x53

    def to_words(self) -> tuple[int, int, int, int]:
        """The four int16 words on the wire."""
        k = 32768.0 / ANGLE_FULL_SCALE_DEG
        a = self.angle_deg
        return (_to_int16(a[0] * k), _to_int16(a[1] * k), _to_int16(a[2] * k), self.version)


class MagPacket(NamedTuple):
    """0x54: magnetic field (raw counts) and temperature (°C)."""

    mag_counts: tuple[int, int, int]
    temperature_c: float
    type: int = 0x54

    def to_words(self) -> tuple[int, int, int, int]:
        """The four int16 words on the wire."""
        m = self.mag_counts
        return (m[0], m[1], m[2], _to_int16(self.temperature_c * 100))


class PressurePacket(NamedTuple):
    """0x56: barometric pressure (Pa) and height (m, sent as int32 cm)."""

    pressure_pa: int
    height_m: float
    type: int = 0x56

    def to_words(self) -> tuple[int, int, int, int]:
        """The four int16 words on the wire."""
        b = struct.pack("<ii", self.pressure_pa, round(self.height_m * 100))
        return _WORDS.unpack(b)


class QuaternionPacket(NamedTuple):
    """0x59: orientation quaternion q0..q3 (unitless, value / 32768)."""

    q: tuple[float, float, float, float]
    type: int = 0x59

    def to_words(self) -> tuple[int, int, int, int]:
        """The four int16 words on the wire."""
        return tuple(_to_int16(x * 32768.0) for x in self.q)  # type: ignore[return-value]


class RegisterPacket(NamedTuple):
    """0x5F: four consecutive 16-bit registers, the reply to a read-register command."""

    registers: tuple[int, int, int, int]
    type: int = 0x5F

    def to_words(self) -> tuple[int, int, int, int]:
        """The four int16 words on the wire."""
        return tuple(r - 65536 if r > 32767 else r for r in self.registers)  # type: ignore[return-value]


Packet = (
    WitPacket
    | TimePacket
    | AccelPacket
    | GyroPacket
    | AnglePacket
    | MagPacket
    | PressurePacket
    | QuaternionPacket
    | RegisterPacket
)


def decode_words(ptype: int, w: tuple[int, int, int, int]) -> Packet:
    """The typed packet for packet type ``ptype`` and its four int16 words."""
    if ptype == 0x50:
        b = _WORDS.pack(*w)
        return TimePacket(b[0], b[1], b[2], b[3], b[4], b[5], struct.unpack("<H", b[6:])[0])
    if ptype == 0x51:
        k = ACCEL_FULL_SCALE_G / 32768.0
        return AccelPacket((w[0] * k, w[1] * k, w[2] * k), w[3] / 100.0)
    if ptype == 0x52:
        k = GYRO_FULL_SCALE_DPS / 32768.0
        return GyroPacket((w[0] * k, w[1] * k, w[2] * k), w[3] / 100.0)
    if ptype == 0x53:
        k = ANGLE_FULL_SCALE_DEG / 32768.0
        return AnglePacket((w[0] * k, w[1] * k, w[2] * k), w[3])
    if ptype == 0x54:
        return MagPacket((w[0], w[1], w[2]), w[3] / 100.0)
    if ptype == 0x56:
        p, h = struct.unpack("<ii", _WORDS.pack(*w))
        return PressurePacket(p, h / 100.0)
    if ptype == 0x59:
        return QuaternionPacket(tuple(x / 32768.0 for x in w))  # type: ignore[arg-type]
    if ptype == 0x5F:
        return RegisterPacket(tuple(x & 0xFFFF for x in w))  # type: ignore[arg-type]
    return WitPacket(ptype, w)


def checksum(frame: bytes) -> int:
    """Sum of the first ten bytes, modulo 256."""
    return sum(frame[:10]) & 0xFF


def encode_words(ptype: int, words: tuple[int, int, int, int]) -> bytes:
    """The 11-byte frame of packet type ``ptype`` carrying four int16 words."""
    body = bytes([HEADER, ptype]) + _WORDS.pack(*words)
    return body + bytes([sum(body) & 0xFF])


def encode_packet(packet: Packet) -> bytes:
    """The 11-byte frame of a typed packet."""
    return encode_words(packet.type, packet.to_words())


def _valid_at(buf: bytearray, i: int) -> bool:
    """A complete frame (header, type, checksum) starts at ``i``."""
    return (
        len(buf) - i >= FRAME_LEN
        and buf[i] == HEADER
        and 0x50 <= buf[i + 1] <= 0x5F
        and (sum(buf[i : i + 10]) & 0xFF) == buf[i + 10]
    )


ACCEPT, REJECT, WAIT = 0, 1, 2


def _decide(buf: bytearray, i: int, final: bool) -> int:
    """What to do with the checksum-valid candidate at ``i``: :data:`ACCEPT`, :data:`REJECT`
    (it is a truncated frame's bytes run into the next real frame, which starts inside it)
    or :data:`WAIT` for the bytes that decide (``final``: none will come).

    A 1-byte sum passes 1 in 256 such run-together candidates. The candidate is accepted when
    a header byte follows it (a stream of frames chains), and otherwise rejected for a valid
    frame starting inside it that a header follows, or that no header follows either (a real
    frame followed by a corrupted one is far likelier than a real frame whose payload holds a
    valid frame). While the bytes that decide have not arrived, the parser waits: at most
    the 10 bytes of the inner frame and one more, the next read.
    """
    n, end = len(buf), i + FRAME_LEN
    if end < n and buf[end] == HEADER:
        return ACCEPT
    outcome = ACCEPT
    j = buf.find(HEADER, i + 1, end)
    while j >= 0:
        if j + 1 < n and not 0x50 <= buf[j + 1] <= 0x5F:
            pass  # no frame starts here
        elif j + FRAME_LEN > n:
            if not final:
                return WAIT
        elif _valid_at(buf, j):
            inner_end = j + FRAME_LEN
            if inner_end < n:
                if buf[inner_end] == HEADER or end < n:
                    return REJECT
                outcome = WAIT  # the candidate's own chain byte is still to come
            elif not final:
                outcome = WAIT
        j = buf.find(HEADER, j + 1, end)
    return ACCEPT if final and outcome == WAIT else outcome


class WitParser:
    """Streaming WIT parser: ``feed(bytes)`` returns the packets completed by those bytes.

    Never raises on bad input. A frame whose checksum fails costs its header byte and the
    search restarts at the next byte, so a frame after a dropped byte or garbage is found.
    With a ``gate`` (:class:`~anklegait.hardware.protocols.wit_gate.WitGate`), a frame that
    passes the checksum but not the gate is counted in ``stats.implausible`` and costs its
    header byte the same way.
    """

    def __init__(self, gate: WitGate | None = None) -> None:
        self.stats = ParserStats()
        self.gate = gate
        self._lost = False
        self._buf = bytearray()

    def feed(self, data: bytes) -> list[Packet]:
        """Add bytes; return the packets completed, in order."""
        self.stats.bytes_in += len(data)
        buf = self._buf
        buf += data
        if len(buf) < FRAME_LEN and buf[:1] == b"\x55":
            return []  # a partial frame: nothing to decide yet (one byte per read, mostly)
        return self._parse(final=False)

    def flush(self) -> list[Packet]:
        """At the end of a stream: the packets held back for the bytes that would decide
        them (see :func:`_decide`), judged as if nothing follows."""
        return self._parse(final=True)

    def _parse(self, final: bool) -> list[Packet]:
        st, buf = self.stats, self._buf
        out: list[Packet] = []
        append, unpack, decode = out.append, _WORDS.unpack_from, decode_words
        i, n, frames, dropped, lost = 0, len(buf), 0, 0, self._lost
        gate, base = self.gate, st.bytes_in - len(buf)
        while n - i >= FRAME_LEN:
            if buf[i] == HEADER and 0x50 <= buf[i + 1] <= 0x5F:
                end = i + FRAME_LEN
                if (sum(buf[i : i + 10]) & 0xFF) != buf[i + 10]:
                    decision = -1
                elif end < n and buf[end] == HEADER:
                    decision = ACCEPT  # a stream of frames chains (see _decide)
                else:
                    decision = _decide(buf, i, final)
                if decision == WAIT:
                    break
                if decision == ACCEPT:
                    words = unpack(buf, i + 2)
                    if gate is None or gate.check(buf[i + 1], words, base + end):
                        append(decode(buf[i + 1], words))
                        frames += 1
                        if lost:
                            st.resyncs += 1
                            lost = False
                        i = end
                        continue
                    st.implausible += 1
                else:
                    st.checksum_errors += 1
            j = buf.find(HEADER, i + 1)
            j = n if j < 0 else j
            dropped += j - i
            lost = True
            i = j
        if i < n and buf[i] != HEADER:  # a tail without a header byte cannot start a frame
            j = buf.find(HEADER, i)
            j = n if j < 0 else j
            dropped += j - i
            lost = lost or j > i
            i = j
        st.frames += frames
        st.dropped_bytes += dropped
        self._lost = lost
        del buf[:i]
        return out

    @property
    def buffered(self) -> int:
        """Bytes held back as the start of a partial frame."""
        return len(self._buf)


# --- configuration commands -------------------------------------------------------------

REG_SAVE = 0x00
REG_CONTENT = 0x02
REG_RATE = 0x03
REG_BAUD = 0x04
REG_READ = 0x27
REG_KEY = 0x69
UNLOCK_KEY = 0xB588

#: Output rate (Hz) → register 0x03 value.
RATE_CODES: dict[float, int] = {10.0: 0x06, 20.0: 0x07, 50.0: 0x08, 100.0: 0x09, 200.0: 0x0B}
#: Baud → register 0x04 value (WIT standard; 9600, 115200, 230400, 921600 in the CMP10A manual).
BAUD_CODES: dict[int, int] = {
    4800: 0x01,
    9600: 0x02,
    19200: 0x03,
    38400: 0x04,
    57600: 0x05,
    115200: 0x06,
    230400: 0x07,
    460800: 0x08,
    921600: 0x09,
}


def write_register(register: int, value: int) -> bytes:
    """``FF AA reg lo hi``: write a 16-bit register."""
    if not 0 <= register <= 0xFF or not 0 <= value <= 0xFFFF:
        raise ParameterError(f"register 0x{register:X} / value {value}: out of range")
    return bytes([0xFF, 0xAA, register, value & 0xFF, value >> 8])


def unlock() -> bytes:
    """``FF AA 69 88 B5``: allow register writes for 10 s."""
    return write_register(REG_KEY, UNLOCK_KEY)


def save() -> bytes:
    """``FF AA 00 00 00``: store the configuration."""
    return write_register(REG_SAVE, 0)


def set_rate(rate_hz: float) -> bytes:
    """Write the output rate register (``rate_hz`` one of :data:`RATE_CODES`)."""
    if float(rate_hz) not in RATE_CODES:
        raise ParameterError(f"rate_hz: {rate_hz} not one of {sorted(RATE_CODES)}")
    return write_register(REG_RATE, RATE_CODES[float(rate_hz)])


def set_baud(baud: int) -> bytes:
    """Write the baud register (``baud`` one of :data:`BAUD_CODES`)."""
    if baud not in BAUD_CODES:
        raise ParameterError(f"baud: {baud} not one of {sorted(BAUD_CODES)}")
    return write_register(REG_BAUD, BAUD_CODES[baud])


def content_mask(types: list[int] | tuple[int, ...]) -> int:
    """Register 0x02 bit mask selecting packet types 0x50..0x5A."""
    mask = 0
    for t in types:
        if not 0x50 <= t <= 0x5A:
            raise ParameterError(f"types: 0x{t:X} cannot be selected (0x50..0x5A)")
        mask |= 1 << (t - 0x50)
    return mask


def set_content(types: list[int] | tuple[int, ...]) -> bytes:
    """Write the output-content register to stream exactly ``types``."""
    return write_register(REG_CONTENT, content_mask(types))


def read_register(address: int) -> bytes:
    """``FF AA 27 addr 00``: ask for four registers from ``address`` (reply type 0x5F)."""
    return write_register(REG_READ, address)


def configure(commands: list[bytes]) -> bytes:
    """Unlock, the given register writes, save: one byte string to send within 10 s."""
    return unlock() + b"".join(commands) + save()


class WitCommandParser:
    """Device side: splits a host byte stream into ``(register, value)`` writes."""

    def __init__(self) -> None:
        self.stats = ParserStats()
        self._sync = SyncTracker(self.stats)
        self._buf = bytearray()

    def feed(self, data: bytes) -> list[tuple[int, int]]:
        """Add bytes; return the complete commands."""
        self.stats.bytes_in += len(data)
        buf = self._buf
        buf += data
        out: list[tuple[int, int]] = []
        i = 0
        while True:
            j = buf.find(b"\xff\xaa", i)
            if j < 0:
                keep = len(buf) - (1 if buf.endswith(b"\xff") else 0)
                self._sync.drop(max(keep - i, 0))
                i = max(keep, i)
                break
            self._sync.drop(j - i)
            i = j
            if len(buf) - i < 5:
                break
            out.append((buf[i + 2], buf[i + 3] | (buf[i + 4] << 8)))
            self._sync.frame()
            i += 5
        del buf[:i]
        return out

"""Frames of the 3-axis load cell (HUILIZHI LZ-SWF58 read through three AD chips).

The seed names the sensor but no byte format is public, so the frame layout here is OUR
ASSUMPTION, fully described by :class:`LoadCellFormat` (change it to match the AD firmware):
``header (2 bytes, A5 5A) | sequence (uint8) | channels × signed 24-bit big-endian counts |
check``. The check is CRC-16/XMODEM over sequence and counts (2 bytes, high first) by
default; ``checksum="sum8"`` gives the one-byte sum of earlier versions, which passes about
0.9 % of frames with 1-4 flipped bits (a CRC-16 detects every error of up to 3 bits in a
frame this short and all but 1 in 65,536 of the rest). Forces follow from a calibration
matrix (N per count) applied to counts minus the tare offset.
"""

from __future__ import annotations

import binascii
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from anklegait.errors import ParameterError
from anklegait.hardware.protocols.stats import ParserStats, SyncTracker


@dataclass(frozen=True)
class LoadCellFormat:
    """The assumed frame layout (see the module docstring)."""

    header: bytes = b"\xa5\x5a"
    channels: int = 3
    bytes_per_channel: int = 3
    signed: bool = True
    byteorder: str = "big"
    checksum: str = "crc16"

    def __post_init__(self) -> None:
        if self.checksum not in CHECKSUMS:
            raise ParameterError(f"LoadCellFormat.checksum: must be one of {sorted(CHECKSUMS)}")
        if not self.header:
            raise ParameterError("LoadCellFormat.header must not be empty")
        if self.channels < 1 or not 1 <= self.bytes_per_channel <= 4:
            raise ParameterError("LoadCellFormat: channels >= 1 and 1..4 bytes per channel")
        if self.byteorder not in ("big", "little"):
            raise ParameterError("LoadCellFormat.byteorder must be 'big' or 'little'")

    @property
    def frame_len(self) -> int:
        """Bytes per frame."""
        return len(self.header) + 1 + self.channels * self.bytes_per_channel + self.check_len

    @property
    def check_len(self) -> int:
        """Bytes of the check at the end of a frame."""
        return CHECKSUMS[self.checksum]

    def check(self, body: bytes | bytearray) -> bytes:
        """The check bytes of a frame's ``body`` (sequence and counts)."""
        if self.checksum == "sum8":
            return bytes([sum(body) & 0xFF])
        return binascii.crc_hqx(bytes(body), 0).to_bytes(2, "big")


#: Check kinds and their length in bytes.
CHECKSUMS = {"crc16": 2, "sum8": 1}


@dataclass(frozen=True)
class LoadCellFrame:
    """One frame: the sequence counter and raw AD counts per channel."""

    sequence: int
    counts: tuple[int, ...]


def encode_frame(frame: LoadCellFrame, fmt: LoadCellFormat = LoadCellFormat()) -> bytes:
    """The wire bytes of ``frame`` (the simulated load cell and the tests use it)."""
    if len(frame.counts) != fmt.channels:
        raise ParameterError(f"counts: expected {fmt.channels} channels, got {len(frame.counts)}")
    body = bytes([frame.sequence & 0xFF])
    for c in frame.counts:
        body += int(c).to_bytes(fmt.bytes_per_channel, fmt.byteorder, signed=fmt.signed)  # type: ignore[arg-type]
    return fmt.header + body + fmt.check(body)


def _checks_at(buf: bytearray, i: int, fmt: LoadCellFormat) -> bool:
    """A complete frame with its header and a passing check starts at ``i``."""
    size, c, h = fmt.frame_len, fmt.check_len, len(fmt.header)
    return (
        len(buf) - i >= size
        and buf[i : i + h] == fmt.header
        and fmt.check(buf[i + h : i + size - c]) == buf[i + size - c : i + size]
    )


_ACCEPT, _REJECT, _WAIT = 0, 1, 2


def _decide(buf: bytearray, i: int, fmt: LoadCellFormat, final: bool) -> int:
    """Accept, reject or wait on the checked candidate at ``i``, as the WIT parser does
    (:func:`anklegait.hardware.protocols.wit._decide`): a truncated frame run into the next
    real one passes a CRC-16 once in 65,536 (a one-byte sum once in 256); the candidate is
    rejected for a valid frame starting inside it that a header follows, or that nothing
    chains either, and the parser waits while the bytes that decide are still to come."""
    n, size, hdr = len(buf), fmt.frame_len, fmt.header
    end = i + size
    if buf[end : end + len(hdr)] == hdr:
        return _ACCEPT
    own_chain_known = n >= end + len(hdr)
    outcome = _ACCEPT
    j = buf.find(hdr[:1], i + 1, end)
    while j >= 0:
        if buf[j : min(j + len(hdr), n)] != hdr[: min(len(hdr), n - j)]:
            pass  # no frame starts here
        elif j + size > n:
            if not final:
                return _WAIT
        elif _checks_at(buf, j, fmt):
            inner_end = j + size
            if n >= inner_end + len(hdr):
                if buf[inner_end : inner_end + len(hdr)] == hdr or own_chain_known:
                    return _REJECT
                outcome = _WAIT
            elif not final:
                outcome = _WAIT
        j = buf.find(hdr[:1], j + 1, end)
    return _ACCEPT if final and outcome == _WAIT else outcome


class LoadCellParser:
    """Streaming parser of :class:`LoadCellFormat` frames; never raises on bad bytes.

    A checked candidate that is a truncated frame's bytes run into the next real frame is
    rejected (see :func:`_decide`); :meth:`flush` at a stream's end gives a frame still held
    back for the bytes that would decide it.
    """

    def __init__(self, fmt: LoadCellFormat = LoadCellFormat()) -> None:
        self.fmt = fmt
        self.stats = ParserStats()
        self._sync = SyncTracker(self.stats)
        self._buf = bytearray()

    def feed(self, data: bytes) -> list[LoadCellFrame]:
        """Add bytes; return the frames completed."""
        self.stats.bytes_in += len(data)
        self._buf += data
        return self._parse(final=False)

    def flush(self) -> list[LoadCellFrame]:
        """At the end of a stream: the frames held back, judged as if nothing follows."""
        return self._parse(final=True)

    def _parse(self, final: bool) -> list[LoadCellFrame]:
        fmt, buf = self.fmt, self._buf
        out: list[LoadCellFrame] = []
        i, h, size = 0, len(fmt.header), fmt.frame_len
        while True:
            j = buf.find(fmt.header, i)
            if j < 0:
                keep = max(len(buf) - (h - 1), i)
                self._sync.drop(keep - i)
                i = keep
                break
            self._sync.drop(j - i)
            i = j
            if len(buf) - i < size:
                break
            c = fmt.check_len
            body = buf[i + h : i + size - c]
            decision = (
                _decide(buf, i, fmt, final)
                if fmt.check(body) == buf[i + size - c : i + size]
                else _REJECT
            )
            if decision == _WAIT:
                break
            if decision == _REJECT:
                self.stats.checksum_errors += 1
                self._sync.drop(1)
                i += 1
                continue
            k = fmt.bytes_per_channel
            counts = tuple(
                int.from_bytes(body[1 + c * k : 1 + (c + 1) * k], fmt.byteorder, signed=fmt.signed)  # type: ignore[arg-type]
                for c in range(fmt.channels)
            )
            out.append(LoadCellFrame(body[0], counts))
            self._sync.frame()
            i += size
        del buf[:i]
        return out


def _identity() -> NDArray[np.float64]:
    return np.eye(3) * 0.01


@dataclass(frozen=True)
class LoadCellCalibration:
    """Forces (N) = ``matrix_n_per_count`` @ (counts − ``offset_counts``).

    The default (0.01 N per count, no cross-talk) is a placeholder: calibrate the real cell
    with known loads and pass its matrix.
    """

    matrix_n_per_count: NDArray[np.float64] = field(default_factory=_identity)
    offset_counts: tuple[float, ...] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        m = np.asarray(self.matrix_n_per_count, dtype=float)
        if m.ndim != 2 or m.shape[1] != len(self.offset_counts) or not np.isfinite(m).all():
            raise ParameterError("LoadCellCalibration: matrix must be finite, channels columns")
        object.__setattr__(self, "matrix_n_per_count", m)

    def forces_n(self, counts: tuple[int, ...] | NDArray[np.float64]) -> NDArray[np.float64]:
        """Forces (N, one per matrix row) from raw counts."""
        c = np.asarray(counts, dtype=float) - np.asarray(self.offset_counts)
        return np.asarray(self.matrix_n_per_count @ c, dtype=float)

    def tared(self, samples: list[tuple[int, ...]]) -> LoadCellCalibration:
        """A copy whose offset is the mean of ``samples`` (the unloaded cell reads zero)."""
        if not samples:
            raise ParameterError("samples: tare needs at least one unloaded frame")
        mean = np.mean(np.asarray(samples, dtype=float), axis=0)
        return LoadCellCalibration(self.matrix_n_per_count, tuple(float(x) for x in mean))

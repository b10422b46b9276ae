"""Crash-safe, append-only tick log.

File = chunks, each self-delimiting: ``b"AGCK"``, kind (1 byte: ``H`` header JSON, ``R``
rows), payload length (uint32 LE), CRC-32 of the payload (uint32 LE), payload. The header
chunk names the float64 columns; a rows chunk holds ``n × columns`` little-endian float64;
a last ``S`` chunk (JSON) holds the run's summary when the run ended normally.
Chunks go out with one ``write`` on an ``O_APPEND`` descriptor every ``flush_rows`` ticks
(from a writer thread), so after a ``kill -9`` the file holds every written chunk; a torn
last chunk (short or failing its CRC) is detected and ignored by :func:`read_log`, which
never raises on it. An ``fsync`` every ``fsync_s`` bounds what a power loss can take.
"""

from __future__ import annotations

import json
import os
import struct
import threading
import time
import zlib
from collections import deque
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd

from anklegait._json import dumps
from anklegait.errors import AnkleGaitError, ParameterError

if TYPE_CHECKING:
    from anklegait.hardware.session import SessionSummary

MAGIC = b"AGCK"
_HEAD = struct.Struct("<4scII")


class LogFormatError(AnkleGaitError):
    """A file that is not a tick log (bad first chunk)."""


def _chunk(kind: bytes, payload: bytes) -> bytes:
    return _HEAD.pack(MAGIC, kind, len(payload), zlib.crc32(payload)) + payload


class TickLog:
    """Writer: ``append(row)`` per tick; ``close()`` flushes. Columns fixed at creation.

    The loop thread only packs rows into chunks; a writer thread does the ``write`` and the
    periodic ``fsync``, so a slow disk (an ``fsync`` blocks writes to its file) never stalls
    a tick. ``flush()`` waits until everything appended so far is in the file.
    """

    def __init__(
        self,
        path: str | Path,
        columns: list[str],
        meta: dict[str, Any] | None = None,
        flush_rows: int = 10,
        fsync_s: float = 1.0,
    ) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.columns = list(columns)
        self.flush_rows = flush_rows
        self.fsync_s = fsync_s
        self._fd = os.open(self.path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC | os.O_APPEND, 0o644)
        self._rows: list[tuple[float, ...]] = []
        self.rows_written = 0
        header = {"columns": self.columns, "meta": meta or {}, "format": 1}
        os.write(self._fd, _chunk(b"H", dumps(header, indent=None).encode()))
        self._pending: deque[tuple[bytes, int]] = deque()
        self._wake = threading.Event()
        self._idle = threading.Event()
        self._idle.set()
        self._stop = False
        self._writer = threading.Thread(target=self._write_loop, name="ticklog", daemon=True)
        self._writer.start()

    def _write_loop(self) -> None:
        last_sync = time.monotonic()
        while True:
            self._wake.wait(0.1)
            self._wake.clear()
            while self._pending:
                chunk, rows = self._pending.popleft()
                os.write(self._fd, chunk)
                self.rows_written += rows
            if not self._pending:
                self._idle.set()
            if time.monotonic() - last_sync >= self.fsync_s:
                os.fsync(self._fd)
                last_sync = time.monotonic()
            if self._stop and not self._pending:
                return

    def _enqueue(self, chunk: bytes, rows: int) -> None:
        self._idle.clear()
        self._pending.append((chunk, rows))
        self._wake.set()

    def append(self, row: tuple[float, ...] | list[float]) -> None:
        """Add one tick (one value per column)."""
        if len(row) != len(self.columns):
            raise ParameterError(
                f"{self.path}: row has {len(row)} values, need {len(self.columns)}"
            )
        self._rows.append(tuple(row))
        if len(self._rows) >= self.flush_rows:
            self._pack()

    def _pack(self) -> None:
        if self._rows and self._fd >= 0:
            payload = np.asarray(self._rows, dtype="<f8").tobytes()
            self._enqueue(_chunk(b"R", payload), len(self._rows))
            self._rows = []

    def flush(self, timeout_s: float = 5.0) -> None:
        """Hand the buffered rows to the writer and wait until they are written."""
        self._pack()
        self._idle.wait(timeout_s)

    def write_summary(self, summary: SessionSummary | Mapping[str, Any]) -> None:
        """Append the run's summary (timing statistics, faults) as a JSON chunk (a
        :class:`~anklegait.hardware.session.SessionSummary` as its ``to_json()``)."""
        body = summary if isinstance(summary, Mapping) else summary.to_json()
        self._pack()
        if self._fd >= 0:
            self._enqueue(_chunk(b"S", dumps(body, indent=None).encode()), 0)
        self._idle.wait(5.0)

    def close(self) -> None:
        """Flush, fsync and close (idempotent)."""
        if self._fd < 0:
            return
        self._pack()
        self._stop = True
        self._wake.set()
        self._writer.join(10.0)
        os.fsync(self._fd)
        os.close(self._fd)
        self._fd = -1

    def __enter__(self) -> TickLog:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


@dataclass
class LogContents:
    """What :func:`read_log` found: the header, the rows and the state of the tail."""

    columns: list[str]
    meta: dict[str, Any]
    frame: pd.DataFrame
    chunks: int = 0
    torn_tail_bytes: int = 0
    summary: dict[str, Any] | None = None
    notes: list[str] = field(default_factory=list)


def read_log(path: str | Path) -> LogContents:
    """Read every intact chunk; a torn tail is counted in ``torn_tail_bytes``, not raised."""
    p = Path(path)
    try:
        data = p.read_bytes()
    except OSError as exc:
        raise LogFormatError(f"{p}: cannot read ({exc.strerror})") from exc
    off, header, blocks, chunks, summary = 0, None, [], 0, None
    while off + _HEAD.size <= len(data):
        magic, kind, n, crc = _HEAD.unpack_from(data, off)
        body = data[off + _HEAD.size : off + _HEAD.size + n]
        if magic != MAGIC or len(body) < n or zlib.crc32(body) != crc:
            break
        if kind == b"H":
            header = json.loads(body)
        elif kind == b"R" and header is not None:
            blocks.append(np.frombuffer(body, dtype="<f8").reshape(-1, len(header["columns"])))
        elif kind == b"S":
            summary = json.loads(body)
        chunks += 1
        off += _HEAD.size + n
    if header is None:
        raise LogFormatError(f"{p}: byte 0: not an anklegait tick log (no intact header chunk)")
    cols = header["columns"]
    rows = np.concatenate(blocks) if blocks else np.empty((0, len(cols)))
    torn = len(data) - off
    notes = [f"ignored a torn tail of {torn} bytes at byte offset {off}"] if torn else []
    frame = pd.DataFrame(rows, columns=cols)
    return LogContents(cols, header.get("meta", {}), frame, chunks, torn, summary, notes)


def log_to_parquet(path: str | Path, out: str | Path) -> LogContents:
    """Convert a tick log to Parquet (the header's metadata goes into the file's metadata)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    contents = read_log(path)
    table = pa.Table.from_pandas(contents.frame, preserve_index=False)
    meta = dict(table.schema.metadata or {})
    meta[b"anklegait.log_meta"] = dumps(contents.meta, indent=None).encode()
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    pq.write_table(table.replace_schema_metadata(meta), out)
    return contents

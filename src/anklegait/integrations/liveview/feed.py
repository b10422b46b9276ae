"""The loop's side of the live view: a shared-memory ring of ticks.

The 100 Hz loop must not wait for a browser. Each tick it writes one row of floats into a
ring in shared memory (a few microseconds, no lock, no allocation) and bumps a counter; the
view's server runs in another process and reads the rows it has not sent yet. A reader that
fell a whole ring behind learns it from the counter and skips ahead (it never sends a row
that was being overwritten).
"""

from __future__ import annotations

import contextlib
import math
import os
import time
from dataclasses import dataclass
from multiprocessing import shared_memory

import numpy as np
from numpy.typing import NDArray

from anklegait.errors import AnkleGaitError
from anklegait.hardware.loop import HEALTH_CODES, TickView
from anklegait.hardware.safety import REASONS

#: The columns of a row, in order (units in the names; codes: see :func:`code_names`).
COLUMNS: tuple[str, ...] = (
    "t_s",
    "phase_pct",
    "speed_mps",
    "reference_deg",
    "ankle_deg",
    "torque_nm",
    "current_a",
    "temperature_c",
    "health",
    "state",
    "reason",
    "motor_fault",
    "overruns",
    "published_s",
)
STATE_CODES: dict[str, int] = {"run": 0, "safe": 1, "stop": 2}
#: Default ring length (rows): 20 s at 100 Hz.
RING_ROWS = 2048
_HEADER = 8  # float64 slots before the rows: [0] rows written


def code_names() -> dict[str, list[str]]:
    """The names behind the code columns (index = code), for the page's legend."""
    from anklegait.hardware.protocols.cubemars import MotorFault

    health = sorted(HEALTH_CODES, key=HEALTH_CODES.__getitem__)
    state = sorted(STATE_CODES, key=STATE_CODES.__getitem__)
    faults = [f.name.lower().replace("_", "-") for f in sorted(MotorFault)]
    return {"health": health, "state": state, "reason": list(REASONS), "motor_fault": faults}


@dataclass(frozen=True)
class FeedSpec:
    """Where a feed lives: the shared-memory block's name, the ring's length (rows) and the
    writer's process id."""

    name: str
    rows: int = RING_ROWS
    writer_pid: int = 0

    def __post_init__(self) -> None:
        if self.rows < 16:
            raise AnkleGaitError(f"FeedSpec.rows: {self.rows} is under 16")


def _view(buf: memoryview | None, rows: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    if buf is None:
        raise AnkleGaitError("live view: the tick feed's shared block is closed")
    a = np.ndarray((_HEADER + rows * len(COLUMNS),), dtype=np.float64, buffer=buf)
    return a[:_HEADER], a[_HEADER:].reshape(rows, len(COLUMNS))


class TickFeed:
    """The writer: ``feed.on_tick`` is the loop's ``on_tick`` callback."""

    def __init__(self, rows: int = RING_ROWS) -> None:
        size = 8 * (_HEADER + rows * len(COLUMNS))
        self._shm = shared_memory.SharedMemory(create=True, size=size)
        self.spec = FeedSpec(self._shm.name, rows, os.getpid())
        self._head, self._ring = _view(self._shm.buf, rows)
        self._head[:] = 0.0
        self._n = 0
        self._reasons = {r: i for i, r in enumerate(REASONS)}

    def on_tick(self, v: TickView) -> None:
        """Write the tick into the ring (no lock: the row first, then the counter)."""
        self._ring[self._n % self.spec.rows] = (
            v.t_s, v.phase_pct, v.speed_mps, v.desired_deg, v.measured_deg, v.torque_nm,
            v.current_a, v.temperature_c, HEALTH_CODES.get(v.health, 2),
            STATE_CODES.get(v.state, 2), self._reasons.get(v.reason, -1), v.motor_fault,
            v.overruns, time.monotonic(),
        )  # fmt: skip
        self._n += 1
        self._head[0] = self._n

    @property
    def written(self) -> int:
        """Rows written so far."""
        return self._n

    def close(self) -> None:
        """Release and remove the shared block."""
        self._head = self._ring = np.zeros((0, 0))
        self._shm.close()
        self._shm.unlink()


class FeedReader:
    """The server's side: :meth:`read` returns the rows written since the last call."""

    def __init__(self, spec: FeedSpec) -> None:
        try:
            self._shm = shared_memory.SharedMemory(name=spec.name, create=False)
        except FileNotFoundError as exc:
            raise AnkleGaitError(f"live view: no tick feed named '{spec.name}'") from exc
        if spec.writer_pid != os.getpid():
            _untrack(self._shm)
        self.spec = spec
        self._head, self._ring = _view(self._shm.buf, spec.rows)
        self.next = 0
        self.skipped = 0

    @property
    def written(self) -> int:
        """Rows the writer has written so far."""
        return int(self._head[0])

    def read(self, limit: int | None = None) -> NDArray[np.float64]:
        """The new rows (oldest first, at most ``limit`` of the newest), shape (n, columns)."""
        n, rows = int(self._head[0]), self.spec.rows
        start = max(self.next, n - rows + 1)  # the oldest row not being overwritten
        if limit is not None:
            start = max(start, n - limit)
        self.skipped += start - self.next
        idx = np.arange(start, n) % rows
        out = self._ring[idx].copy()
        lapped = int(self._head[0]) - rows + 1  # rows under this may be (being) overwritten
        if lapped > start:  # the writer overwrote rows while they were copied: drop those
            out = out[lapped - start :]
            self.skipped += lapped - start
        self.next = n
        return out

    def close(self) -> None:
        """Detach from the shared block (the writer removes it)."""
        self._head = self._ring = np.zeros((0, 0))
        self._shm.close()


def _untrack(shm: shared_memory.SharedMemory) -> None:
    """Python < 3.13 registers an attached block with this process's resource tracker, which
    would remove the writer's block when the reader's process exits: undo that."""
    from multiprocessing import resource_tracker

    # trackers differ between versions; the block is the writer's anyway
    with contextlib.suppress(Exception):
        resource_tracker.unregister(shm._name, "shared_memory")  # type: ignore[attr-defined]


def rows_to_json(rows: NDArray[np.float64]) -> list[list[float | None]]:
    """Rows as JSON-ready lists (NaN → None, values rounded to 4 decimals)."""
    return [[None if not math.isfinite(x) else round(float(x), 4) for x in r] for r in rows]

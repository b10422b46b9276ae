"""Simulated load cell: frames of a vertical stance load following the trial's gait phase."""

from __future__ import annotations

import math
from pathlib import Path

from anklegait.hardware.protocols import loadcell as lc
from anklegait.hardware.simulated.pty_device import Clock, PtyDevice
from anklegait.hardware.simulated.trial import ImuTrial


class SimulatedLoadcell(PtyDevice):
    """Sends a frame per trial sample: offset counts + a body-weight stance bump on z.

    The force shape (a half-sine of ``body_weight_n`` over the first 60 % of the stride) is
    an illustration, not measured data; ``counts_per_n`` inverts the default calibration.
    """

    def __init__(
        self,
        trial: ImuTrial,
        clock: Clock,
        body_weight_n: float = 700.0,
        offset_counts: tuple[int, int, int] = (1200, -800, 5000),
        counts_per_n: float = 100.0,
        fmt: lc.LoadCellFormat = lc.LoadCellFormat(),
        directory: Path | None = None,
    ) -> None:
        super().__init__("loadcell", clock, directory)
        self.trial, self.fmt = trial, fmt
        self.body_weight_n, self.offset, self.k = body_weight_n, offset_counts, counts_per_n
        self._t0: float | None = None
        self._next = 0

    def force_z_n(self, k: int) -> float:
        """Vertical force (N) at sample ``k``."""
        p = self.trial.phase_pct[k % self.trial.n]
        if not math.isfinite(p) or p >= 60.0:
            return 0.0
        return self.body_weight_n * math.sin(math.pi * p / 60.0)

    def tick(self, now_s: float) -> None:
        """Send the frames that are due."""
        if self._t0 is None:
            self._t0 = now_s
        due = int((now_s - self._t0) * self.trial.rate_hz) + 1
        out = b""
        while self._next < due:
            fz = self.force_z_n(self._next)
            counts = (self.offset[0], self.offset[1], self.offset[2] + round(fz * self.k))
            out += lc.encode_frame(lc.LoadCellFrame(self._next & 0xFF, counts), self.fmt)
            self._next += 1
        self.send(out)

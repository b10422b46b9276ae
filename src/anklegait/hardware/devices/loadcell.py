"""The 3-axis load cell as a device (Open-Source Leg ``LoadcellBase`` names, N and N·m).

The LZ-SWF58 measures three forces; the moments of the SDK's interface are not measured
and read NaN. Frame layout: our documented assumption, :class:`LoadCellFormat`.
"""

from __future__ import annotations

import math

import numpy as np

from anklegait.hardware.devices.base import LinkedDevice
from anklegait.hardware.protocols import loadcell as lc
from anklegait.hardware.transport import Transport


class SerialLoadcell(LinkedDevice):
    """Load cell frames on a serial transport, calibrated and tared."""

    def __init__(
        self,
        transport: Transport,
        *,
        tag: str = "loadcell",
        fmt: lc.LoadCellFormat = lc.LoadCellFormat(),
        calibration: lc.LoadCellCalibration | None = None,
    ) -> None:
        super().__init__(transport, tag)
        self.parser = lc.LoadCellParser(fmt)
        self.calibration = calibration or lc.LoadCellCalibration()
        self._tared = False
        self.frame: lc.LoadCellFrame | None = None
        self.frames: list[lc.LoadCellFrame] = []

    def start(self) -> None:
        """Open the link."""
        self._open()

    def stop(self) -> None:
        """Close the link."""
        self._close()

    def update(self) -> list[lc.LoadCellFrame]:
        """Read and parse; return the frames completed."""
        self._require_started()
        self.frames = self.parser.feed(self.read_link())
        if self.frames:
            self.frame = self.frames[-1]
        return self.frames

    def calibrate(self, unloaded: list[tuple[int, ...]] | None = None) -> None:
        """Tare: the mean of ``unloaded`` frames' counts (default: the frames of the last
        update) becomes the zero."""
        samples = unloaded if unloaded is not None else [f.counts for f in self.frames]
        self.calibration = self.calibration.tared(samples)
        self._tared = True

    def reset(self) -> None:
        """Forget the tare."""
        self.calibration = lc.LoadCellCalibration(self.calibration.matrix_n_per_count)
        self._tared = False

    @property
    def is_calibrated(self) -> bool:
        """True after a tare."""
        return self._tared

    @property
    def forces_n(self) -> np.ndarray:
        """(fx, fy, fz) in N (NaN before the first frame)."""
        if self.frame is None:
            return np.full(3, math.nan)
        return self.calibration.forces_n(self.frame.counts)

    @property
    def data(self) -> np.ndarray:
        """Forces (N)."""
        return self.forces_n

    @property
    def fx(self) -> float:
        """Force along x (N)."""
        return float(self.forces_n[0])

    @property
    def fy(self) -> float:
        """Force along y (N)."""
        return float(self.forces_n[1])

    @property
    def fz(self) -> float:
        """Force along z (N)."""
        return float(self.forces_n[2])

    @property
    def mx(self) -> float:
        """Not measured by a 3-axis cell (NaN)."""
        return math.nan

    @property
    def my(self) -> float:
        """Not measured by a 3-axis cell (NaN)."""
        return math.nan

    @property
    def mz(self) -> float:
        """Not measured by a 3-axis cell (NaN)."""
        return math.nan

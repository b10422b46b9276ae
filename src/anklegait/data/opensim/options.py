"""Settings of an import."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from anklegait.data.opensim import events as ev
from anklegait.data.opensim.kinematics import ENGINES
from anklegait.errors import ParameterError


@dataclass(frozen=True)
class ImportOptions:
    """Settings of an import (rates in Hz, lengths in m, speeds in m/s)."""

    engine: str = "auto"
    rate_hz: float = 100.0
    sides: tuple[str, ...] = ("right", "left")
    lowpass_hz: float | None = 15.0
    min_travel_m: float = 0.5
    plate_side_margin_m: float = 0.1
    speed_warn_mps: float = 0.15
    max_stride_s: float = 4.0
    grf: ev.GrfThresholds = field(default_factory=ev.GrfThresholds)
    kinematic: ev.KinematicEventParams = field(default_factory=ev.KinematicEventParams)

    def __post_init__(self) -> None:
        if self.engine not in ENGINES:
            raise ParameterError(f"engine must be one of {ENGINES}, got {self.engine!r}")
        if not (np.isfinite(self.rate_hz) and self.rate_hz > 0):
            raise ParameterError(f"rate_hz must be > 0, got {self.rate_hz}")
        bad = [s for s in self.sides if s not in ("right", "left")]
        if bad or not self.sides:
            raise ParameterError(
                f"sides must be a non-empty subset of ('right', 'left'), got {bad}"
            )

"""Gait phase from the network, steadied by the time since the last shank event.

On unseen real subjects the network's phase carries a per-trial bias: nearly half of its
squared error on the strict folds is each trial's mean error (docs/models.md). The
time-based baseline (:class:`~anklegait.models.baselines.time_based.TimeBasedEstimator`:
the time since the shank's last forward peak over the mean of the last strides) has no such
bias on steady treadmill strides, but it has no estimate before a trial's first timed
stride and it lags when the stride time changes (overground walks hold one or two strides
per side). :func:`fuse_event_phase` takes, where the timer has an estimate, the circular
weighted mean of the two phases and the network's phase elsewhere; both inputs are causal,
so the blend is too. Speed, ankle angle and velocity are left as the network gives them.
:class:`StreamingPhaseFusion` does the same one sample at a time (a device loop in Python;
the generated C stream does not have it yet).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike, NDArray

from anklegait.models.baselines.time_based import TimeBasedEstimator
from anklegait.models.baselines.time_based_stream import StreamingEventTimer


@dataclass(frozen=True)
class PhaseFusionConfig:
    """weight: share (0-1) of the event-timed phase where the timer has an estimate (0: the
    network alone, 1: the timer alone). 0.7 was chosen on the seed-0 strict folds
    (docs/models.md, *shank-event timing*)."""

    weight: float = 0.7

    def __post_init__(self) -> None:
        if not (math.isfinite(self.weight) and 0.0 <= self.weight <= 1.0):
            raise ValueError(f"weight must be in [0, 1], got {self.weight}")

    def to_dict(self) -> dict[str, Any]:
        """JSON form."""
        return asdict(self)


def circular_blend_pct(a_pct: ArrayLike, b_pct: ArrayLike, weight: float) -> NDArray[np.float64]:
    """``weight * a + (1 - weight) * b`` on the phase circle (%), in ``[0, 100)``: the blend
    of 99 % and 1 % at 0.5 is 0 %, not 50 %."""
    to_rad = 2.0 * np.pi / 100.0
    a = np.asarray(a_pct, float) * to_rad
    b = np.asarray(b_pct, float) * to_rad
    z = weight * np.exp(1j * a) + (1.0 - weight) * np.exp(1j * b)
    return np.asarray(np.mod(np.angle(z) / to_rad, 100.0), float)


def fuse_event_phase(
    pred: pd.DataFrame, timed_phase_pct: ArrayLike, config: PhaseFusionConfig | None = None
) -> pd.DataFrame:
    """``pred`` (rows aligned with ``timed_phase_pct``) with its ``phase_pct`` blended with
    the event-timed phase (%) where that is finite; other columns unchanged."""
    cfg = config or PhaseFusionConfig()
    timed = np.asarray(timed_phase_pct, float)
    if timed.shape != (len(pred),):
        raise ValueError(f"timed phase has shape {timed.shape}, predictions {len(pred)} rows")
    out = pred.copy()
    net = out["phase_pct"].to_numpy(float)
    has = np.isfinite(timed) & np.isfinite(net)
    fused = net.copy()
    fused[has] = circular_blend_pct(timed[has], net[has], cfg.weight)
    out["phase_pct"] = fused
    return out


class StreamingPhaseFusion:
    """:func:`fuse_event_phase` one sample at a time, with its own event timer.

    ``timer``: a :class:`~anklegait.models.baselines.time_based.TimeBasedEstimator` fitted on
    labelled recordings (the wearer's or other people's); ``rate_hz``: the IMU rate. Feed
    :meth:`step` the sagittal shank angle (deg) and rate (deg/s) and the network's phase (%)
    of each sample, in time order; :meth:`reset` at the start of a trial.
    """

    def __init__(
        self,
        timer: TimeBasedEstimator,
        config: PhaseFusionConfig | None = None,
        rate_hz: float = 100.0,
    ) -> None:
        self.config = config or PhaseFusionConfig()
        self.events = StreamingEventTimer(timer, rate_hz)

    def reset(self) -> None:
        """Forget the trial."""
        self.events.reset()

    def step(
        self, time_s: float, angle_deg: float, rate_dps: float, network_phase_pct: float
    ) -> float:
        """The fused phase (%) at this sample: the network's until a stride is timed."""
        timed = self.events.step(time_s, angle_deg, rate_dps)
        if not (math.isfinite(timed) and math.isfinite(network_phase_pct)):
            return network_phase_pct
        return float(circular_blend_pct(timed, network_phase_pct, self.config.weight))

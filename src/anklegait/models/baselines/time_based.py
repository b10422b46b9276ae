"""Time-based phase: time since the last detected gait event over the mean stride time.

The event is a turning point of the shank's sagittal angle (the forward peak just before
heel strike, or the backward peak near toe-off), detected causally as a zero crossing of
the shank rate with hysteresis and a refractory time. :meth:`fit` learns which turning
point to use (the one that falls at the steadiest phase), the labelled phase at that event
and a prior stride time (the training median) which ``use_prior=True`` uses until the
wearer's first stride has been timed (by default there is no estimate until then).
"""

from __future__ import annotations

from typing import Literal, Self

import numpy as np
import pandas as pd

from anklegait.data.dataset import Dataset
from anklegait.errors import ParameterError
from anklegait.models.base import BaseEstimator
from anklegait.models.baselines._common import (
    ANGLE,
    RATE,
    FloatArray,
    IntArray,
    circular_mean_pct,
    circular_spread_pct,
    labelled,
    require_columns,
    running_range,
    sample_rate_hz,
    trial_rows,
)
from anklegait.streaming.event_timer import TIE_S, EventDetectorConfig, EventKind


class EventDetector(EventDetectorConfig):
    """Causal detection of the shank angle's forward (``max``) or backward (``min``) peak
    over a whole trial. The settings are those of :class:`EventDetectorConfig`
    (``anklegait.streaming.event_timer``, whose ``StreamingEventTimer`` detects the same
    events one sample at a time)."""

    def detect(
        self, time_s: FloatArray, rate_dps: FloatArray, angle_deg: FloatArray | None = None
    ) -> IntArray:
        """Indices of the events of one trial: the first sample where the rate has crossed
        zero (falling for ``max``, rising for ``min``) after exceeding ``hysteresis`` times
        its running half-range on the other side, at least ``min_stride_s`` after the last.
        With ``angle_deg`` and ``depth > 0`` the angle must also lie beyond ``depth`` times
        its running half-range from its running centre (on the peak's side), which rejects
        the small stance wiggles of running."""
        signed = rate_dps if self.kind == "max" else -rate_dps
        fs = sample_rate_hz(time_s)
        window = round(self.window_s * fs)
        _, half = running_range(signed, window, 1)
        armed_level = self.hysteresis * half
        cross = np.flatnonzero((signed[:-1] > 0) & (signed[1:] <= 0)) + 1
        if angle_deg is not None and self.depth > 0:
            a = angle_deg if self.kind == "max" else -angle_deg
            centre, a_half = running_range(a, window, 1)
            cross = cross[a[cross] >= centre[cross] + self.depth * a_half[cross]]
        above = signed > armed_level
        events: list[int] = []
        last_t = -np.inf
        last_k = 0
        for k in cross:
            if time_s[k] - last_t < self.min_stride_s - TIE_S:
                continue
            if not above[last_k:k].any():
                continue
            events.append(int(k))
            last_t, last_k = time_s[k], int(k)
        return np.asarray(events, dtype=np.int64)


def stride_time_estimates(
    time_s: FloatArray, events: IntArray, n_strides: int, prior_s: float
) -> FloatArray:
    """At each event, the mean duration of the last ``n_strides`` strides (``prior_s`` at the
    first event)."""
    durations = np.diff(time_s[events])
    out = np.full(events.size, prior_s)
    for j in range(1, events.size):
        out[j] = durations[max(0, j - n_strides) : j].mean()
    return out


def time_based_phase(
    time_s: FloatArray, events: IntArray, stride_s: FloatArray, event_phase_pct: float
) -> FloatArray:
    """Phase (%) of each sample: ``event_phase + 100 * (t - t_event) / stride_s`` with the
    elapsed fraction capped just below one stride; NaN before the first event."""
    out = np.full(time_s.size, np.nan)
    bounds = np.r_[events, time_s.size]
    for j in range(events.size):
        a, b = bounds[j], bounds[j + 1]
        frac = np.minimum((time_s[a:b] - time_s[a]) / stride_s[j], 0.999)
        out[a:b] = np.mod(event_phase_pct + 100.0 * frac, 100.0)
    return out


class TimeBasedEstimator(BaseEstimator):
    """Gait phase from the time since the last detected shank event.

    event: ``"max"`` (forward peak), ``"min"`` (backward peak) or ``"auto"`` (the one whose
        labelled phase is steadiest in training).
    n_strides: strides averaged for the stride-time estimate.
    min_stride_s: shortest time (s) between two detected events (refractory time).
    hysteresis: the rate must first exceed this share of its running half-range on the other
        side of zero before a crossing counts.
    depth: the angle must lie this share of its running half-range beyond its running
        centre at the event (0: off); rejects running's stance wiggles.
    use_prior: before the first stride is timed, use the training median stride time
        instead of giving no estimate.
    """

    outputs_: tuple[str, ...] = ("phase_pct",)

    def __init__(
        self,
        *,
        event: Literal["auto", "max", "min"] = "auto",
        n_strides: int = 3,
        min_stride_s: float = 0.4,
        hysteresis: float = 0.25,
        depth: float = 0.3,
        use_prior: bool = False,
    ) -> None:
        self.event = event
        self.depth = depth
        self.use_prior = use_prior
        self.n_strides = n_strides
        self.min_stride_s = min_stride_s
        self.hysteresis = hysteresis

    def _detector(self, kind: EventKind) -> EventDetector:
        return EventDetector(kind, self.min_stride_s, self.hysteresis, self.depth)

    def _events(self, dataset: Dataset, kind: EventKind) -> list[tuple[IntArray, IntArray]]:
        """Per trial: its rows (time order) and the positions of its events in them."""
        require_columns(dataset, ("time_s", ANGLE, RATE), type(self).__name__)
        time = dataset.frame["time_s"].to_numpy(dtype=float)
        rate = dataset.frame[RATE].to_numpy(dtype=float)
        angle = dataset.frame[ANGLE].to_numpy(dtype=float)
        det = self._detector(kind)
        return [
            (rows, det.detect(time[rows], rate[rows], angle[rows]))
            for rows in trial_rows(dataset.frame)
        ]

    def fit(self, dataset: Dataset) -> Self:
        """Choose the event, learn its labelled phase and the prior stride time."""
        if self.event not in ("auto", "max", "min"):
            raise ParameterError(f"event must be 'auto', 'max' or 'min', got {self.event!r}")
        kinds: list[EventKind] = ["max", "min"] if self.event == "auto" else [self.event]
        phase = labelled(dataset, "phase_pct")
        time = dataset.frame["time_s"].to_numpy(dtype=float)
        best: tuple[float, EventKind, float, float] | None = None
        for kind in kinds:
            found = self._events(dataset, kind)
            at_event = np.concatenate([phase[rows[ev]] for rows, ev in found])
            at_event = at_event[np.isfinite(at_event)]
            durations = np.concatenate([np.diff(time[rows[ev]]) for rows, ev in found])
            spread = circular_spread_pct(at_event)
            if best is None or spread < best[0]:
                prior = float(np.median(durations)) if durations.size else 1.0
                best = (spread, kind, circular_mean_pct(at_event), prior)
        if best is None or not np.isfinite(best[0]):
            raise ParameterError("TimeBasedEstimator: no gait events found in the training data")
        self.event_spread_pct_, self.event_kind_, self.event_phase_pct_, self.prior_stride_s_ = best
        return self

    def predict(self, dataset: Dataset) -> pd.DataFrame:
        """Causal phase estimates (%): NaN before each trial's first event, and (unless
        ``use_prior``) until its first stride has been timed."""
        time = dataset.frame["time_s"].to_numpy(dtype=float)
        out = np.full(len(dataset.frame), np.nan)
        for rows, ev in self._events(dataset, self.event_kind_):
            t = time[rows]
            stride = stride_time_estimates(t, ev, self.n_strides, self.prior_stride_s_)
            if not self.use_prior:
                stride[:1] = np.nan
            out[rows] = time_based_phase(t, ev, stride, self.event_phase_pct_)
        return pd.DataFrame({"phase_pct": out})

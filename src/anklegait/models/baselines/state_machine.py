"""A two-state machine over the shank's gait events (stance/swing), phase within each state.

Two causal events per stride are detected with the time-based baseline's detector: the
shank's forward peak (``max``, late swing, next to heel strike) and its backward peak
(``min``, next to toe-off), each only where the angle is in the outer ``depth`` part of its
running range (so running's stance wiggle does not count). They must alternate: the machine
is in one state from a ``max`` event to the next ``min`` event and in the other until the
next ``max``; an event that does not switch the state is ignored. Within a state the phase
runs linearly from the labelled phase of the state's opening event to that of its closing
event over the mean duration of the last ``n_strides`` completed visits to that state, and
waits just short of the closing phase if the event is late. :meth:`fit` learns both event phases.
"""

from __future__ import annotations

from typing import Self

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
    labelled,
    require_columns,
    trial_rows,
)
from anklegait.models.baselines.time_based import EventDetector


def alternating_events(max_events: IntArray, min_events: IntArray) -> tuple[IntArray, IntArray]:
    """Merge both event lists in time; keep an event only if it switches the state.
    Returns indices and kinds (0 = ``max`` opens state 0, 1 = ``min`` opens state 1)."""
    idx = np.r_[max_events, min_events]
    kind = np.r_[np.zeros(max_events.size, np.int64), np.ones(min_events.size, np.int64)]
    order = np.argsort(idx, kind="stable")
    idx, kind = idx[order], kind[order]
    keep = np.r_[True, kind[1:] != kind[:-1]] if idx.size else np.zeros(0, bool)
    # after dropping repeats the kinds alternate; a repeat never follows a kept repeat
    return idx[keep].astype(np.int64), kind[keep]


def state_machine_phase(
    time_s: FloatArray,
    events: IntArray,
    kinds: IntArray,
    event_phase_pct: tuple[float, float],
    n_strides: int,
) -> FloatArray:
    """Phase (%) per sample; NaN until a visit to the current state has been timed."""
    out = np.full(time_s.size, np.nan)
    span = [
        np.mod(event_phase_pct[1] - event_phase_pct[0], 100.0),
        np.mod(event_phase_pct[0] - event_phase_pct[1], 100.0),
    ]
    past: list[list[float]] = [[], []]
    bounds = np.r_[events, time_s.size]
    for j in range(events.size):
        a, b, state = bounds[j], bounds[j + 1], int(kinds[j])
        if past[state]:
            mean_s = float(np.mean(past[state][-n_strides:]))
            frac = np.minimum((time_s[a:b] - time_s[a]) / mean_s, 0.999)
            out[a:b] = np.mod(event_phase_pct[state] + frac * span[state], 100.0)
        if j + 1 < events.size:
            past[state].append(float(time_s[bounds[j + 1]] - time_s[a]))
    return out


class StateMachineEstimator(BaseEstimator):
    """Gait phase from a stance/swing state machine driven by two shank events.

    n_strides: completed visits to a state averaged for its duration.
    min_stride_s: shortest time (s) between two detected events (refractory time).
    hysteresis: the rate must first exceed this share of its running half-range on the other
        side of zero before a crossing counts.
    depth: the angle must lie this share of its running half-range beyond its running
        centre at the event (0: off); rejects running's stance wiggles.
    """

    outputs_: tuple[str, ...] = ("phase_pct",)

    def __init__(
        self,
        *,
        n_strides: int = 3,
        min_stride_s: float = 0.4,
        hysteresis: float = 0.25,
        depth: float = 0.3,
    ) -> None:
        self.n_strides = n_strides
        self.min_stride_s = min_stride_s
        self.hysteresis = hysteresis
        self.depth = depth

    def _events(self, dataset: Dataset) -> list[tuple[IntArray, IntArray, IntArray]]:
        require_columns(dataset, ("time_s", ANGLE, RATE), type(self).__name__)
        time = dataset.frame["time_s"].to_numpy(dtype=float)
        rate = dataset.frame[RATE].to_numpy(dtype=float)
        angle = dataset.frame[ANGLE].to_numpy(dtype=float)
        hi = EventDetector("max", self.min_stride_s, self.hysteresis, self.depth)
        lo = EventDetector("min", self.min_stride_s, self.hysteresis, self.depth)
        out = []
        for rows in trial_rows(dataset.frame):
            t, r, a = time[rows], rate[rows], angle[rows]
            ev, kinds = alternating_events(hi.detect(t, r, a), lo.detect(t, r, a))
            out.append((rows, ev, kinds))
        return out

    def fit(self, dataset: Dataset) -> Self:
        """Learn the labelled phase of the two events."""
        phase = labelled(dataset, "phase_pct")
        at: list[list[FloatArray]] = [[], []]
        for rows, ev, kinds in self._events(dataset):
            for state in (0, 1):
                at[state].append(phase[rows[ev[kinds == state]]])
        values = [np.concatenate(a) if a else np.zeros(0) for a in at]
        values = [v[np.isfinite(v)] for v in values]
        if min(v.size for v in values) == 0:
            raise ParameterError("StateMachineEstimator: no gait events found in the training data")
        self.event_phase_pct_ = (circular_mean_pct(values[0]), circular_mean_pct(values[1]))
        return self

    def predict(self, dataset: Dataset) -> pd.DataFrame:
        """Causal phase estimates (%), NaN until each state has been timed once."""
        time = dataset.frame["time_s"].to_numpy(dtype=float)
        out = np.full(len(dataset.frame), np.nan)
        for rows, ev, kinds in self._events(dataset):
            out[rows] = state_machine_phase(
                time[rows], ev, kinds, self.event_phase_pct_, self.n_strides
            )
        return pd.DataFrame({"phase_pct": out})

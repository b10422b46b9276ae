"""The time-based phase one sample at a time: what a device loop runs.

:class:`StreamingEventTimer` does :meth:`TimeBasedEstimator.predict
<anklegait.models.baselines.time_based.TimeBasedEstimator.predict>`'s arithmetic per
sample, with O(1) state per step: the causal running centre and half-range of the shank rate
and angle over the detector's window (monotonic queues give the same maxima and minima as
the offline rolling window), the zero crossing with hysteresis, depth and refractory time,
and the mean of the last strides' durations. Fed a trial's samples in order it returns the
offline phases (tested), NaN before the first timed stride.

The detector's settings (:class:`EventDetectorConfig`) and the refractory tie allowance
(:data:`TIE_S`) are defined here, below ``models``: the offline
:class:`~anklegait.models.baselines.time_based.EventDetector` adds its whole-trial
``detect`` to them. The timer reads a fitted timer through :class:`FittedEventTimer`, so a
fitted ``TimeBasedEstimator`` and the runtime's parameters from ``event_phase.json``
(:class:`~anklegait.streaming.event_phase.EventTimerParams`) both drive it.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from typing import Literal, Protocol

from anklegait.errors import ParameterError

EventKind = Literal["max", "min"]

#: Allowance (s) in the refractory test: two events exactly ``min_stride_s`` apart on a
#: clock of whole microseconds (the C stream's) count as apart in float seconds as well.
TIE_S = 1e-9


@dataclass(frozen=True)
class EventDetectorConfig:
    """Settings of the causal detection of the shank angle's forward (``max``) or backward
    (``min``) peak: refractory time (s), hysteresis and depth (shares of the running
    half-ranges) and the running window (s)."""

    kind: EventKind = "max"
    min_stride_s: float = 0.4
    hysteresis: float = 0.25
    depth: float = 0.0
    window_s: float = 2.5


class FittedEventTimer(Protocol):
    """What :class:`StreamingEventTimer` reads of a fitted time-based phase estimator (the
    attributes of a fitted :class:`~anklegait.models.baselines.time_based.TimeBasedEstimator`)."""

    @property
    def n_strides(self) -> int: ...
    @property
    def min_stride_s(self) -> float: ...
    @property
    def hysteresis(self) -> float: ...
    @property
    def depth(self) -> float: ...
    @property
    def use_prior(self) -> bool: ...
    @property
    def event_kind_(self) -> EventKind: ...
    @property
    def event_phase_pct_(self) -> float: ...
    @property
    def prior_stride_s_(self) -> float: ...


class _RunningRange:
    """Causal ``(max + min) / 2`` and ``(max - min) / 2`` of the last ``window`` values."""

    def __init__(self, window: int) -> None:
        self.window = max(int(window), 1)
        self.k = 0
        self._hi: deque[tuple[int, float]] = deque()
        self._lo: deque[tuple[int, float]] = deque()

    def push(self, value: float) -> tuple[float, float]:
        k, hi, lo = self.k, self._hi, self._lo
        while hi and hi[-1][1] <= value:
            hi.pop()
        hi.append((k, value))
        while lo and lo[-1][1] >= value:
            lo.pop()
        lo.append((k, value))
        while hi[0][0] <= k - self.window:
            hi.popleft()
        while lo[0][0] <= k - self.window:
            lo.popleft()
        self.k += 1
        top, bottom = hi[0][1], lo[0][1]
        return (top + bottom) / 2.0, (top - bottom) / 2.0


class StreamingEventTimer:
    """Per-sample phase (%) of a fitted time-based estimator (:class:`FittedEventTimer`) at
    ``rate_hz``.

    :meth:`step` takes the time (s), the sagittal shank angle (deg) and rate (deg/s) of one
    sample and returns the phase, NaN until a stride has been timed (or, with the
    estimator's ``use_prior``, until the first event). :meth:`reset` starts a new trial.
    """

    def __init__(self, timer: FittedEventTimer, rate_hz: float = 100.0) -> None:
        if not hasattr(timer, "event_kind_"):
            raise ParameterError("StreamingEventTimer needs a fitted TimeBasedEstimator")
        if not (math.isfinite(rate_hz) and rate_hz > 0):
            raise ParameterError(f"rate_hz must be > 0, got {rate_hz}")
        self.timer = timer
        self.detector = EventDetectorConfig(
            timer.event_kind_, timer.min_stride_s, timer.hysteresis, timer.depth
        )
        self.window = round(self.detector.window_s * rate_hz)
        self.reset()

    def reset(self) -> None:
        """Forget the trial."""
        self._rate_range = _RunningRange(self.window)
        self._angle_range = _RunningRange(self.window)
        self._prev = math.nan
        self._armed = False
        self._last_event_s = -math.inf
        self._durations: deque[float] = deque(maxlen=self.timer.n_strides)
        self._stride_s = math.nan
        self._n_events = 0

    def step(self, time_s: float, angle_deg: float, rate_dps: float) -> float:
        """The phase (%) at this sample."""
        det = self.detector
        sign = 1.0 if det.kind == "max" else -1.0
        signed, angle = sign * rate_dps, sign * angle_deg
        _, half = self._rate_range.push(signed)
        centre, angle_half = self._angle_range.push(angle)
        above = signed > det.hysteresis * half
        crossed = self._prev > 0 and signed <= 0  # NaN before the first sample: False
        deep = det.depth <= 0 or angle >= centre + det.depth * angle_half
        clear = time_s - self._last_event_s >= det.min_stride_s - TIE_S
        if crossed and deep and clear and self._armed:
            self._event(time_s)
            self._armed = above
        else:
            self._armed = self._armed or above
        self._prev = signed
        return self.phase_at(time_s)

    def _event(self, time_s: float) -> None:
        if self._n_events:
            self._durations.append(time_s - self._last_event_s)
            self._stride_s = sum(self._durations) / len(self._durations)
        else:
            use_prior = self.timer.use_prior
            self._stride_s = self.timer.prior_stride_s_ if use_prior else math.nan
        self._last_event_s = time_s
        self._n_events += 1

    def phase_at(self, time_s: float) -> float:
        """The phase (%) at ``time_s`` from the events seen so far, without a new sample
        (e.g. when the sensor sample is bad): NaN until a stride has been timed."""
        if not self._n_events or not math.isfinite(self._stride_s):
            return math.nan
        frac = min((time_s - self._last_event_s) / self._stride_s, 0.999)
        return (self.timer.event_phase_pct_ + 100.0 * frac) % 100.0

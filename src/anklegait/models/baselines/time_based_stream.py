"""The time-based phase one sample at a time: what a device loop runs.

:class:`StreamingEventTimer` does :meth:`TimeBasedEstimator.predict
<anklegait.models.baselines.time_based.TimeBasedEstimator.predict>`'s arithmetic per
sample, with O(1) state per step: the causal running centre and half-range of the shank rate
and angle over the detector's window (monotonic queues give the same maxima and minima as
the offline rolling window), the zero crossing with hysteresis, depth and refractory time,
and the mean of the last strides' durations. Fed a trial's samples in order it returns the
offline phases (tested), NaN before the first timed stride.
"""

from __future__ import annotations

import math
from collections import deque

from anklegait.models.baselines.time_based import TIE_S, EventDetector, TimeBasedEstimator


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
    """Per-sample phase (%) of a fitted :class:`TimeBasedEstimator` at ``rate_hz``.

    :meth:`step` takes the time (s), the sagittal shank angle (deg) and rate (deg/s) of one
    sample and returns the phase, NaN until a stride has been timed (or, with the
    estimator's ``use_prior``, until the first event). :meth:`reset` starts a new trial.
    """

    def __init__(self, timer: TimeBasedEstimator, rate_hz: float = 100.0) -> None:
        if not hasattr(timer, "event_kind_"):
            raise ValueError("StreamingEventTimer needs a fitted TimeBasedEstimator")
        if not (math.isfinite(rate_hz) and rate_hz > 0):
            raise ValueError(f"rate_hz must be > 0, got {rate_hz}")
        self.timer = timer
        self.detector = EventDetector(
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

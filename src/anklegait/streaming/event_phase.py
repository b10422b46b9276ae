"""The event-timed phase blended into the network's, one sample at a time, and its JSON form.

:class:`StreamingPhaseFusion` runs a :class:`~anklegait.streaming.event_timer.StreamingEventTimer`
on the sagittal shank angle and rate and takes, once it has timed a stride, the circular
weighted mean of its phase and the network's (the Python runtime's fusion; the generated C
stream's is ``runtime.export.cevents``; offline, over a prediction frame, it is
``models.phase_fusion.fuse_event_phase``). A model folder keeps the fitted timer and the
weight as ``event_phase.json`` (:data:`EVENT_PHASE_FILE`, the fields of
:func:`event_phase_params`); :func:`streaming_fusion` reads that form back, validating it.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

from anklegait.errors import ParameterError
from anklegait.streaming.event_timer import EventKind, FittedEventTimer, StreamingEventTimer

_PCT_TO_RAD = 2.0 * math.pi / 100.0


@dataclass(frozen=True)
class PhaseFusionConfig:
    """weight: share (0-1) of the event-timed phase where the timer has an estimate (0: the
    network alone, 1: the timer alone). 0.7 was chosen on the seed-0 strict folds
    (docs/research/event-phase.md)."""

    weight: float = 0.7

    def __post_init__(self) -> None:
        if not (math.isfinite(self.weight) and 0.0 <= self.weight <= 1.0):
            raise ParameterError(f"weight must be in [0, 1], got {self.weight}")

    def to_dict(self) -> dict[str, Any]:
        """JSON form."""
        return asdict(self)


class StreamingPhaseFusion:
    """:func:`~anklegait.models.phase_fusion.fuse_event_phase` one sample at a time, with its
    own event timer.

    ``timer``: a :class:`~anklegait.models.baselines.time_based.TimeBasedEstimator` fitted on
    labelled recordings (the wearer's or other people's), or the :class:`EventTimerParams`
    of one; ``rate_hz``: the IMU rate. Feed :meth:`step` the sagittal shank angle (deg) and
    rate (deg/s) and the network's phase (%) of each sample, in time order; :meth:`reset` at
    the start of a trial.
    """

    def __init__(
        self,
        timer: FittedEventTimer,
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
        return self.blend(self.events.step(time_s, angle_deg, rate_dps), network_phase_pct)

    def blend(self, timed_pct: float, network_phase_pct: float) -> float:
        """The blend of a timed phase and the network's (%; the network's where either is
        not finite)."""
        if not (math.isfinite(timed_pct) and math.isfinite(network_phase_pct)):
            return network_phase_pct
        w = self.config.weight  # circular_blend_pct in scalar math (numpy scalars are slow)
        a, b = timed_pct * _PCT_TO_RAD, network_phase_pct * _PCT_TO_RAD
        x = w * math.cos(a) + (1.0 - w) * math.cos(b)
        y = w * math.sin(a) + (1.0 - w) * math.sin(b)
        return (math.atan2(y, x) / _PCT_TO_RAD) % 100.0


@dataclass(frozen=True)
class EventTimerParams:
    """A fitted time-based phase timer as ``event_phase.json`` stores it (the attributes of a
    fitted :class:`~anklegait.models.baselines.time_based.TimeBasedEstimator` that
    :class:`~anklegait.streaming.event_timer.StreamingEventTimer` reads)."""

    n_strides: int
    min_stride_s: float
    hysteresis: float
    depth: float
    use_prior: bool
    event_kind_: EventKind
    event_phase_pct_: float
    prior_stride_s_: float


#: Fields of :func:`event_phase_params`' JSON form (the model folder's ``event_phase.json``).
EVENT_PHASE_FIELDS: tuple[str, ...] = (
    "weight",
    "event_kind",
    "event_phase_pct",
    "prior_stride_s",
    "n_strides",
    "min_stride_s",
    "hysteresis",
    "depth",
    "use_prior",
)


def event_phase_params(
    timer: FittedEventTimer, config: PhaseFusionConfig | None = None
) -> dict[str, Any]:
    """JSON form of a fitted timer and the blend weight: what a runtime needs to fuse."""
    if not hasattr(timer, "event_kind_"):
        raise ParameterError("event_phase_params needs a fitted TimeBasedEstimator")
    cfg = config or PhaseFusionConfig()
    return {
        "weight": cfg.weight,
        "event_kind": timer.event_kind_,
        "event_phase_pct": float(timer.event_phase_pct_),
        "prior_stride_s": float(timer.prior_stride_s_),
        "n_strides": int(timer.n_strides),
        "min_stride_s": float(timer.min_stride_s),
        "hysteresis": float(timer.hysteresis),
        "depth": float(timer.depth),
        "use_prior": bool(timer.use_prior),
    }


def streaming_fusion(params: dict[str, Any], rate_hz: float = 100.0) -> StreamingPhaseFusion:
    """The :class:`StreamingPhaseFusion` of :func:`event_phase_params`' JSON form; a missing
    or invalid field raises ``ValueError`` naming it."""
    missing = [f for f in EVENT_PHASE_FIELDS if f not in params]
    if missing:
        raise ParameterError(f"event phase parameters: missing field(s) {', '.join(missing)}")
    if params["event_kind"] not in ("max", "min"):
        raise ParameterError(f"event phase field 'event_kind' is {params['event_kind']!r}")
    timer = EventTimerParams(
        n_strides=int(params["n_strides"]),
        min_stride_s=float(params["min_stride_s"]),
        hysteresis=float(params["hysteresis"]),
        depth=float(params["depth"]),
        use_prior=bool(params["use_prior"]),
        event_kind_=params["event_kind"],
        event_phase_pct_=float(params["event_phase_pct"]),
        prior_stride_s_=float(params["prior_stride_s"]),
    )
    return StreamingPhaseFusion(timer, PhaseFusionConfig(float(params["weight"])), rate_hz)


#: The model folder's file of :func:`event_phase_params` (read by ``anklegait evaluate`` and
#: ``runtime.spec.RuntimeModel.from_model_dir``; written by ``anklegait train --event-phase``).
EVENT_PHASE_FILE = "event_phase.json"

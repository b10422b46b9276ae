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
:class:`StreamingPhaseFusion` does the same one sample at a time (the Python runtime's; the
generated C stream's is ``runtime.export.cevents``).
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike, NDArray

from anklegait.data.dataset import Dataset, source_labels
from anklegait.models.baselines.time_based import TimeBasedEstimator
from anklegait.models.baselines.time_based_stream import StreamingEventTimer

_PCT_TO_RAD = 2.0 * math.pi / 100.0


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
    a = np.asarray(a_pct, float) * _PCT_TO_RAD
    b = np.asarray(b_pct, float) * _PCT_TO_RAD
    z = weight * np.exp(1j * a) + (1.0 - weight) * np.exp(1j * b)
    return np.asarray(np.mod(np.angle(z) / _PCT_TO_RAD, 100.0), float)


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
    timer: TimeBasedEstimator, config: PhaseFusionConfig | None = None
) -> dict[str, Any]:
    """JSON form of a fitted timer and the blend weight: what a runtime needs to fuse."""
    if not hasattr(timer, "event_kind_"):
        raise ValueError("event_phase_params needs a fitted TimeBasedEstimator")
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
        raise ValueError(f"event phase parameters: missing field(s) {', '.join(missing)}")
    if params["event_kind"] not in ("max", "min"):
        raise ValueError(f"event phase field 'event_kind' is {params['event_kind']!r}")
    timer = TimeBasedEstimator(
        event=params["event_kind"],
        n_strides=int(params["n_strides"]),
        min_stride_s=float(params["min_stride_s"]),
        hysteresis=float(params["hysteresis"]),
        depth=float(params["depth"]),
        use_prior=bool(params["use_prior"]),
    )
    timer.event_kind_ = params["event_kind"]
    timer.event_phase_pct_ = float(params["event_phase_pct"])
    timer.prior_stride_s_ = float(params["prior_stride_s"])
    return StreamingPhaseFusion(timer, PhaseFusionConfig(float(params["weight"])), rate_hz)


#: The model folder's file of :func:`event_phase_params` (read by ``anklegait evaluate`` and
#: ``runtime.spec.RuntimeModel.from_model_dir``; written by ``anklegait train --event-phase``).
EVENT_PHASE_FILE = "event_phase.json"


def fit_event_phase(train: Dataset, config: PhaseFusionConfig | None = None) -> dict[str, Any]:
    """:func:`event_phase_params` of a timer fitted on ``train``'s recordings (its
    non-synthetic rows; all rows when it has none), as the strict protocol fits it."""
    real = source_labels(train.frame) != "synthetic"
    fit_on = train.select(real) if real.any() else train
    return event_phase_params(TimeBasedEstimator().fit(fit_on), config)


def save_event_phase(folder: Path, params: dict[str, Any]) -> Path:
    """Write ``params`` as ``folder/event_phase.json`` (validated first); return the path."""
    streaming_fusion(params)
    path = Path(folder) / EVENT_PHASE_FILE
    path.write_text(json.dumps(params, indent=2))
    return path


def load_event_phase(folder: Path) -> dict[str, Any] | None:
    """``folder/event_phase.json`` (``None`` when the folder has none); a bad file raises
    ``ValueError`` naming it and the field."""
    path = Path(folder) / EVENT_PHASE_FILE
    if not path.is_file():
        return None
    try:
        params = json.loads(path.read_text())
        streaming_fusion(params)
    except (ValueError, TypeError, KeyError) as exc:
        raise ValueError(f"{path}: {exc}") from exc
    return dict(params)


def apply_event_phase(dataset: Dataset, pred: pd.DataFrame, params: dict[str, Any]) -> pd.DataFrame:
    """``pred`` (rows of ``dataset``) with its phase blended as the runtime blends it: the
    timer of ``params`` run causally over each trial, then :func:`fuse_event_phase`."""
    timer = streaming_fusion(params).events.timer
    timed = timer.predict(dataset)["phase_pct"].reindex(pred.index).to_numpy(float)
    return fuse_event_phase(pred, timed, PhaseFusionConfig(float(params["weight"])))

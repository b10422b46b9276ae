"""Gait phase from the network, steadied by the time since the last shank event.

On unseen real subjects the network's phase carries a per-trial bias: nearly half of its
squared error on the strict folds is each trial's mean error (docs/research/event-phase.md). The
time-based baseline (:class:`~anklegait.models.baselines.time_based.TimeBasedEstimator`:
the time since the shank's last forward peak over the mean of the last strides) has no such
bias on steady treadmill strides, but it has no estimate before a trial's first timed
stride and it lags when the stride time changes (overground walks hold one or two strides
per side). :func:`fuse_event_phase` takes, where the timer has an estimate, the circular
weighted mean of the two phases and the network's phase elsewhere; both inputs are causal,
so the blend is too. Speed, ankle angle and velocity are left as the network gives them.
The same one sample at a time, and the ``event_phase.json`` form a model folder keeps, are
:mod:`anklegait.streaming.event_phase` (``StreamingPhaseFusion``, the Python runtime's; the
generated C stream's is ``runtime.export.cevents``); here are the offline blend and the
fitting, saving and loading of a model folder's event phase.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike, NDArray

from anklegait.data.dataset import Dataset, source_labels
from anklegait.errors import AnkleGaitError, ParameterError
from anklegait.models.baselines.time_based import TimeBasedEstimator
from anklegait.streaming.event_phase import (
    EVENT_PHASE_FILE,
    PhaseFusionConfig,
    event_phase_params,
    streaming_fusion,
)

_PCT_TO_RAD = 2.0 * math.pi / 100.0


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
        raise ParameterError(f"timed phase has shape {timed.shape}, predictions {len(pred)} rows")
    out = pred.copy()
    net = out["phase_pct"].to_numpy(float)
    has = np.isfinite(timed) & np.isfinite(net)
    fused = net.copy()
    fused[has] = circular_blend_pct(timed[has], net[has], cfg.weight)
    out["phase_pct"] = fused
    return out


def event_timer(params: dict[str, Any]) -> TimeBasedEstimator:
    """The fitted :class:`TimeBasedEstimator` of :func:`event_phase_params`' JSON form
    (validated by :func:`streaming_fusion`)."""
    p = streaming_fusion(params).events.timer
    timer = TimeBasedEstimator(
        event=p.event_kind_,
        n_strides=p.n_strides,
        min_stride_s=p.min_stride_s,
        hysteresis=p.hysteresis,
        depth=p.depth,
        use_prior=p.use_prior,
    )
    timer.event_kind_ = p.event_kind_
    timer.event_phase_pct_ = p.event_phase_pct_
    timer.prior_stride_s_ = p.prior_stride_s_
    return timer


def fit_event_phase(train: Dataset, config: PhaseFusionConfig | None = None) -> dict[str, Any]:
    """:func:`event_phase_params` of a timer fitted on ``train``'s recordings (its
    non-synthetic rows; all rows when it has none), as the strict protocol fits it."""
    real = source_labels(train.frame) != "synthetic"
    fit_on = train.select(real) if real.any() else train
    return event_phase_params(TimeBasedEstimator().fit(fit_on), config)


def save_event_phase(folder: Path, params: dict[str, Any]) -> Path:
    """Write ``params`` as ``folder/event_phase.json`` (validated first) and re-seal the
    folder's checksum manifest (after checking the folder still matches it); return the
    path."""
    from anklegait.models.checksums import add_sealed

    streaming_fusion(params)
    return add_sealed(folder, EVENT_PHASE_FILE, params)


class EventPhaseFileError(AnkleGaitError, ValueError):
    """A model folder's ``event_phase.json`` cannot be used; the message names the file."""


def load_event_phase(folder: Path) -> dict[str, Any] | None:
    """``folder/event_phase.json`` (``None`` when the folder has none); a bad file raises
    :class:`EventPhaseFileError` naming it and the field."""
    path = Path(folder) / EVENT_PHASE_FILE
    if not path.is_file():
        return None
    try:
        params = json.loads(path.read_text(encoding="utf-8"))
        if not isinstance(params, dict):
            raise TypeError(f"expected a JSON object, got {type(params).__name__}")
        streaming_fusion(params)
    except (ValueError, TypeError, KeyError, UnicodeDecodeError) as exc:
        raise EventPhaseFileError(f"{path}: {exc}") from exc
    return dict(params)


def apply_event_phase(dataset: Dataset, pred: pd.DataFrame, params: dict[str, Any]) -> pd.DataFrame:
    """``pred`` (rows of ``dataset``) with its phase blended as the runtime blends it: the
    timer of ``params`` run causally over each trial, then :func:`fuse_event_phase`."""
    timer = event_timer(params)
    timed = timer.predict(dataset)["phase_pct"].reindex(pred.index).to_numpy(float)
    return fuse_event_phase(pred, timed, PhaseFusionConfig(float(params["weight"])))

"""Speed from cadence: a least-squares line per locomotion regime over stride features.

Strides are timed by the time-based baseline's event detector (causal). After every event
the features of the last ``n_strides`` strides are known: the stride frequency ``f`` (1/s)
and, for ``features="cadence_range"``, the shank's sagittal excursion ``R`` (rad) over the
last stride, so that ``f * R`` is a stride-length-times-cadence proxy. The model is
``v = a + b f`` (``cadence``) or ``v = a + b f + c f R`` (``cadence_range``), fitted on the
training strides, separately for walking and running. The regime is taken from a linear
discriminant on ``(f, f R)`` learned in fit (``regime="auto"``), from the trial's ``task``
metadata (``"task"``), or ignored (``"none"``). The estimate is held until the next event.
It estimates speed only.
"""

from __future__ import annotations

import itertools
from typing import Literal, Self

import numpy as np
import pandas as pd

from anklegait.data.dataset import Dataset
from anklegait.data.schema import TASKS
from anklegait.errors import ParameterError
from anklegait.models.base import BaseEstimator
from anklegait.models.baselines._common import (
    ANGLE,
    RATE,
    FloatArray,
    IntArray,
    require_columns,
    trial_rows,
)
from anklegait.models.baselines.time_based import EventDetector, TimeBasedEstimator


def stride_features(
    time_s: FloatArray, angle_deg: FloatArray, events: IntArray, n_strides: int
) -> FloatArray:
    """Features ``(f, f R)`` at each event from the strides completed by then (NaN at the
    first event): ``f`` = 1 / mean duration of the last ``n_strides`` strides, ``R`` = mean
    excursion (rad) of the angle over those strides."""
    out = np.full((events.size, 2), np.nan)
    durations = np.diff(time_s[events])
    ranges = np.array([np.ptp(angle_deg[a : b + 1]) for a, b in itertools.pairwise(events)])
    for j in range(1, events.size):
        sl = slice(max(0, j - n_strides), j)
        f = 1.0 / durations[sl].mean()
        out[j] = (f, f * np.radians(ranges[sl].mean()))
    return out


def _design(features: FloatArray, kind: str) -> FloatArray:
    ones = np.ones((features.shape[0], 1))
    return np.hstack([ones, features[:, :1]] if kind == "cadence" else [ones, features])


class CadenceSpeedEstimator(BaseEstimator):
    """Walking/running speed from stride frequency (and shank excursion).

    features: ``"cadence"`` (``v = a + b f``) or ``"cadence_range"`` (adds ``c f R``).
    regime: walking/running from a learned discriminant (``"auto"``), from the ``task``
        column (``"task"``), or one line for both (``"none"``).
    n_strides: strides averaged for the features.
    min_stride_s: shortest time (s) between two detected events (refractory time).
    hysteresis: the rate must first exceed this share of its running half-range on the other
        side of zero before a crossing counts.
    depth: the angle must lie this share of its running half-range beyond its running
        centre at the event (0: off); rejects running's stance wiggles.
    """

    outputs_: tuple[str, ...] = ("speed_mps",)

    def __init__(
        self,
        *,
        features: Literal["cadence", "cadence_range"] = "cadence",
        regime: Literal["auto", "task", "none"] = "auto",
        n_strides: int = 3,
        min_stride_s: float = 0.4,
        hysteresis: float = 0.25,
        depth: float = 0.3,
    ) -> None:
        self.depth = depth
        self.features = features
        self.regime = regime
        self.n_strides = n_strides
        self.min_stride_s = min_stride_s
        self.hysteresis = hysteresis

    def _strides(self, dataset: Dataset) -> list[tuple[IntArray, IntArray, FloatArray]]:
        """Per trial: rows (time order), event positions, features at the events."""
        frame = dataset.frame
        time, angle = frame["time_s"].to_numpy(float), frame[ANGLE].to_numpy(float)
        rate = frame[RATE].to_numpy(float)
        out = []
        for rows in trial_rows(frame):
            ev = self.detector_.detect(time[rows], rate[rows], angle[rows])
            out.append((rows, ev, stride_features(time[rows], angle[rows], ev, self.n_strides)))
        return out

    def _regime_of(self, feats: FloatArray, task: str) -> FloatArray:
        """1.0 for running, 0.0 for walking, per feature row."""
        if self.regime == "none":
            return np.zeros(feats.shape[0])
        if self.regime == "task":
            return np.full(feats.shape[0], 1.0 if task == "run" else 0.0)
        w, b = self.discriminant_
        return (feats @ w + b > 0).astype(float)

    def fit(self, dataset: Dataset) -> Self:
        """Detect strides, then fit the discriminant and one line per regime."""
        if self.features not in ("cadence", "cadence_range"):
            raise ParameterError(
                f"features must be 'cadence' or 'cadence_range': {self.features!r}"
            )
        if self.regime not in ("auto", "task", "none"):
            raise ParameterError(f"regime must be 'auto', 'task' or 'none', got {self.regime!r}")
        require_columns(dataset, ("time_s", ANGLE, RATE, "speed_mps", "task"), "CadenceSpeed")
        phase_fit = TimeBasedEstimator(
            event="auto",
            min_stride_s=self.min_stride_s,
            hysteresis=self.hysteresis,
            depth=self.depth,
        ).fit(dataset)
        self.detector_ = EventDetector(
            phase_fit.event_kind_, self.min_stride_s, self.hysteresis, self.depth
        )
        speed = dataset.frame["speed_mps"].to_numpy(float)
        task = dataset.frame["task"].astype(str).to_numpy()
        feats, v, run = [], [], []
        for rows, ev, f in self._strides(dataset):
            ok = np.isfinite(f).all(axis=1) & np.isfinite(speed[rows[ev]])
            feats.append(f[ok])
            v.append(speed[rows[ev]][ok])
            run.append((task[rows[ev]][ok] == "run").astype(float))
        X, y, is_run = np.vstack(feats), np.concatenate(v), np.concatenate(run)
        if X.shape[0] < 3:
            raise ParameterError("CadenceSpeedEstimator: fewer than 3 timed strides in training")
        self.discriminant_ = _lda(X, is_run)
        regime = is_run if self.regime == "task" else self._regime_of(X, "")
        self.coef_: dict[str, FloatArray] = {}
        for code, name in enumerate(TASKS):
            sel = regime == code
            if sel.sum() < 3:
                sel = np.ones_like(sel)
            A = _design(X[sel], self.features)
            self.coef_[name] = np.linalg.lstsq(A, y[sel], rcond=None)[0]
        return self

    def predict(self, dataset: Dataset) -> pd.DataFrame:
        """Causal speed estimates (m/s), held between events; NaN before the second event."""
        out = np.full(len(dataset.frame), np.nan)
        task = dataset.frame["task"].astype(str).to_numpy() if "task" in dataset.frame else None
        for rows, ev, f in self._strides(dataset):
            if ev.size == 0:
                continue
            regime = self._regime_of(f, task[rows[0]] if task is not None else "walk")
            v = np.where(
                regime > 0.5,
                _design(f, self.features) @ self.coef_["run"],
                _design(f, self.features) @ self.coef_["walk"],
            )
            bounds = np.r_[ev, rows.size]
            for j in range(ev.size):
                out[rows[bounds[j] : bounds[j + 1]]] = v[j]
        return pd.DataFrame({"speed_mps": out})


def _lda(X: FloatArray, label: FloatArray) -> tuple[FloatArray, float]:
    """Fisher discriminant ``x @ w + b > 0`` for label 1; all-walk if a class is missing."""
    if label.min() == label.max():
        return np.zeros(X.shape[1]), 1.0 if label[0] > 0.5 else -1.0
    m1, m0 = X[label > 0.5].mean(axis=0), X[label <= 0.5].mean(axis=0)
    cov = np.cov(X[label > 0.5].T) + np.cov(X[label <= 0.5].T) + 1e-9 * np.eye(X.shape[1])
    w = np.linalg.solve(cov, m1 - m0)
    return w, float(-w @ (m1 + m0) / 2.0)

"""Phase variable from the shank's sagittal phase portrait (Quintero/Villarreal/Gregg style).

The shank angle and its rate (or its leaky integral) are centred and scaled by their causal
running range over the last ``window_s`` seconds; the polar angle of that point is a raw
phase which a map learned in :meth:`fit` shifts (or bends) so that 0 % is heel strike.
"""

from __future__ import annotations

from typing import Literal, Self

import numpy as np
import pandas as pd
from scipy.signal import lfilter

from anklegait.data.dataset import Dataset
from anklegait.errors import ParameterError
from anklegait.models.base import BaseEstimator
from anklegait.models.baselines._common import (
    ANGLE,
    RATE,
    FloatArray,
    PhaseMap,
    labelled,
    learn_phase_map,
    require_columns,
    running_range,
    sample_rate_hz,
    trial_rows,
)


def _leaky_integral(x: FloatArray, dt_s: float, tau_s: float) -> FloatArray:
    """Causal integral of ``x`` that forgets with time constant ``tau_s`` (no drift)."""
    a = float(np.exp(-dt_s / tau_s))
    return np.asarray(lfilter([dt_s], [1.0, -a], x), dtype=float)


class PhasePortraitEstimator(BaseEstimator):
    """Gait phase from atan2 of the normalised shank angle and its rate or integral.

    second: the portrait's second axis: the shank ``"rate"`` or its leaky ``"integral"``.
    window_s: length (s) of the causal running range that centres and scales both axes.
    startup_s: samples (s) needed before a trial's first estimate (``<= window_s``).
    calibrate: ``"shift"`` (one constant offset) or ``"map"`` (an offset per raw-phase bin)
        from the raw phase to the labelled phase.
    n_bins: raw-phase bins of the ``"map"`` calibration.
    integral_tau_s: forgetting time constant (s) of the leaky integral.
    """

    outputs_: tuple[str, ...] = ("phase_pct",)

    def __init__(
        self,
        *,
        second: Literal["rate", "integral"] = "rate",
        window_s: float = 2.5,
        startup_s: float = 1.5,
        calibrate: Literal["shift", "map"] = "map",
        n_bins: int = 20,
        integral_tau_s: float = 1.0,
    ) -> None:
        self.second = second
        self.window_s = window_s
        self.startup_s = startup_s
        self.calibrate = calibrate
        self.n_bins = n_bins
        self.integral_tau_s = integral_tau_s

    def _check(self) -> None:
        if self.second not in ("rate", "integral"):
            raise ParameterError(f"second must be 'rate' or 'integral', got {self.second!r}")
        if self.calibrate not in ("shift", "map"):
            raise ParameterError(f"calibrate must be 'shift' or 'map', got {self.calibrate!r}")
        if not 0 < self.startup_s <= self.window_s:
            raise ParameterError("need 0 < startup_s <= window_s")

    def raw_phase(self, time_s: FloatArray, angle: FloatArray, rate: FloatArray) -> FloatArray:
        """Uncalibrated portrait phase (%) of one trial, causal; NaN during start-up."""
        fs = sample_rate_hz(time_s)
        window, min_periods = round(self.window_s * fs), max(2, round(self.startup_s * fs))
        cx, rx = running_range(angle, window, min_periods)
        x = (angle - cx) / np.where(rx > 0, rx, np.nan)
        if self.second == "rate":
            cy, ry = running_range(rate, window, min_periods)
            y = -(rate - cy) / np.where(ry > 0, ry, np.nan)
        else:
            centred = angle - pd.Series(angle).rolling(window, min_periods=1).mean().to_numpy()
            z = _leaky_integral(centred, 1.0 / fs, self.integral_tau_s)
            cz, rz = running_range(z, window, min_periods)
            y = (z - cz) / np.where(rz > 0, rz, np.nan)
        return np.mod(np.degrees(np.arctan2(y, x)) / 3.6, 100.0)

    def _raw(self, dataset: Dataset) -> FloatArray:
        frame = dataset.frame
        require_columns(dataset, ("time_s", ANGLE, RATE), type(self).__name__)
        out = np.full(len(frame), np.nan)
        time, angle, rate = (frame[c].to_numpy(dtype=float) for c in ("time_s", ANGLE, RATE))
        for rows in trial_rows(frame):
            out[rows] = self.raw_phase(time[rows], angle[rows], rate[rows])
        return out

    def fit(self, dataset: Dataset) -> Self:
        """Learn the map from the raw portrait phase to the labelled phase."""
        self._check()
        raw = self._raw(dataset)
        n_bins = 1 if self.calibrate == "shift" else self.n_bins
        self.phase_map_: PhaseMap = learn_phase_map(raw, labelled(dataset, "phase_pct"), n_bins)
        return self

    def predict(self, dataset: Dataset) -> pd.DataFrame:
        """Causal phase estimates (%), NaN during each trial's start-up."""
        return pd.DataFrame({"phase_pct": self.phase_map_(self._raw(dataset))})

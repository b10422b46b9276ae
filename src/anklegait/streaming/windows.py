"""Causal IMU history windows: what the network sees at each sample, in a whole frame at once.

:class:`WindowSpec` says which taps of which shank signals (and, optionally, the causal mean
of the shank angle) form one input; :func:`window_inputs` builds every row's window by one
fancy-index gather over the whole dataset (no per-sample Python), clamped at each trial's
first sample so a window never reaches into another trial or into the future: the same
values the streaming runtime's ring buffer holds at that sample. :func:`trial_order` is the
row order (trial, then time) that every causal pass over a frame walks.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from anklegait.data.dataset import TRIAL_KEY
from anklegait.data.schema import IMU_COLUMNS
from anklegait.errors import ParameterError

F32 = NDArray[np.float32]
I64 = NDArray[np.int64]


@dataclass(frozen=True)
class WindowSpec:
    """A causal history window: ``history_s`` back from now, one tap every ``step_s``.

    ``history_s = 0`` is an instantaneous input (one tap). ``signals`` names the IMU columns
    used: the window's own default is all six (the paper's input); the networks choose theirs
    through ``NetConfig.signals`` (ours: the two sagittal signals). ``mean_tau_s > 0`` appends
    one more input after the taps: a causal exponential mean of the sagittal shank angle (deg)
    with that time constant (s), started at each trial's first sample: the wearer's mean
    shank inclination over the last strides (0: off).
    """

    history_s: float = 0.0
    step_s: float = 0.04
    signals: tuple[str, ...] = IMU_COLUMNS
    mean_tau_s: float = 0.0

    def __post_init__(self) -> None:
        if not (np.isfinite(self.history_s) and self.history_s >= 0):
            raise ParameterError(f"history_s must be >= 0, got {self.history_s}")
        if not (np.isfinite(self.step_s) and self.step_s > 0):
            raise ParameterError(f"step_s must be > 0, got {self.step_s}")
        unknown = [c for c in self.signals if c not in IMU_COLUMNS]
        if unknown or not self.signals:
            raise ParameterError(
                f"signals must be a non-empty subset of {IMU_COLUMNS}, got {unknown}"
            )
        if not (np.isfinite(self.mean_tau_s) and self.mean_tau_s >= 0):
            raise ParameterError(f"mean_tau_s must be >= 0, got {self.mean_tau_s}")

    @property
    def lags_s(self) -> NDArray[np.float64]:
        """Tap delays (s), 0 first."""
        n = round(self.history_s / self.step_s)
        return np.arange(n + 1, dtype=float) * self.step_s

    @property
    def n_inputs(self) -> int:
        """Input width: ``len(signals)`` values per tap (2 for ours, 6 for the paper's), plus
        one for the shank mean when ``mean_tau_s > 0``."""
        return len(self.signals) * len(self.lags_s) + (1 if self.mean_tau_s > 0 else 0)


def trial_order(frame: pd.DataFrame) -> tuple[I64, I64, NDArray[np.float64]]:
    """Row order sorted by trial then time, each sorted row's trial start, and its rate (Hz).

    Returns ``(order, start, rate_hz)`` where ``order`` indexes ``frame`` rows and ``start[i]``
    is the sorted position of the first sample of sorted row ``i``'s trial.
    """
    codes = frame.groupby(list(TRIAL_KEY), sort=True, observed=True).ngroup().to_numpy()
    time = frame["time_s"].to_numpy(dtype=float)
    order = np.lexsort((time, codes)).astype(np.int64)
    sc = codes[order]
    first = np.r_[True, sc[1:] != sc[:-1]]
    start = np.maximum.accumulate(np.where(first, np.arange(len(sc)), 0)).astype(np.int64)
    dt = np.diff(time[order], prepend=np.nan)
    dt[first] = np.nan
    med = pd.Series(dt).groupby(sc).transform("median").to_numpy()
    rate = np.where(np.isfinite(med) & (med > 0), 1.0 / np.where(med > 0, med, 1.0), 100.0)
    return order, start, rate


def window_inputs(frame: pd.DataFrame, spec: WindowSpec) -> F32:
    """(n_rows, n_taps * n_signals) float32 inputs in ``frame`` row order: tap-major, newest first.

    Each trial's rate sets its tap spacing in samples, so 100 and 120 Hz trials see the
    same history in seconds. Taps before a trial's first sample repeat that sample.
    """
    signals = frame[list(spec.signals)].to_numpy(dtype=np.float32)
    order, start, rate = trial_order(frame)
    lags = np.rint(spec.lags_s[None, :] * rate[:, None]).astype(np.int64)
    pos = np.arange(len(order), dtype=np.int64)[:, None]
    src = np.maximum(pos - lags, start[:, None])
    gathered = signals[order][src]  # (n, taps, 6)
    out = np.empty_like(gathered)
    out[order] = gathered
    flat = out.reshape(len(frame), -1)
    if spec.mean_tau_s <= 0:
        return flat
    shank = frame[SHANK_MEAN_SIGNAL].to_numpy(dtype=np.float64)[order]
    mean = np.empty(len(frame), dtype=np.float32)
    mean[order] = causal_mean(shank, start, rate, spec.mean_tau_s)
    return np.concatenate([flat, mean[:, None]], axis=1)


#: The signal whose causal mean ``WindowSpec.mean_tau_s`` appends.
SHANK_MEAN_SIGNAL = "shank_angle_sagittal_deg"


def causal_mean(
    x: NDArray[np.float64], start: I64, rate_hz: NDArray[np.float64], tau_s: float
) -> NDArray[np.float64]:
    """Exponential mean ``m[i] = m[i-1] + a (x[i] - m[i-1])``, ``a = 1 - exp(-1 / (rate tau))``,
    of trial-sorted samples; ``m`` restarts at each trial's first sample (``start``)."""
    from scipy.signal import lfilter

    out = np.empty_like(x)
    firsts = np.flatnonzero(start == np.arange(len(x)))
    for a, b in zip(firsts, [*firsts[1:], len(x)], strict=True):
        k = float(np.exp(-1.0 / (rate_hz[a] * tau_s)))
        seg = x[a:b]
        out[a:b], _ = lfilter([1.0 - k], [1.0, -k], seg, zi=[k * seg[0]])
    return out

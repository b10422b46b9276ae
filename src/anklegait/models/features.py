"""Network inputs and targets: causal IMU history windows, target encodings, normalisation.

Everything here is vectorised: a window is built by one fancy-index gather over the whole
dataset (no per-sample Python), clamped at each trial's first sample so a window never
reaches into another trial or into the future.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from anklegait.data.dataset import TRIAL_KEY
from anklegait.data.schema import IMU_COLUMNS, LABEL_COLUMNS, DataFormatError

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
            raise ValueError(f"history_s must be >= 0, got {self.history_s}")
        if not (np.isfinite(self.step_s) and self.step_s > 0):
            raise ValueError(f"step_s must be > 0, got {self.step_s}")
        unknown = [c for c in self.signals if c not in IMU_COLUMNS]
        if unknown or not self.signals:
            raise ValueError(f"signals must be a non-empty subset of {IMU_COLUMNS}, got {unknown}")
        if not (np.isfinite(self.mean_tau_s) and self.mean_tau_s >= 0):
            raise ValueError(f"mean_tau_s must be >= 0, got {self.mean_tau_s}")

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


def check_frame(frame: pd.DataFrame, where: str = "data", labels: bool = True) -> None:
    """Clear errors for what the networks cannot use: missing columns, NaN/inf inputs, no rows."""
    need = [*TRIAL_KEY, "time_s", *IMU_COLUMNS, *(LABEL_COLUMNS if labels else ())]
    missing = [c for c in need if c not in frame.columns]
    if missing:
        raise DataFormatError(f"{where}: missing column(s) {', '.join(missing)}")
    if len(frame) == 0:
        raise DataFormatError(f"{where}: no samples (empty split or empty dataset)")
    for col in ["time_s", *IMU_COLUMNS]:
        values = pd.to_numeric(frame[col], errors="coerce").to_numpy(dtype=float)
        bad = ~np.isfinite(values)
        if bad.any():
            raise DataFormatError(
                f"{where}: column '{col}' has {int(bad.sum())} NaN/infinite or non-numeric "
                f"value(s), first at row {int(np.flatnonzero(bad)[0])}"
            )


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


def phase_rate_pct_s(frame: pd.DataFrame) -> NDArray[np.float64]:
    """Phase rate (%/s) from the phase labels, per row (NaN where it cannot be computed).

    Backward difference of the phase, wrapped to [0, 100), over the time step; a stride's
    first sample takes the next sample's value.
    """
    order, start, _ = trial_order(frame)
    p = frame["phase_pct"].to_numpy(dtype=float)[order]
    t = frame["time_s"].to_numpy(dtype=float)[order]
    n = len(order)
    prev = np.maximum(np.arange(n) - 1, start)
    nxt = np.minimum(np.arange(n) + 1, n - 1)
    with np.errstate(invalid="ignore", divide="ignore"):
        back, fwd = _differences(p, t, start, prev, nxt)
    rate = np.where(np.isfinite(back), back, fwd)
    rate = np.where((rate > 0) & (rate < 1000), rate, np.nan)
    out = np.empty(n)
    out[order] = rate
    return out


def _differences(
    p: NDArray[np.float64], t: NDArray[np.float64], start: I64, prev: I64, nxt: I64
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    n = np.arange(len(p))
    back = np.mod(p - p[prev], 100.0) / np.where(prev < n, t - t[prev], np.nan)
    same = (nxt > n) & (start[nxt] == start)
    fwd = np.mod(p[nxt] - p, 100.0) / np.where(same, t[nxt] - t, np.nan)
    return back, fwd


@dataclass(frozen=True)
class Normalizer:
    """Per-column affine scaling ``(x - mean) / scale``; stored in a model folder."""

    mean: tuple[float, ...]
    scale: tuple[float, ...]

    @staticmethod
    def fit(values: NDArray[np.floating], identity: bool = False) -> Normalizer:
        """Mean and standard deviation of each column (ignoring NaN); ``identity`` keeps units."""
        n = values.shape[1]
        if identity:
            return Normalizer((0.0,) * n, (1.0,) * n)
        mean = np.nanmean(values, axis=0)
        std = np.nanstd(values, axis=0)
        std = np.where(np.isfinite(std) & (std > 1e-8), std, 1.0)
        return Normalizer(tuple(float(m) for m in mean), tuple(float(s) for s in std))

    def apply(self, values: NDArray[np.floating]) -> F32:
        """Normalised float32 values."""
        m = np.asarray(self.mean, dtype=np.float32)
        s = np.asarray(self.scale, dtype=np.float32)
        return ((values - m) / s).astype(np.float32)

    def invert(self, values: NDArray[np.floating]) -> NDArray[np.float64]:
        """Physical units again."""
        return np.asarray(values, dtype=float) * np.asarray(self.scale) + np.asarray(self.mean)

    def to_dict(self) -> dict[str, list[float]]:
        """JSON form."""
        return {"mean": list(self.mean), "scale": list(self.scale)}

    @staticmethod
    def from_dict(d: dict[str, list[float]]) -> Normalizer:
        """Inverse of :meth:`to_dict`."""
        return Normalizer(tuple(float(x) for x in d["mean"]), tuple(float(x) for x in d["scale"]))

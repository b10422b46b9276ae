"""Network inputs and targets: input checks, target encodings, normalisation.

Everything here is vectorised. The causal IMU history windows themselves (``WindowSpec``,
``window_inputs``, ``trial_order``) are :mod:`anklegait.streaming.windows`, below
``models``, since the runtime builds the same windows.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from anklegait.data.dataset import TRIAL_KEY
from anklegait.data.schema import IMU_COLUMNS, LABEL_COLUMNS, DataFormatError
from anklegait.streaming.windows import trial_order

F32 = NDArray[np.float32]
I64 = NDArray[np.int64]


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

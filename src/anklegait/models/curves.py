"""Population mean ankle curves on a phase x speed grid: the binning and the read that the
oracle (``models.oracle``) and the runtime's normative table (``runtime.normative``) share.

Numpy only (no pandas, no torch), so the runtime can import it.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


def phase_bin_means(
    phase_pct: FloatArray, values: FloatArray, n_bins: int
) -> tuple[FloatArray, FloatArray]:
    """Bin centres (%) and the mean of ``values`` per phase bin; empty bins are filled by
    periodic interpolation from the others."""
    edges = np.linspace(0.0, 100.0, n_bins + 1)
    centres = (edges[:-1] + edges[1:]) / 2.0
    which = np.clip(np.digitize(phase_pct, edges) - 1, 0, n_bins - 1)
    sums = np.bincount(which, weights=values, minlength=n_bins)
    counts = np.bincount(which, minlength=n_bins)
    means = np.divide(sums, counts, out=np.full(n_bins, np.nan), where=counts > 0)
    filled = counts > 0
    if filled.any() and not filled.all():
        means[~filled] = np.interp(centres[~filled], centres[filled], means[filled], period=100.0)
    return centres, means


def read_curves(
    centres_pct: FloatArray,
    levels_mps: FloatArray,
    curves: FloatArray,
    phase_pct: FloatArray,
    speed_mps: FloatArray,
) -> FloatArray:
    """``curves`` (levels, bins) read at finite ``phase_pct`` (in [0, 100)) and ``speed_mps``:
    periodic linear interpolation between the bin centres at each speed level, then linear
    between the two neighbouring levels (clamped to the first and last level)."""
    per_level = np.vstack(
        [np.interp(phase_pct, centres_pct, c, period=100.0) for c in curves]
    )  # (levels, n)
    if levels_mps.size == 1:
        return per_level[0]
    v = np.clip(speed_mps, levels_mps[0], levels_mps[-1])
    hi = np.clip(np.searchsorted(levels_mps, v, side="right"), 1, levels_mps.size - 1)
    lo = hi - 1
    w = (v - levels_mps[lo]) / (levels_mps[hi] - levels_mps[lo])
    cols = np.arange(np.size(phase_pct))
    return (1 - w) * per_level[lo, cols] + w * per_level[hi, cols]

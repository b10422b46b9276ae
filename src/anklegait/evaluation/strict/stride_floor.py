"""The stride-to-stride floor of a personalised ankle estimate.

A wearer's strides at one speed are not copies of each other: around their own mean curve
the ankle angle and velocity scatter from stride to stride. :func:`stride_floor` measures
that scatter on the scored rows themselves, per trial and side with at least
``min_strides`` complete strides among them, from the mean curve of those strides in
``n_phase_bins`` bins of the TRUE phase (read back by periodic interpolation, as
:class:`~anklegait.models.oracle.OracleEstimator` reads its curves):

- ``"in_sample"``: every stride against the mean of all of them, itself included; its RMSE
  is below the scatter sigma around the wearer's true curve (by ``sqrt((n-1)/n)`` for n
  strides);
- ``"leave_one_out"``: every stride against the mean of the *other* strides, a predictor
  that knows the true phase and the wearer's own curve and nothing of the current stride;
  its RMSE is above sigma (by ``sqrt(n/(n-1))``).

The two bracket what the best estimator that does not see the current stride reaches. One
that sees the shank of the current stride can go below, a mean-curve one cannot.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from anklegait.errors import ParameterError
from anklegait.models.oracle import TARGETS, phase_bin_means

#: Fewest complete strides per trial and side for a floor: with fewer, a stride's own mean
#: curve is mostly the stride itself and the floor would read close to zero.
MIN_STRIDES = 3
MODES: tuple[str, ...] = ("in_sample", "leave_one_out")


def stride_floor(
    frame: pd.DataFrame,
    mask: NDArray[np.bool_],
    mode: str = "leave_one_out",
    min_strides: int = MIN_STRIDES,
    n_phase_bins: int = 50,
) -> tuple[pd.DataFrame, NDArray[np.bool_]]:
    """The own-mean-curve predictions of the ankle angle (deg) and velocity (deg/s) on the
    ``mask`` rows of ``frame`` (labels: ``phase_pct``, ``stride_index``, ``stride_valid``),
    and the rows they cover (trial sides with ``>= min_strides`` strides; NaN elsewhere)."""
    if min_strides < 2:
        raise ParameterError(f"min_strides must be >= 2, got {min_strides}")
    if mode not in MODES:
        raise ParameterError(f"mode must be one of {MODES}, got {mode!r}")
    frame = frame.reset_index(drop=True)
    out = pd.DataFrame({t: np.full(len(frame), np.nan) for t in TARGETS})
    covered = np.zeros(len(frame), bool)
    phase = frame["phase_pct"].to_numpy(float)
    use = np.asarray(mask, bool) & frame["stride_valid"].to_numpy(bool) & np.isfinite(phase)
    keys = ["subject", "trial", "side"]
    for _, group in frame.loc[use].groupby(keys, observed=True, sort=False):
        if group["stride_index"].nunique() < min_strides:
            continue
        rows = group.index.to_numpy()
        stride = group["stride_index"].to_numpy()
        for t in TARGETS:
            values = group[t].to_numpy(float)
            if mode == "in_sample":
                out.loc[rows, t] = _read_mean(phase[rows], values, phase[rows], n_phase_bins)
                continue
            for s in np.unique(stride):
                own = stride == s
                out.loc[rows[own], t] = _read_mean(
                    phase[rows[~own]], values[~own], phase[rows[own]], n_phase_bins
                )
        covered[rows] = True
    return out, covered


def _read_mean(
    phase_pct: NDArray[np.float64],
    values: NDArray[np.float64],
    at_pct: NDArray[np.float64],
    n_bins: int,
) -> NDArray[np.float64]:
    """The phase-binned mean curve of ``values``, read at the phases ``at_pct``."""
    centres, means = phase_bin_means(phase_pct, values, n_bins)
    return np.interp(at_pct, centres, means, period=100.0)

"""How far a known per-person offset would take a population ankle estimate.

The population ankle error of unseen people is mostly a per-person offset (issue 11).
:func:`offset_removed` takes each subject's own mean ankle-angle and ankle-velocity error,
over the rows that are scored, out of an estimate. Because it reads the scored rows'
labels, it is a bound and not an estimator: what a perfect reading of the wearer's offset
(from the shank, a clinic measurement or anything else) could reach, and no better. What is
left is how the person's curve differs in shape and timing from the estimate's.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from numpy.typing import NDArray

#: The outputs the bound corrects (deg, deg/s); phase and speed are not part of it.
ANKLE_OUTPUTS: tuple[str, ...] = ("ankle_angle_deg", "ankle_velocity_dps")


def offset_removed(
    frame: pd.DataFrame, pred: pd.DataFrame, mask: NDArray[np.bool_]
) -> pd.DataFrame:
    """``pred``'s ankle columns less each subject's mean error over the scored rows.

    Scored rows are those ``compute_metrics`` scores inside ``mask``: ``stride_valid`` and
    both ankle outputs finite in ``frame`` (the labels) and ``pred``. A subject without a
    scored row keeps its estimate. Row order and index follow ``pred``.
    """
    frame = frame.reset_index(drop=True)
    out = pred[list(ANKLE_OUTPUTS)].reset_index(drop=True).astype(float)
    keep = np.asarray(mask, bool).copy()
    if "stride_valid" in frame:
        keep &= frame["stride_valid"].to_numpy(bool)
    for col in ANKLE_OUTPUTS:
        keep &= np.isfinite(frame[col].to_numpy(float)) & np.isfinite(out[col].to_numpy())
    subject = frame["subject"].astype(str)
    for col in ANKLE_OUTPUTS:
        err = (out[col] - frame[col].astype(float)).where(keep)
        out[col] = out[col] - err.groupby(subject).transform("mean").fillna(0.0)
    out.index = pred.index
    return out

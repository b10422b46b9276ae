"""Stride-to-stride floor: analytic cases (identical strides, strides offset by constants)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from anklegait.evaluation.strict.stride_floor import stride_floor

N_PER_STRIDE = 200


def _strides(offsets_deg: list[float], side: str = "right", trial: str = "t") -> pd.DataFrame:
    """One stride per offset: ankle = 10 sin(phase) + offset, velocity = 5 cos(phase)."""
    parts = []
    for k, c in enumerate(offsets_deg):
        phase = (np.arange(N_PER_STRIDE) + 0.5) * 100.0 / N_PER_STRIDE  # centred in bins
        w = 2 * np.pi * phase / 100
        parts.append(
            pd.DataFrame(
                {
                    "subject": "s1",
                    "trial": trial,
                    "side": side,
                    "phase_pct": phase,
                    "stride_index": k,
                    "stride_valid": True,
                    "ankle_angle_deg": 10 * np.sin(w) + c,
                    "ankle_velocity_dps": 5 * np.cos(w),
                }
            )
        )
    return pd.concat(parts, ignore_index=True)


def _rmse(pred: pd.DataFrame, frame: pd.DataFrame, col: str, rows: np.ndarray) -> float:
    return float(np.sqrt(np.mean((pred[col].to_numpy()[rows] - frame[col].to_numpy()[rows]) ** 2)))


@pytest.mark.parametrize("mode", ["in_sample", "leave_one_out"])
def test_identical_strides_have_no_floor(mode: str) -> None:
    frame = _strides([0.0, 0.0, 0.0, 0.0])
    pred, covered = stride_floor(frame, np.ones(len(frame), bool), mode)
    assert covered.all()
    for col in ("ankle_angle_deg", "ankle_velocity_dps"):
        # binning a smooth curve costs a little; far below the offsets' scale below
        assert _rmse(pred, frame, col, covered) < 0.05


def test_offset_strides_bracket_their_scatter() -> None:
    """Strides offset by constants c_k: in-sample RMSE = std(c) (ddof 0), leave-one-out =
    std(c) * n / (n - 1) (each stride against the mean of the others)."""
    offsets = [-3.0, -1.0, 1.0, 3.0]
    frame = _strides(offsets)
    rows = np.ones(len(frame), bool)
    sigma = float(np.std(offsets))
    inside, _ = stride_floor(frame, rows, "in_sample")
    loo, _ = stride_floor(frame, rows, "leave_one_out")
    n = len(offsets)
    assert _rmse(inside, frame, "ankle_angle_deg", rows) == pytest.approx(sigma, rel=1e-3)
    assert _rmse(loo, frame, "ankle_angle_deg", rows) == pytest.approx(
        sigma * n / (n - 1), rel=1e-3
    )


def test_too_few_strides_and_masked_rows_are_not_covered() -> None:
    few = _strides([0.0, 1.0], side="left")
    many = _strides([0.0, 1.0, 2.0], side="right")
    frame = pd.concat([few, many], ignore_index=True)
    mask = np.ones(len(frame), bool)
    mask[len(few) : len(few) + N_PER_STRIDE] = False  # one of the three right strides
    pred, covered = stride_floor(frame, mask)
    assert not covered.any()  # left: 2 strides; right: 2 left after the mask
    assert pred.isna().all().all()
    pred, covered = stride_floor(frame, mask, min_strides=2)
    assert covered.sum() == 2 * N_PER_STRIDE + 2 * N_PER_STRIDE
    assert not covered[len(few) : len(few) + N_PER_STRIDE].any()


def test_bad_arguments_are_rejected() -> None:
    frame = _strides([0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="mode"):
        stride_floor(frame, np.ones(len(frame), bool), "median")
    with pytest.raises(ValueError, match="min_strides"):
        stride_floor(frame, np.ones(len(frame), bool), min_strides=1)

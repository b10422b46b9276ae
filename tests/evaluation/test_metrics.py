"""Metrics on hand-made cases: circular phase, exclusions, missing outputs, shares, pooling."""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest

from anklegait._phase import wrap_phase_error_pct
from anklegait.evaluation.metrics import (
    compute_metrics,
    merge_fold_metrics,
    pool_fold_metrics,
    pool_metrics,
)


def _truth(n: int = 4, **cols: list[float]) -> pd.DataFrame:
    base = {
        "phase_pct": [10.0] * n,
        "speed_mps": [1.0] * n,
        "ankle_angle_deg": [20.0] * n,
        "ankle_velocity_dps": [100.0] * n,
        "stride_valid": [True] * n,
        "task": ["walk"] * n,
    }
    base.update(cols)
    return pd.DataFrame(base)


def test_phase_error_wraps_on_the_circle() -> None:
    truth = _truth(2, phase_pct=[99.0, 1.0])
    pred = pd.DataFrame({"phase_pct": [1.0, 99.0]})
    m = compute_metrics(truth, pred)
    assert m["rmse"]["phase_pct"] == pytest.approx(2.0)
    assert m["mae"]["phase_pct"] == pytest.approx(2.0)
    assert m["bias"]["phase_pct"] == pytest.approx(0.0)
    assert wrap_phase_error_pct(np.array([50.0, -50.0, 149.0]))[0] == -50.0
    assert wrap_phase_error_pct(np.array([149.0]))[0] == pytest.approx(49.0)


def test_missing_outputs_are_absent_not_zero() -> None:
    m = compute_metrics(_truth(), pd.DataFrame({"speed_mps": [1.1, 0.9, 1.0, 1.0]}))
    assert m["outputs"] == ["speed_mps"]
    assert set(m["rmse"]) == {"speed_mps"} and set(m["mae"]) == {"speed_mps"}
    assert set(m["relative_error"]) == {"speed_mps"}
    assert m["rmse"]["speed_mps"] == pytest.approx(math.sqrt(0.02 / 4))


def test_excluded_rows_are_counted_by_reason() -> None:
    truth = _truth(5, stride_valid=[True, False, True, True, True])
    truth.loc[2, "speed_mps"] = np.nan
    pred = pd.DataFrame({"speed_mps": [2.0, 100.0, 100.0, np.nan, 1.0]})
    m = compute_metrics(truth, pred)
    assert m["n_samples"] == 2 and m["n_excluded"] == 3
    assert m["excluded"] == {"stride_invalid": 1, "truth_nan": 1, "prediction_nan": 1}
    assert m["coverage"] == pytest.approx(2 / 3)
    assert m["rmse"]["speed_mps"] == pytest.approx(math.sqrt(0.5))
    masked = compute_metrics(truth, pred, mask=np.array([False, False, False, True, True]))
    assert masked["n_samples"] == 1 and masked["n_excluded"] == 1


def test_relative_error_shares_follow_the_definitions() -> None:
    truth = _truth(
        4,
        phase_pct=[0.0, 0.0, 0.0, 0.0],
        speed_mps=[1.0, 1.0, 3.0, 4.0],
        ankle_angle_deg=[-20.0, 10.0, 5.0, 30.0],
    )
    pred = pd.DataFrame(
        {
            "phase_pct": [96.0, 4.0, 8.0, 20.0],  # |err| 4, 4, 8, 20 pp
            "speed_mps": [1.05, 1.2, 3.9, 4.0],  # rel 5 %, 20 %, 30 %, 0 %
            "ankle_angle_deg": [-18.0, 13.0, 5.5, 36.0],  # rel 10 %, 30 %, 10 %, 20 %
        }
    )
    rel = compute_metrics(truth, pred)["relative_error"]
    assert rel["phase_pct"]["within_5"] == 0.5 and rel["phase_pct"]["within_10"] == 0.75
    sp = rel["speed_mps"]
    assert sp["0-2"]["within_10"] == 0.5 and sp["0-2"]["within_25"] == 1.0
    assert sp["2-5"]["within_10"] == 0.5 and sp["2-5"]["within_25"] == 0.5
    assert sp["all"]["n_samples"] == 4 and sp["all"]["within_25"] == 0.75
    ang = rel["ankle_angle_deg"]
    assert ang["all"]["within_10"] == 0.5 and ang["all"]["within_25"] == 0.75
    assert ang["abs_gt_15"]["n_samples"] == 2 and ang["abs_gt_15"]["within_10"] == 0.5
    assert ang["abs_gt_15"]["within_25"] == 1.0


def test_speed_bands_tasks_and_json() -> None:
    truth = _truth(4, speed_mps=[1.0, 1.5, 3.0, 2.0], task=["walk", "walk", "run", "run"])
    pred = pd.DataFrame({"speed_mps": [1.0, 1.5, 4.0, 2.0], "phase_pct": [10.0] * 4})
    m = compute_metrics(truth, pred)
    assert m["by_speed_band"]["0-2"]["n_samples"] == 2
    assert m["by_speed_band"]["0-2"]["rmse"]["speed_mps"] == 0.0
    assert m["by_speed_band"]["2-5"]["rmse"]["speed_mps"] == pytest.approx(math.sqrt(0.5))
    assert m["by_task"]["run"]["mae"]["speed_mps"] == pytest.approx(0.5)
    json.dumps(m, allow_nan=False)
    empty = compute_metrics(truth, pred, mask=np.zeros(4, bool))
    assert empty["n_samples"] == 0 and empty["rmse"]["speed_mps"] is None
    json.dumps(empty, allow_nan=False)


def test_length_mismatch_is_a_clear_error() -> None:
    with pytest.raises(ValueError, match="row order"):
        compute_metrics(_truth(3), pd.DataFrame({"speed_mps": [1.0]}))


def _random_pair(seed: int, n: int) -> tuple[pd.DataFrame, pd.DataFrame]:
    rng = np.random.default_rng(seed)
    truth = _truth(
        n,
        phase_pct=list(rng.uniform(0, 100, n)),
        speed_mps=list(rng.uniform(0.5, 5, n)),
        ankle_angle_deg=list(rng.normal(0, 15, n)),
        ankle_velocity_dps=list(rng.normal(0, 100, n)),
        task=list(rng.choice(["walk", "run"], n)),
    )
    pred = truth[["phase_pct", "speed_mps", "ankle_angle_deg", "ankle_velocity_dps"]].copy()
    pred += rng.normal(0, [3.0, 0.3, 4.0, 40.0], size=(n, 4))
    pred["phase_pct"] %= 100.0
    return truth, pred


def test_fold_pooling_equals_pooling_the_samples() -> None:
    pairs = [_random_pair(s, n) for s, n in [(0, 50), (1, 80), (2, 31)]]
    folds = [compute_metrics(t, p) for t, p in pairs]
    direct = pool_metrics(pairs)
    pooled = pool_fold_metrics(folds)
    assert pooled["n_samples"] == direct["n_samples"] == 161
    for key in ("rmse", "mae", "bias"):
        for name in direct["outputs"]:
            assert pooled[key][name] == pytest.approx(direct[key][name])
    assert pooled["relative_error"]["speed_mps"]["2-5"]["within_25"] == pytest.approx(
        direct["relative_error"]["speed_mps"]["2-5"]["within_25"]
    )
    assert pooled["by_task"]["run"]["rmse"]["phase_pct"] == pytest.approx(
        direct["by_task"]["run"]["rmse"]["phase_pct"]
    )
    merged = merge_fold_metrics(folds)
    rmses = [f["rmse"]["speed_mps"] for f in folds]
    assert merged["fold_mean"]["rmse"]["speed_mps"] == pytest.approx(np.mean(rmses))
    assert merged["fold_sd"]["rmse"]["speed_mps"] == pytest.approx(np.std(rmses, ddof=1))
    json.dumps(merged, allow_nan=False)

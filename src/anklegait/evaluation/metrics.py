"""Error metrics of gait estimates, with a stable JSON layout (see ``docs/metrics.md``).

Phase errors are taken on the circle (0 % and 100 % are the same instant); the paper's
relative-error shares are computed with the definitions documented in ``docs/metrics.md``.
Every block carries its sample count so that fold results can be pooled exactly.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from anklegait._phase import wrap_phase_error_pct
from anklegait.data.schema import LABEL_COLUMNS, TASKS
from anklegait.errors import ParameterError

#: Outputs in their canonical order.
OUTPUTS: tuple[str, ...] = LABEL_COLUMNS

#: Display units of each output.
UNITS: dict[str, str] = {
    "phase_pct": "%",
    "speed_mps": "m/s",
    "ankle_angle_deg": "deg",
    "ankle_velocity_dps": "deg/s",
}

#: Speed bands (m/s) of the true speed, half-open ``[lo, hi)``; "2-5" takes all v >= 2.
SPEED_BANDS_MPS: dict[str, tuple[float, float]] = {"0-2": (0.0, 2.0), "2-5": (2.0, math.inf)}

#: The speed range (m/s) the estimator is specified for: the seed paper's 0.5-5 m/s. A trial
#: is inside it when the mean of its labelled speed is (the strict protocol's "in range" rows).
OPERATING_SPEED_MPS: tuple[float, float] = (0.5, 5.0)
OPERATING_RANGE_TEXT = f"{OPERATING_SPEED_MPS[0]:g}-{OPERATING_SPEED_MPS[1]:g} m/s"

#: Relative-error thresholds (fractions) for speed and angle; phase uses percentage points.
PHASE_THRESHOLDS_PCT: tuple[int, ...] = (5, 10)
RELATIVE_THRESHOLDS: tuple[int, ...] = (10, 25)

#: |alpha| above this (deg) forms the paper's "big angle" group.
BIG_ANGLE_DEG = 15.0

_BLOCK_KEYS: tuple[str, ...] = ("mse", "rmse", "mae", "bias")


def output_error(name: str, truth: np.ndarray, pred: np.ndarray) -> np.ndarray:
    """Signed error ``pred - truth`` of one output; on the circle for ``phase_pct``."""
    diff = np.asarray(pred, dtype=float) - np.asarray(truth, dtype=float)
    return wrap_phase_error_pct(diff) if name == "phase_pct" else diff


def _finite_or_none(value: float) -> float | None:
    return float(value) if np.isfinite(value) else None


def _block(errors: Mapping[str, np.ndarray], rows: np.ndarray) -> dict[str, Any]:
    """``n_samples`` plus mse/rmse/mae/bias per output over the selected ``rows``."""
    n = int(rows.sum())
    block: dict[str, Any] = {"n_samples": n, **{k: {} for k in _BLOCK_KEYS}}
    for name, err in errors.items():
        e = err[rows]
        mse = float(np.mean(e**2)) if n else math.nan
        block["mse"][name] = _finite_or_none(mse)
        block["rmse"][name] = _finite_or_none(math.sqrt(mse))
        block["mae"][name] = _finite_or_none(float(np.mean(np.abs(e))) if n else math.nan)
        block["bias"][name] = _finite_or_none(float(np.mean(e)) if n else math.nan)
    return block


def _shares(rel: np.ndarray, rows: np.ndarray, thresholds: Sequence[int], scale: float) -> dict:
    """Share of ``rows`` with ``rel <= t / scale`` for each threshold ``t``."""
    n = int(rows.sum())
    out: dict[str, Any] = {"n_samples": n}
    for t in thresholds:
        out[f"within_{t}"] = float(np.mean(rel[rows] <= t / scale)) if n else None
    return out


def _ratio(abs_error: np.ndarray, abs_truth: np.ndarray) -> np.ndarray:
    """``abs_error / abs_truth``; 0 where both are 0, inf where only the truth is 0."""
    with np.errstate(divide="ignore", invalid="ignore"):
        r = abs_error / abs_truth
    return np.where((abs_truth == 0) & (abs_error == 0), 0.0, np.where(abs_truth == 0, np.inf, r))


def _relative_errors(
    truth: pd.DataFrame, errors: Mapping[str, np.ndarray], keep: np.ndarray
) -> dict[str, Any]:
    """The paper's relative-error shares (definitions in ``docs/metrics.md``)."""
    rel: dict[str, Any] = {}
    if "phase_pct" in errors:
        abs_pp = np.abs(errors["phase_pct"])
        rel["phase_pct"] = _shares(abs_pp, keep, PHASE_THRESHOLDS_PCT, 1.0)
    if "speed_mps" in errors:
        v = truth["speed_mps"].to_numpy(dtype=float)
        ok = keep & (v > 0)
        r = _ratio(np.abs(errors["speed_mps"]), np.abs(v))
        groups = {b: ok & (v >= lo) & (v < hi) for b, (lo, hi) in SPEED_BANDS_MPS.items()}
        groups["all"] = ok
        rel["speed_mps"] = {g: _shares(r, m, RELATIVE_THRESHOLDS, 100.0) for g, m in groups.items()}
    if "ankle_angle_deg" in errors:
        a = np.abs(truth["ankle_angle_deg"].to_numpy(dtype=float))
        r = _ratio(np.abs(errors["ankle_angle_deg"]), a)
        groups = {"all": keep, "abs_gt_15": keep & (a > BIG_ANGLE_DEG)}
        rel["ankle_angle_deg"] = {
            g: _shares(r, m, RELATIVE_THRESHOLDS, 100.0) for g, m in groups.items()
        }
    return rel


def _check_inputs(truth: pd.DataFrame, pred: pd.DataFrame, mask: np.ndarray | None) -> None:
    if len(truth) != len(pred):
        raise ParameterError(
            f"metrics: truth has {len(truth)} rows but prediction has {len(pred)} "
            "(predictions must keep the dataset's row order)"
        )
    if mask is not None and len(mask) != len(truth):
        raise ParameterError(f"metrics: mask has {len(mask)} entries for {len(truth)} rows")
    missing = [c for c in pred.columns if c in OUTPUTS and c not in truth.columns]
    if missing:
        raise ParameterError(f"metrics: truth lacks label column(s) {', '.join(missing)}")


def evaluated_outputs(pred: pd.DataFrame) -> list[str]:
    """The label columns present in ``pred``, in canonical order."""
    return [c for c in OUTPUTS if c in pred.columns]


def compute_metrics(
    truth: pd.DataFrame, pred: pd.DataFrame, mask: np.ndarray | None = None
) -> dict[str, Any]:
    """Metrics of ``pred`` against ``truth`` (same row order); JSON-serialisable.

    Rows are evaluated when ``mask`` (if given) is true, ``stride_valid`` is true and the
    truth and prediction of every evaluated output are finite; the other rows inside
    ``mask`` are counted in ``n_excluded`` (and by reason in ``excluded``). Outputs missing
    from ``pred`` are missing from the result. Undefined values (empty groups) are None.
    """
    _check_inputs(truth, pred, mask)
    outputs = evaluated_outputs(pred)
    selected = np.ones(len(truth), bool) if mask is None else np.asarray(mask, dtype=bool)
    valid = (
        truth["stride_valid"].to_numpy(dtype=bool)
        if "stride_valid" in truth.columns
        else np.ones(len(truth), bool)
    )
    truth_ok = np.ones(len(truth), bool)
    pred_ok = np.ones(len(truth), bool)
    for name in outputs:
        truth_ok &= np.isfinite(truth[name].to_numpy(dtype=float))
        pred_ok &= np.isfinite(pred[name].to_numpy(dtype=float))
    keep = selected & valid & truth_ok & pred_ok
    errors = {
        name: output_error(name, truth[name].to_numpy(float), pred[name].to_numpy(float))
        for name in outputs
    }
    result: dict[str, Any] = _block(errors, keep)
    result["n_excluded"] = int(selected.sum() - keep.sum())
    result["excluded"] = {
        "stride_invalid": int((selected & ~valid).sum()),
        "truth_nan": int((selected & valid & ~truth_ok).sum()),
        "prediction_nan": int((selected & valid & truth_ok & ~pred_ok).sum()),
    }
    result["coverage"] = _coverage(result)
    result["outputs"] = outputs
    result["relative_error"] = _relative_errors(truth, errors, keep)
    speed = truth["speed_mps"].to_numpy(dtype=float) if "speed_mps" in truth else None
    result["by_speed_band"] = (
        {
            band: _block(errors, keep & (speed >= lo) & (speed < hi))
            for band, (lo, hi) in SPEED_BANDS_MPS.items()
        }
        if speed is not None
        else {}
    )
    if "task" in truth.columns:
        task = truth["task"].astype(str).to_numpy()
        result["by_task"] = {t: _block(errors, keep & (task == t)) for t in TASKS}
    else:
        result["by_task"] = {}
    return _ordered(result)


def _coverage(result: Mapping[str, Any]) -> float | None:
    """Share of the labelled samples (valid stride, finite truth) that got an estimate."""
    labelled = int(result["n_samples"]) + int(result["excluded"]["prediction_nan"])
    return int(result["n_samples"]) / labelled if labelled else None


def _ordered(result: dict[str, Any]) -> dict[str, Any]:
    order = ["n_samples", "n_excluded", "excluded", "coverage", "outputs", *_BLOCK_KEYS]
    rest = ["relative_error", "by_speed_band", "by_task"]
    return {k: result[k] for k in [*order, *rest]}


def pool_metrics(
    pairs: Iterable[tuple[pd.DataFrame, pd.DataFrame]],
) -> dict[str, Any]:
    """Metrics pooled over all samples of several ``(truth, pred)`` pairs (e.g. subjects)."""
    pairs = list(pairs)
    if not pairs:
        raise ParameterError("pool_metrics: no (truth, prediction) pairs")
    truth = pd.concat([t for t, _ in pairs], ignore_index=True)
    pred = pd.concat([p for _, p in pairs], ignore_index=True)
    return compute_metrics(truth, pred)


# --- merging fold results ---------------------------------------------------------------


def _weighted(values: Sequence[float | None], weights: Sequence[int]) -> float | None:
    pairs = [(v, w) for v, w in zip(values, weights, strict=True) if v is not None and w > 0]
    total = sum(w for _, w in pairs)
    return sum(v * w for v, w in pairs) / total if total else None


def _pool_block(blocks: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """Pool blocks exactly: n-weighted mse/mae/bias, rmse from the pooled mse."""
    weights = [int(b["n_samples"]) for b in blocks]
    names = [n for n in OUTPUTS if all(n in b["mse"] for b in blocks)]
    out: dict[str, Any] = {"n_samples": sum(weights), **{k: {} for k in _BLOCK_KEYS}}
    for name in names:
        for key in ("mse", "mae", "bias"):
            out[key][name] = _weighted([b[key][name] for b in blocks], weights)
        mse = out["mse"][name]
        out["rmse"][name] = math.sqrt(mse) if mse is not None else None
    return out


def _pool_shares(groups: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    weights = [int(g["n_samples"]) for g in groups]
    keys = [k for k in groups[0] if k.startswith("within_")]
    return {
        "n_samples": sum(weights),
        **{k: _weighted([g[k] for g in groups], weights) for k in keys},
    }


def _pool_relative(folds: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    rel: dict[str, Any] = {}
    rels = [f["relative_error"] for f in folds]
    for name in OUTPUTS:
        if not all(name in r for r in rels):
            continue
        if "n_samples" in rels[0][name]:
            rel[name] = _pool_shares([r[name] for r in rels])
        else:
            rel[name] = {g: _pool_shares([r[name][g] for r in rels]) for g in rels[0][name]}
    return rel


def _pool_groups(folds: Sequence[Mapping[str, Any]], key: str) -> dict[str, Any]:
    groups = [f[key] for f in folds]
    common = [g for g in groups[0] if all(g in other for other in groups)]
    return {g: _pool_block([grp[g] for grp in groups]) for g in common}


def pool_fold_metrics(folds: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """Exact pooled metrics (as if over all samples) from per-fold :func:`compute_metrics`."""
    if not folds:
        raise ParameterError("pool_fold_metrics: no fold metrics")
    pooled = _pool_block(folds)
    outputs = [n for n in OUTPUTS if n in pooled["mse"]]
    pooled["n_excluded"] = sum(int(f["n_excluded"]) for f in folds)
    pooled["excluded"] = {
        k: sum(int(f.get("excluded", {}).get(k, 0)) for f in folds)
        for k in ("stride_invalid", "truth_nan", "prediction_nan")
    }
    pooled["coverage"] = _coverage(pooled)
    pooled["outputs"] = outputs
    pooled["relative_error"] = _pool_relative(folds)
    pooled["by_speed_band"] = _pool_groups(folds, "by_speed_band")
    pooled["by_task"] = _pool_groups(folds, "by_task")
    return _ordered(pooled)


def _mean_sd(values: list[float]) -> tuple[float | None, float | None]:
    if not values:
        return None, None
    arr = np.asarray(values, dtype=float)
    sd = float(arr.std(ddof=1)) if arr.size > 1 else 0.0
    return float(arr.mean()), sd


def merge_fold_metrics(folds: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """Summary of k folds: ``pooled`` (over all samples), ``fold_mean`` and ``fold_sd`` of
    rmse/mae per output (sample sd, ddof=1; 0 for one fold), ``n_folds`` and the ``folds``."""
    pooled = pool_fold_metrics(folds)
    mean: dict[str, dict[str, float | None]] = {"rmse": {}, "mae": {}}
    sd: dict[str, dict[str, float | None]] = {"rmse": {}, "mae": {}}
    for key in ("rmse", "mae"):
        for name in pooled["outputs"]:
            vals = [f[key][name] for f in folds if f[key].get(name) is not None]
            mean[key][name], sd[key][name] = _mean_sd(vals)
    return {
        "n_folds": len(folds),
        "pooled": pooled,
        "fold_mean": mean,
        "fold_sd": sd,
        "folds": [dict(f) for f in folds],
    }

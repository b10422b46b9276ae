"""Tables of the gait-recognition results: rows for the HTML report and the command line.

Every function turns metrics (:func:`anklegait.evaluation.metrics.compute_metrics` dicts, or the
merged folds of :func:`anklegait.evaluation.metrics.merge_fold_metrics`) into ``(header, rows)``;
an output an estimator does not give shows "n/a", never zero.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

from anklegait.evaluation.metrics import OUTPUTS, UNITS

if TYPE_CHECKING:
    from anklegait.evaluation.strict.repeated import OverSplits, RowOverSplits
    from anklegait.evaluation.strict.rows import StrictSummary
    from anklegait.evaluation.subject_stats import SubjectSummary

#: The seed paper's figures (§III.B RMSE/MAE, §IV.B relative-error shares in %).
PAPER_RMSE: dict[str, float] = {
    "speed_mps": 0.443,
    "phase_pct": 2.610,
    "ankle_angle_deg": 5.059,
    "ankle_velocity_dps": 53.089,
}
PAPER_MAE: dict[str, float] = {
    "speed_mps": 0.331,
    "phase_pct": 1.2387,
    "ankle_angle_deg": 3.886,
    "ankle_velocity_dps": 37.041,
}
#: (label, path into ``relative_error``, paper share in %).
PAPER_SHARES: tuple[tuple[str, tuple[str, ...], float], ...] = (
    ("phase |error| <= 5 % of cycle", ("phase_pct", "within_5"), 70.0),
    ("phase |error| <= 10 % of cycle", ("phase_pct", "within_10"), 84.0),
    ("speed rel. error <= 10 %, 0-2 m/s", ("speed_mps", "0-2", "within_10"), 43.0),
    ("speed rel. error <= 25 %, 0-2 m/s", ("speed_mps", "0-2", "within_25"), 76.0),
    ("speed rel. error <= 10 %, 2-5 m/s", ("speed_mps", "2-5", "within_10"), 56.0),
    ("speed rel. error <= 25 %, 2-5 m/s", ("speed_mps", "2-5", "within_25"), 91.0),
    ("angle rel. error <= 10 %, all", ("ankle_angle_deg", "all", "within_10"), 41.0),
    ("angle rel. error <= 25 %, all", ("ankle_angle_deg", "all", "within_25"), 63.0),
    (
        "angle rel. error <= 10 %, |angle| > 15 deg",
        ("ankle_angle_deg", "abs_gt_15", "within_10"),
        87.0,
    ),
    (
        "angle rel. error <= 25 %, |angle| > 15 deg",
        ("ankle_angle_deg", "abs_gt_15", "within_25"),
        96.0,
    ),
)
PAPER_ORDER: tuple[str, ...] = ("speed_mps", "phase_pct", "ankle_angle_deg", "ankle_velocity_dps")
PAPER_COMPARISON_HEADER: tuple[str, ...] = ("quantity", "unit", "ours", "paper")


def _scored(metrics: Mapping[str, Any]) -> Mapping[str, Any]:
    """A :func:`compute_metrics` dict, or the ``pooled`` part of a merged-folds dict."""
    return metrics.get("pooled", metrics)


def _dig(tree: Mapping[str, Any], path: tuple[str, ...]) -> Any:
    node: Any = tree
    for key in path:
        if not isinstance(node, Mapping) or key not in node:
            return None
        node = node[key]
    return node


def _num(value: Any, digits: int) -> Any:
    return "n/a" if value is None else round(float(value), digits)


def paper_comparison_rows(
    metrics: Mapping[str, Any], digits: int = 3, fold_mean: bool = False
) -> list[list[Any]]:
    """Rows ``(quantity, unit, ours, paper)``: RMSE and MAE per output, then the paper's
    relative-error shares (in %); "n/a" where our metrics lack the output. For merged
    folds, RMSE/MAE are pooled over all samples, or (``fold_mean=True``, the paper's way)
    the mean over folds; the shares are always pooled."""
    m = _scored(metrics)
    errors = metrics["fold_mean"] if fold_mean and "fold_mean" in metrics else m
    rows: list[list[Any]] = []
    for stat, paper in (("RMSE", PAPER_RMSE), ("MAE", PAPER_MAE)):
        for out in PAPER_ORDER:
            ours = errors[stat.lower()].get(out)
            rows.append([f"{stat} {out}", UNITS[out], _num(ours, digits), paper[out]])
    for label, path, paper_share in PAPER_SHARES:
        share = _dig(m["relative_error"], path)
        rows.append(
            [label, "% of samples", _num(None if share is None else 100 * share, 1), paper_share]
        )
    return rows


METRICS_HEADER: tuple[str, ...] = ("output", "unit", "n", "RMSE", "MAE", "bias")


def _fmt(value: float | None, digits: int = 3) -> str:
    return "n/a" if value is None else f"{value:.{digits}f}"


def metrics_table_rows(metrics: Mapping[str, Any]) -> list[list[Any]]:
    """Rows ``(output, unit, n, RMSE, MAE, bias)`` for every output in ``metrics``."""
    return [
        [
            name,
            UNITS[name],
            int(metrics["n_samples"]),
            metrics["rmse"][name],
            metrics["mae"][name],
            metrics["bias"][name],
        ]
        for name in metrics["outputs"]
    ]


RELATIVE_HEADER: tuple[str, ...] = ("output", "group", "n", "criterion", "share")


def relative_error_rows(metrics: Mapping[str, Any]) -> list[list[Any]]:
    """Rows ``(output, group, n, criterion, share)`` of the relative-error shares."""
    rows: list[list[Any]] = []
    for name, groups in metrics["relative_error"].items():
        flat = {"all": groups} if "n_samples" in groups else groups
        for group, shares in flat.items():
            for key, share in shares.items():
                if key.startswith("within_"):
                    unit = "pp" if name == "phase_pct" else "%"
                    crit = f"<= {key.removeprefix('within_')} {unit}"
                    rows.append([name, group, int(shares["n_samples"]), crit, share])
    return rows


def fold_summary_rows(merged: Mapping[str, Any]) -> list[list[Any]]:
    """Rows ``(output, unit, pooled RMSE, RMSE mean ± sd, pooled MAE, MAE mean ± sd)``."""
    rows: list[list[Any]] = []
    pooled, mean, sd = merged["pooled"], merged["fold_mean"], merged["fold_sd"]
    for name in pooled["outputs"]:
        rows.append(
            [
                name,
                UNITS[name],
                _fmt(pooled["rmse"][name]),
                f"{_fmt(mean['rmse'][name])} ± {_fmt(sd['rmse'][name])}",
                _fmt(pooled["mae"][name]),
                f"{_fmt(mean['mae'][name])} ± {_fmt(sd['mae'][name])}",
            ]
        )
    return rows


FOLD_SUMMARY_HEADER: tuple[str, ...] = (
    "output",
    "unit",
    "RMSE pooled",
    "RMSE fold mean ± sd",
    "MAE pooled",
    "MAE fold mean ± sd",
)


def _coverage_cell(m: Mapping[str, Any]) -> Any:
    cov = m.get("coverage")
    return "n/a" if cov is None else f"{100 * cov:.0f} %"


def comparison_rows(
    results: Mapping[str, Mapping[str, Any]], stat: str = "rmse", digits: int = 3
) -> list[list[Any]]:
    """One row per estimator: name, n_samples, coverage (share of the labelled samples it
    estimated) and ``stat`` per output ("n/a" if absent);
    ``results`` values are :func:`compute_metrics` dicts or merged folds (``pooled`` used)."""
    rows: list[list[Any]] = []
    for name, m in results.items():
        m = m.get("pooled", m)
        cells: list[Any] = [name, int(m["n_samples"]), _coverage_cell(m)]
        for out in OUTPUTS:
            value = m[stat].get(out)
            cells.append("n/a" if value is None else round(float(value), digits))
        rows.append(cells)
    return rows


def comparison_table(
    results: Mapping[str, Mapping[str, Any]], stats: Sequence[str] = ("rmse", "mae")
) -> tuple[list[str], list[list[Any]]]:
    """Header and rows with ``stat output`` columns for every stat (RMSE then MAE)."""
    header = ["estimator", "n", "coverage"]
    for stat in stats:
        header += [f"{stat.upper()} {o} ({UNITS[o]})" for o in OUTPUTS]
    rows = []
    for name, m in results.items():
        m = m.get("pooled", m)
        row: list[Any] = [name, int(m["n_samples"]), _coverage_cell(m)]
        for stat in stats:
            row += comparison_rows({name: m}, stat)[0][3:]
        rows.append(row)
    return header, rows


STRICT_HEADER: tuple[str, ...] = (
    "strict protocol row",
    *(f"{o} RMSE [95 % CI]" for o in OUTPUTS),
    "subjects",
)


def _digits(out: str) -> int:
    """Decimals of an RMSE cell: 3 for speed (m/s), 2 for the others."""
    return 3 if out == "speed_mps" else 2


def _ci_cell(summary: SubjectSummary, out: str) -> str:
    value = summary.pooled.get(out)
    if value is None:
        return "n/a"
    lo, hi = summary.ci[out]
    digits = _digits(out)
    return f"{value:.{digits}f} [{lo:.{digits}f}, {hi:.{digits}f}]"


def strict_rows(strict: StrictSummary) -> list[list[Any]]:
    """One row per strict-protocol row (its label): pooled RMSE with its bootstrap interval
    over subjects (``evaluation.strict.folds`` ``strict``)."""
    rows = []
    for row, summary in strict.items():
        cells = [_ci_cell(summary, o) if o in summary.pooled else "n/a" for o in OUTPUTS]
        rows.append([row.label, *cells, summary.n_subjects])
    return rows


def strict_subject_rows(summary: SubjectSummary) -> list[list[Any]]:
    """Per-subject RMSE rows (subject, n, the four outputs) of one strict row."""
    rows = []
    for subject, r in summary.per_subject.items():
        rows.append([subject, r.n, *(_num(r.rmse.get(o), 3) for o in OUTPUTS)])
    return rows


OVER_SPLITS_HEADER: tuple[str, ...] = (
    "strict protocol row",
    *(f"{o} RMSE: mean [min, max]" for o in OUTPUTS),
    "splits meeting the targets",
)


def _spread_cell(row: RowOverSplits, out: str) -> str:
    if out not in row.mean:
        return "n/a"
    digits = _digits(out)
    lo, mean, hi = row.min[out], row.mean[out], row.max[out]
    return f"{mean:.{digits}f} [{lo:.{digits}f}, {hi:.{digits}f}]"


def _targets_cell(row: RowOverSplits, n_splits: int) -> str:
    if not row.targets:
        return ""
    return ", ".join(f"{o} {t.met_in}/{n_splits}" for o, t in row.targets.items())


def over_splits_rows(over: OverSplits) -> list[list[Any]]:
    """One row per strict row over several fold splits (``evaluation.strict.repeated``): the
    mean and range of its pooled RMSE, and per target how many splits meet it."""
    n = over.n_splits
    return [
        [row.label, *(_spread_cell(r, o) for o in OUTPUTS), _targets_cell(r, n)]
        for row, r in over.items()
    ]


ORACLE_SPLITS_HEADER: tuple[str, ...] = (
    "split seed",
    "scored",
    "population ankle RMSE (deg)",
    "oracle ankle RMSE (deg)",
    "subjects where population beats oracle",
)


def oracle_split_rows(over: OverSplits) -> list[list[Any]]:
    """Per split and scope: population against oracle ankle RMSE and the subject count."""
    scopes = {"last60": "last 60 %, all trials", "last60_range": "last 60 %, 0.5-5 m/s"}
    return [
        [
            r.seed,
            scopes.get(r.scope, r.scope),
            round(r.population_ankle_deg, 2),
            round(r.oracle_ankle_deg, 2),
            f"{r.subjects_beating_oracle} of {r.n_subjects}",
        ]
        for r in over.oracle
    ]


SPLIT_HEADER: tuple[str, ...] = ("split seed", *(f"{o} RMSE" for o in OUTPUTS), "wall (s)")


def split_rows(seeds: Sequence[int], splits: Sequence[Mapping[str, Any]]) -> list[list[Any]]:
    """Per fold split: the pooled RMSE of its main row (``refit_template_cv``'s ``pooled``)
    and its wall time."""
    rows = []
    for seed, res in zip(seeds, splits, strict=True):
        rmse = res["pooled"].get("rmse", {})
        wall = res.get("wall_s")
        rows.append(
            [seed, *(_num(rmse.get(o), 3) for o in OUTPUTS), None if wall is None else round(wall)]
        )
    return rows

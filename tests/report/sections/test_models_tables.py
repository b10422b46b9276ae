"""The gait-recognition tables: per-output rows, relative-error shares, fold summaries, and
their printing by the command line."""

from __future__ import annotations

from rich.console import Console

from anklegait.cli.models import print_metrics
from anklegait.evaluation.metrics import compute_metrics, merge_fold_metrics
from anklegait.report.sections.models_tables import (
    FOLD_SUMMARY_HEADER,
    fold_summary_rows,
    metrics_table_rows,
    relative_error_rows,
)
from tests.evaluation.test_metrics import _random_pair


def test_table_rows_and_printing() -> None:
    truth, pred = _random_pair(3, 40)
    m = compute_metrics(truth, pred.drop(columns=["ankle_velocity_dps"]))
    rows = metrics_table_rows(m)
    assert [r[0] for r in rows] == ["phase_pct", "speed_mps", "ankle_angle_deg"]
    assert rows[0][2] == m["n_samples"] and rows[0][3] == m["rmse"]["phase_pct"]
    assert len(relative_error_rows(m)) == 2 + 6 + 4
    console = Console(record=True, width=120)
    print_metrics(m, "test", console=console)
    text = console.export_text()
    assert "phase_pct" in text and "relative-error shares" in text


def test_fold_summary_rows() -> None:
    folds = [compute_metrics(*_random_pair(s, 50)) for s in (0, 1)]
    rows = fold_summary_rows(merge_fold_metrics(folds))
    assert len(rows) == 4 and all(len(r) == len(FOLD_SUMMARY_HEADER) for r in rows)
    assert rows[0][0] == "phase_pct" and "±" in rows[0][3]


def test_strict_rows_show_intervals_and_per_subject_rows() -> None:
    import numpy as np

    from anklegait.evaluation.strict.rows import ORACLE_LAST60_ROW, POPULATION_ROW, StrictSummary
    from anklegait.evaluation.subject_stats import subject_scores
    from anklegait.report.sections.models_tables import (
        STRICT_HEADER,
        strict_rows,
        strict_subject_rows,
    )
    from tests.models.models_toydata import toy_cohort

    frame = toy_cohort(n_subjects=3).frame
    pred = frame[["phase_pct", "speed_mps", "ankle_angle_deg", "ankle_velocity_dps"]].copy()
    pred["speed_mps"] += np.random.default_rng(0).normal(0, 0.1, len(frame))
    summary = subject_scores(frame, pred, n_boot=100)
    oracle = subject_scores(frame, pred[["ankle_angle_deg", "ankle_velocity_dps"]], n_boot=100)
    strict = StrictSummary({POPULATION_ROW.id: summary, ORACLE_LAST60_ROW.id: oracle}, [], {})
    rows = strict_rows(strict)
    assert len(rows) == 2 and all(len(r) == len(STRICT_HEADER) for r in rows)
    assert [r[0] for r in rows] == [POPULATION_ROW.label, ORACLE_LAST60_ROW.label]
    speed = rows[0][2]  # subject-free label, phase, then speed: "0.100 [0.090, 0.110]"
    value = float(speed.split(" [")[0])
    lo, hi = (float(x) for x in speed.split("[")[1].rstrip("]").split(", "))
    assert lo <= value <= hi and value > 0.05
    assert rows[1][1] == "n/a" and rows[1][-1] == 3
    per = strict_subject_rows(summary)
    assert [r[0] for r in per] == ["p0", "p1", "p2"]


def test_over_splits_rows_show_mean_range_and_targets_met() -> None:
    from anklegait.evaluation.strict.repeated import summarize_over_splits
    from anklegait.evaluation.strict.rows import (
        ORACLE_LAST60_ROW,
        POPULATION_LAST60_ROW,
        StrictSummary,
    )
    from anklegait.evaluation.subject_stats import SubjectScore, SubjectSummary
    from anklegait.report.sections.models_tables import (
        OVER_SPLITS_HEADER,
        oracle_split_rows,
        over_splits_rows,
        split_rows,
    )

    pop, ora = POPULATION_LAST60_ROW.label, ORACLE_LAST60_ROW.label

    def strict(ankle: float, phase: float) -> StrictSummary:
        def row(pooled: dict[str, float], subject_ankle: float) -> SubjectSummary:
            per = {"s1": SubjectScore(10, {"ankle_angle_deg": subject_ankle})}
            return SubjectSummary(per, pooled, {}, 0.95, 0, 1)

        pooled = {"phase_pct": phase, "ankle_angle_deg": ankle}
        return StrictSummary(
            {
                POPULATION_LAST60_ROW.id: row(pooled, ankle),
                ORACLE_LAST60_ROW.id: row({"ankle_angle_deg": 7.0}, 7.0),
            }
        )

    over = summarize_over_splits([strict(8.0, 1.2), strict(6.0, 1.8)], [0, 1])
    rows = {r[0]: r for r in over_splits_rows(over)}
    assert len(rows[pop]) == len(OVER_SPLITS_HEADER)
    assert rows[pop][1] == "1.50 [1.20, 1.80]"  # phase: mean [min, max]
    assert rows[pop][2] == "n/a"  # no speed in these rows
    assert rows[pop][-1] == "phase_pct 1/2, ankle_angle_deg 0/2"
    assert rows[ora][-1] == ""
    assert oracle_split_rows(over) == [
        [0, "last 60 %, all trials", 8.0, 7.0, "0 of 1"],
        [1, "last 60 %, all trials", 6.0, 7.0, "1 of 1"],
    ]
    splits = [{"pooled": {"rmse": {"phase_pct": 1.23456}}, "wall_s": 12.4}]
    assert split_rows([3], splits) == [[3, 1.235, "n/a", "n/a", "n/a", 12]]

"""The gait-recognition tables: per-output rows, relative-error shares, fold summaries, and
their printing by the command line."""

from __future__ import annotations

from rich.console import Console

from anklegait.cli.models import print_metrics
from anklegait.models.metrics import compute_metrics, merge_fold_metrics
from anklegait.report.sections.models_tables import (
    FOLD_SUMMARY_HEADER,
    fold_summary_rows,
    metrics_table_rows,
    relative_error_rows,
)
from tests.models.test_metrics import _random_pair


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

"""The gait-recognition report sections: Fig. 5 pictures, error histograms, the paper
comparison table (the whole section runs in the tiny demo: ``tests/report/test_browser.py``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from anklegait.data.dataset import Dataset
from anklegait.models.metrics import compute_metrics, merge_fold_metrics
from anklegait.models.oracle import OracleEstimator
from anklegait.report.html import Report
from anklegait.report.sections.models import add_gait_figures
from anklegait.report.sections.models_plots import (
    fill_speed_gaps,
    phase_speed_means,
    plot_error_histograms,
    plot_fig5,
)
from anklegait.report.sections.models_tables import PAPER_COMPARISON_HEADER, paper_comparison_rows


def _oracle_pred(frame: pd.DataFrame) -> pd.DataFrame:
    return OracleEstimator().fit(Dataset(frame)).predict(Dataset(frame))


def test_phase_speed_means_and_gap_filling() -> None:
    phase = np.array([10.0, 10.0, 60.0, 10.0])
    speed = np.array([1.1, 1.2, 1.1, 3.1])
    values = np.array([1.0, 3.0, 5.0, 7.0])
    _p_edges, s_edges, means = phase_speed_means(phase, speed, values, 2, np.arange(1.0, 3.6, 0.5))
    assert means.shape == (5, 2) and means[0, 0] == 2.0 and means[0, 1] == 5.0
    assert means[4, 0] == 7.0 and np.isnan(means[2, 0])
    filled = fill_speed_gaps(s_edges, means)
    assert filled[2, 0] == 2.0 + (7.0 - 2.0) * 2 / 4
    assert np.isnan(filled[2, 1])  # nothing above 1.5 m/s at this phase: not extrapolated


def test_paper_comparison_rows(tiny_frame: pd.DataFrame) -> None:
    pred = _oracle_pred(tiny_frame)
    m = compute_metrics(tiny_frame, pred)
    rows = paper_comparison_rows(m)
    assert all(len(r) == len(PAPER_COMPARISON_HEADER) for r in rows)
    by_name = {r[0]: r for r in rows}
    assert by_name["RMSE speed_mps"][2] == "n/a" and by_name["RMSE speed_mps"][3] == 0.443
    assert by_name["RMSE ankle_angle_deg"][2] == round(m["rmse"]["ankle_angle_deg"], 3)
    assert by_name["phase |error| <= 5 % of cycle"][2:] == ["n/a", 70.0]
    merged = merge_fold_metrics([m, m])
    assert paper_comparison_rows(merged) == rows
    assert paper_comparison_rows(merged, fold_mean=True)[2] == rows[2]  # equal folds


def test_figures_and_report_section(tiny_frame: pd.DataFrame, tmp_path: Path) -> None:
    pred = _oracle_pred(tiny_frame)
    fig5 = plot_fig5(tiny_frame, pred, tmp_path / "fig5.png", "oracle")
    only_angle = plot_fig5(tiny_frame, pred[["ankle_angle_deg"]], tmp_path / "fig5b.png")
    hist = plot_error_histograms(tiny_frame, pred, tmp_path / "hist.png")
    for path in (fig5, only_angle, hist):
        assert path.read_bytes()[:4] == b"\x89PNG"
    report = Report(tmp_path / "report")
    add_gait_figures(report, "oracle", tiny_frame, pred, compute_metrics(tiny_frame, pred), "orc")
    page = report.write().read_text()
    assert "orc_fig5.png" in page and "orc_errors.png" in page and "0.443" in page
    assert "Look for" in page  # every figure says what to look for
    assert (tmp_path / "report" / "orc_fig5.png").exists()

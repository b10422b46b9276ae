"""The gait-recognition report sections: Fig. 5 pictures, error histograms, the paper
comparison table (the whole section runs in the tiny demo: ``tests/report/test_browser.py``)."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd

from anklegait.data.dataset import Dataset
from anklegait.evaluation.metrics import compute_metrics, merge_fold_metrics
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


def _pooled(value: float) -> dict[str, float]:
    return {
        "phase_pct": value,
        "speed_mps": value / 10,
        "ankle_angle_deg": value,
        "ankle_velocity_dps": value * 10,
    }


def test_targets_table_scores_all_trials_and_the_specified_range() -> None:
    from anklegait.report.html import Section
    from anklegait.report.sections.models import _targets_table

    summary = {
        "population_last60": _pooled(9.0),
        "personalized_last60": _pooled(2.5),
        "personalized_last60_range": _pooled(1.5),
        "population_last60_range": _pooled(8.0),
    }
    sec = Section("t")
    _targets_table(sec, summary)
    html = sec.blocks[0]
    rows = [r for r in html.split("<tr>")[2:]]
    assert len(rows) == 2 * 2 * 4  # population/personalised x all/in range x 4 outputs
    phase = [r for r in rows if "phase_pct" in r]
    # personalised phase: 2.5 % on all trials misses the 2.0 % target, 1.5 % in range meets it
    assert (
        "all trials" in phase[2] and ">2.5<" in phase[2] and phase[2].endswith("<td>no</td></tr>")
    )
    assert "0.5-5 m/s" in phase[3] and ">1.5<" in phase[3] and "<td>yes</td>" in phase[3]
    sec = Section("t")
    _targets_table(sec, {k: v for k, v in summary.items() if "range" not in k})
    assert sec.blocks[0].count("<tr>") == 1 + 2 * 4  # no range rows without range figures


def test_strict_tables_name_the_trials_outside_the_range() -> None:
    from anklegait.evaluation.strict.rows import (
        FLOOR_LOO_ROW,
        OFFSET_BOUND_ROW,
        POPULATION_ROW,
        OutsideTrial,
        StrictSummary,
    )
    from anklegait.evaluation.subject_stats import SubjectSummary
    from anklegait.report.html import Section
    from anklegait.report.sections.models import _strict_tables

    ci = {k: (1.0, 3.0) for k in _pooled(2.0)}
    row = SubjectSummary({}, _pooled(2.0), ci, 0.95, 0, 2)
    outside = [OutsideTrial("w1", "slow1", 0.27), OutsideTrial("w1", "slow2", 0.4)]
    strict = StrictSummary({POPULATION_ROW.id: row, FLOOR_LOO_ROW.id: row}, outside)
    sec = Section("t")
    _strict_tables(sec, strict)
    text = " ".join(sec.blocks)
    assert "2 trials outside the specified speed range (0.27-0.40 m/s; subject w1)" in text
    assert "floor rows bracket the stride-to-stride scatter" in text
    assert "at least 3 scored strides, 2 subjects" in text
    assert "bound row is not an estimator" not in text
    assert OFFSET_BOUND_ROW.label == (
        "bound: population less each subject's own mean ankle error, last 60 %, 0.5-5 m/s"
    )
    bound = replace(row, pooled={"ankle_angle_deg": 5.22, "ankle_velocity_dps": 85.8})
    strict.rows[OFFSET_BOUND_ROW.id] = bound
    sec = Section("t")
    _strict_tables(sec, strict)
    text = " ".join(" ".join(sec.blocks).split())
    assert "It scores 5.22 deg and 85.8 deg/s against the population targets of 5 deg" in text


def test_strict_tables_say_what_the_event_timing_rows_show() -> None:
    from anklegait.evaluation.strict import rows as sr
    from anklegait.evaluation.subject_stats import SubjectScore, SubjectSummary
    from anklegait.report.html import Section
    from anklegait.report.sections.models import _strict_tables

    def row(phase: float, n: int) -> SubjectSummary:
        per = {"a": SubjectScore(n, {})}
        return SubjectSummary(per, {"phase_pct": phase}, {"phase_pct": (0.0, 9.0)}, 0.95, 0, 1)

    scored = {
        sr.POP_RANGE_ROW: row(2.24, 400),
        sr.TIMER_ROW: row(1.75, 300),
        sr.TIMER_POP_ROW: row(2.28, 300),
        sr.TIMER_FUSED_ROW: row(1.68, 300),
        sr.FUSED_RANGE_ROW: row(1.76, 400),
    }
    strict = sr.StrictSummary({r.id: v for r, v in scored.items()})
    sec = Section("t")
    _strict_tables(sec, strict)
    text = " ".join(" ".join(sec.blocks).split())
    assert "has an estimate on 75 % of the scored samples" in text
    assert "There it scores 1.75 %, the network 2.28 %" in text
    assert (
        "blended with it 1.68 %" in text
        and "0.5-5 m/s the blend scores 1.76 % against the network&#x27;s 2.24 %" in text
    )
    sec = Section("t")
    del strict.rows[sr.TIMER_ROW.id]
    _strict_tables(sec, strict)
    assert "has an estimate on" not in " ".join(sec.blocks)

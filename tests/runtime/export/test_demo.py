"""The demo's export stage: a report section with the board budget table."""

from __future__ import annotations

from pathlib import Path

from anklegait.report.html import Report
from anklegait.report.sections.runtime_export import export_stage
from anklegait.runtime.export.demo import DEPLOYED_WIDTH, with_width
from tests.models.models_toydata import toy_cohort
from tests.runtime.export.export_models import random_model


def test_export_stage_adds_the_budget_table(arm_gcc: Path, tmp_path: Path) -> None:
    model_path = random_model(16).save(tmp_path / "runtime_model.npz")
    report = Report(tmp_path / "report", title="t")
    study = export_stage(
        report, model_path, toy_cohort(), tmp_path / "export", host_samples=300, m4f_samples=30
    )
    assert study["demo"]["m4f_samples"] == 30
    assert study["demo"]["host_max_abs_error"] <= 1e-3
    assert study["deployed"]["fits_board"] is True
    html = report.write().read_text()
    assert "STM32F427 budget" in html and f"width {DEPLOYED_WIDTH}" in html


def test_with_width_keeps_the_shape_of_the_architecture() -> None:
    m = with_width(random_model(16), 40)
    assert [la.n_out for la in m.stage1] == [40, 40, 4]
    assert [la.n_out for la in m.stage2] == [40, 40, 3]
    assert m.n_inputs == random_model(16).n_inputs


def test_export_stage_without_a_model_warns(tmp_path: Path) -> None:
    report = Report(tmp_path / "report", title="t")
    assert export_stage(report, tmp_path / "missing.npz", toy_cohort(), tmp_path) == {}

"""The prosthesis report sections fed quickly computed results: tables, Fig. 6 and the sweep
figure are written."""

from __future__ import annotations

from pathlib import Path

from anklegait.control.sweep import best_stiffness, field_test_suite, stiffness_sweep
from anklegait.demo.prosthesis import run_spec
from anklegait.report import Report
from anklegait.report.sections.prosthesis import (
    add_field_test_section,
    add_spec_section,
    add_sweep_section,
)


def test_sections_write_tables_and_figures(tmp_path: Path) -> None:
    rep = Report(tmp_path, title="t")
    spec = run_spec()
    assert abs(spec.to_json()["spec"]["peak_torque_paper_ratio_nm"] - 220.8) < 1e-9
    add_spec_section(rep, spec)
    suite = field_test_suite(cycles=2, speeds=(1.2,))
    add_field_test_section(rep, suite, "note")
    pts = stiffness_sweep(cycles=2, speeds=(1.2,), stiffnesses=(None, 22.5))
    add_sweep_section(rep, pts, 2)
    assert set(best_stiffness(pts)) == {1.2}
    html = rep.write().read_text()
    assert "Fig. 6" in html and "up to 3" in html and "Least energy per stride" in html
    for png in ("prosthesis_fig6.png", "prosthesis_sweep.png"):
        assert (tmp_path / png).stat().st_size > 10_000

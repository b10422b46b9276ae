from __future__ import annotations

from pathlib import Path

import pytest

import anklegait.spring.demo as demo
import anklegait.spring.mesh as mesh_mod
import anklegait.spring.study as study_mod
from anklegait.report import Report


@pytest.mark.slow
def test_run_demo_reduced(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The demo section end to end on three levels per factor and two convergence meshes."""
    monkeypatch.setattr(
        study_mod,
        "SINGLE_FACTOR_LEVELS",
        {
            f: levels[1:-1] if len(levels) == 5 else levels[1:4]
            for f, levels in study_mod.SINGLE_FACTOR_LEVELS.items()
        },
    )
    monkeypatch.setattr(demo, "DEMO_SIZES_MM", (1.6, 1.0))
    monkeypatch.setattr(demo, "DEMO_MESH_MM", 1.6)
    monkeypatch.setattr(demo, "DEFAULT_MESH_MM", 1.6)
    monkeypatch.setattr(mesh_mod, "FILLET_DIVISIONS", 2.0)  # a coarse smoke run
    report = Report(tmp_path / "report")
    res = demo.run_demo(report, tmp_path / "work", backend="process")
    index = report.write()
    html = index.read_text()
    assert "SEA planar torsional spring" in html
    for name in (
        "spring_drawing.png",
        "spring_control_stress.png",
        "spring_chosen_stress.png",
        "spring_single_factor.png",
    ):
        assert (tmp_path / "report" / name).stat().st_size > 5_000
    assert (tmp_path / "work" / "study.json").exists()
    assert res["chosen"]["stiffness_nm_per_deg"] > 0
    assert "10^7 cycles" in html

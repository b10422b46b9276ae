from __future__ import annotations

import json
from pathlib import Path

import pytest

import anklegait.report.sections.spring as section
import anklegait.spring.mesh as mesh_mod
from anklegait.report import Report


@pytest.mark.slow
def test_spring_design_section_reduced(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The demo section end to end on a coarse mesh, a tiny search and two convergence meshes."""
    monkeypatch.setattr(section, "DEMO_SIZES_MM", (1.6, 1.2))
    monkeypatch.setattr(section, "DEMO_MESH_MM", 1.6)
    monkeypatch.setattr(section, "DEMO_SEARCH", (1, 0, 1))
    monkeypatch.setattr(section, "DEMO_LEVELS", 3)
    monkeypatch.setattr(section, "DEMO_VERIFY_MESH_MM", 1.0)
    monkeypatch.setattr(section, "DEMO_WIDTH_DIVISIONS", 0.6)  # verification at width / 1.2
    monkeypatch.setattr(section, "DEMO_SOLID", (1.6, 1))
    monkeypatch.setattr(mesh_mod, "FILLET_DIVISIONS", 2.0)  # a coarse smoke run
    report = Report(tmp_path / "report")
    res = section.add_spring_design_section(report, tmp_path / "work", backend="serial")
    html = report.write().read_text()
    assert "SEA planar torsional spring" in html
    for name in ("spring_drawing.png", "spring_single_factor.png"):
        assert (tmp_path / "report" / name).stat().st_size > 5_000
    assert (tmp_path / "work" / "study.json").exists()
    assert len(res.single_factor) == 12
    assert "L16 choice" in html and "10^7 cycles" in html
    assert res.l16_choice["failure"] != "none"
    assert res.searches[0].family == "spiral"
    saved = json.loads((tmp_path / "work" / "study.json").read_text())
    assert saved["search"][0]["family"] == "spiral" and saved["demo_seconds"] > 0
    sc = res.solid_check
    assert sc is not None and "failed" not in sc, sc
    assert sc["mesh_mm"] == 1.6 and sc["layers_half_thickness"] == 1
    assert 0.9 < sc["stiffness_ratio_3d_2d"] < 1.1
    assert "3-D check of the chosen design" in html
    assert res.chosen is not None
    assert res.chosen["criteria_basis"] in ("3-D corrected", "plane stress (misses in 3-D)")
    assert res.chosen["meets_all_3d"] == sc["chosen_3d"]["meets_all"]
    assert any(
        t in html
        for t in ("Plane stress alone chose", "also meets every criterion with the 3-D", "rests on")
    )

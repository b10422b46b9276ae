"""The demo's spring stage end to end (runner and renderer) on small settings, and the
settings' presets and validation."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import anklegait.spring.mesh as mesh_mod
from anklegait.demo.spring import SpringSettings, run_spring
from anklegait.report import Report
from anklegait.report.sections.spring import add_spring_design_section
from anklegait.spring.study import SOLID_LAYERS, SOLID_MESH_MM, StudySettings

#: A coarse mesh, a tiny search and two convergence meshes.
SMALL = SpringSettings(
    convergence_sizes_mm=(1.6, 1.2),
    mesh_mm=1.6,
    search=(1, 0, 1),
    levels=3,
    verify_mesh_mm=1.0,
    width_divisions=0.6,  # verification at width / 1.2
    solid_mesh_mm=1.6,
    solid_layers=1,
)


@pytest.mark.slow
def test_spring_design_section_reduced(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The demo stage end to end on :data:`SMALL`."""
    monkeypatch.setattr(mesh_mod, "FILLET_DIVISIONS", 2.0)  # a coarse smoke run
    report = Report(tmp_path / "report")
    result = run_spring(SMALL, tmp_path / "work", backend="serial")
    res = result.study
    add_spring_design_section(report, result)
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
    assert "Reduced study for the demo" in html and "1.6 mm mesh away" in html


def test_presets_and_study_settings() -> None:
    quick = SpringSettings.preset()
    assert SpringSettings.preset(tiny=True) == quick and not quick.full
    st = quick.study_settings("serial")
    assert st.mesh_mm == 1.0 and st.backend == "serial"
    assert (st.solid_mesh_mm, st.solid_layers) == (SOLID_MESH_MM, SOLID_LAYERS)
    assert all(len(lv) == 3 for lv in st.single_levels.values())
    (search,) = st.searches
    assert (search.budget.n_samples, search.budget.n_refine, search.budget.n_verify) == (6, 4, 2)
    assert search.budget.verify_mesh_mm == 0.35
    assert SpringSettings.preset(full=True).study_settings("ray") == StudySettings(backend="ray")


@pytest.mark.parametrize(
    "bad",
    [
        {"mesh_mm": 0.0},
        {"levels": 0},
        {"levels": 99},
        {"search": (0, 0, 1)},
        {"convergence_sizes_mm": ()},
        {"solid_layers": 0},
    ],
)
def test_settings_are_validated(bad: dict[str, object]) -> None:
    with pytest.raises(ValueError):
        SpringSettings(**bad)  # type: ignore[arg-type]

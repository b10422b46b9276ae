"""The torsion bar's drawing: its stress field is the FEA's, and the PNG is written."""

from __future__ import annotations

from pathlib import Path

import pytest

from anklegait.cli.sea import _draw_bar
from anklegait.report import Report
from anklegait.spring.torsion import TorsionBarParams, evaluate_torsion_bar, stress_field
from anklegait.spring.torsion_draw import draw_torsion_bar

pytest.importorskip("skfem", reason="the spring extra (scikit-fem) is not installed")
pytest.importorskip("gmsh", reason="the spring extra (gmsh) is not installed")

BAR = TorsionBarParams(9.0, 7.5, 11.0, 1.8, head_length_mm=11.3)


def test_the_field_peaks_at_the_fea_peak_scaled_by_the_torque() -> None:
    mesh, vm = stress_field(BAR, 250.0, BAR.bar_radius_mm / 4.0)
    sol = evaluate_torsion_bar(BAR, BAR.bar_radius_mm / 4.0)
    assert vm.max() == pytest.approx(sol.mpa_per_nm * 250.0, rel=1e-9)
    assert vm.size == int(mesh.t.max()) + 1 and vm.min() >= 0.0


def test_the_drawing_is_written(tmp_path: Path) -> None:
    out = draw_torsion_bar(BAR, 250.0, tmp_path / "bar.png")
    assert out.stat().st_size > 10_000


def test_the_sea_report_draws_a_chosen_bar_only(tmp_path: Path) -> None:
    report = Report(tmp_path)
    sol = evaluate_torsion_bar(BAR, 3.0)
    sp = {"family": "torsion", "params": BAR.to_dict(), "mass_g": BAR.mass_g(),
          "stiffness_nm_per_deg": sol.stiffness_nm_per_deg,
          "verdict": {"max_von_mises_at_peak_mpa": 800.0, "mpa_per_nm": 3.2}}  # fmt: skip
    name = _draw_bar(report, {"spring": sp})
    assert name is not None and report.path(name).exists()
    assert _draw_bar(report, {"spring": {**sp, "family": "spiral"}}) is None
    assert _draw_bar(report, {"spring": None}) is None

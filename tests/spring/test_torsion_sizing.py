"""Sizing the torsion bar: the converged bar meets its targets, the lightest passing is kept,
the head and buckling rules by hand, an envelope too short passes nothing."""

from __future__ import annotations

import math

import pytest

from anklegait.spring.material import MARAGING_300
from anklegait.spring.torsion import TorsionBarParams
from anklegait.spring.torsion_sizing import (
    TorsionTargets,
    buckling_shear_mpa,
    head_length_mm,
    size_shape,
    size_torsion_bar,
)

pytest.importorskip("skfem", reason="the spring extra (scikit-fem) is not installed")
pytest.importorskip("gmsh", reason="the spring extra (gmsh) is not installed")

#: About the measured stack at 480 Nm/°: 264 Nm worst, 3.3 MPa/Nm allowed.
STIFF = TorsionTargets(480.0, 3.3, 264.0, 60.0, 60.0)


def test_a_sized_shape_meets_its_stiffness_and_stress() -> None:
    d, solves = size_shape(STIFF, 0.65, 0.4)
    assert d is not None and d.meets_all and solves >= 2
    assert d.solution.stiffness_nm_per_deg == pytest.approx(480.0, rel=0.01)
    assert 0.97 * 3.3 <= d.solution.mpa_per_nm <= 3.3  # near the allowed stress, never over
    assert d.params.bore_radius_mm == pytest.approx(0.65 * d.params.bar_radius_mm)


def test_the_lightest_passing_bar_is_kept() -> None:
    s = size_torsion_bar(STIFF, bore_ratios=(0.0, 0.75), fillet_ratios=(0.3,))
    assert s.best is not None and s.best.meets_all
    assert s.best.mass_g == min(d.mass_g for d in s.designs if d.meets_all)
    # a bored bar of the same stress stores more per gram
    solid = next(d for d in s.designs if d.bore_ratio == 0.0)
    assert s.best.bore_ratio == 0.75 and s.best.mass_g < solid.mass_g


def test_a_short_envelope_passes_nothing() -> None:
    t = TorsionTargets(60.0, 3.3, 264.0, 60.0, 20.0)
    s = size_torsion_bar(t, bore_ratios=(0.5,), fillet_ratios=(0.3,))
    assert s.best is None
    assert all(not d.meets_envelope and d.params.axial_length_mm > 20.0 for d in s.designs)


def test_the_head_rule_and_the_buckling_shear_by_hand() -> None:
    # L = d³(1 − (dᵢ/d)⁴)/D_p²: d = 16, dᵢ = 8, D_p = 0.9 × 22 = 19.8
    assert head_length_mm(8.0, 4.0, 11.0) == pytest.approx(16**3 * (1 - 0.5**4) / 19.8**2)
    assert head_length_mm(1.0, 0.0, 1.5) == 3.0  # never shorter than a spline can be cut
    p = TorsionBarParams(10.0, 9.0, 10.0, 1.0, 5.0)
    m = MARAGING_300
    t_over_r = 1.0 / 9.5
    expect = m.youngs_mpa * t_over_r**1.5 / (3 * math.sqrt(2) * (1 - m.poisson**2) ** 0.75)
    assert buckling_shear_mpa(p) == pytest.approx(expect)
    assert buckling_shear_mpa(TorsionBarParams(10.0, 0.0, 10.0, 1.0, 5.0)) == math.inf

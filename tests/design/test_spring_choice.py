"""The chosen spring meets, in 3-D, every criterion it reports (checked again by hand)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from anklegait.design.criteria import (
    MIN_SAFETY_FACTOR,
    LoadCase,
    SpringEnvelope,
    judge,
    max_mpa_per_nm,
)
from anklegait.design.fatigue import goodman_factor, miner_damage
from anklegait.design.loads import spectrum_from_torque
from anklegait.design.screen import screen_case
from anklegait.design.spring_choice import (
    DEDICATED_STARTS,
    SpringBudget,
    choose_dedicated,
    choose_from_shapes,
    choose_spring,
    lightest_targets,
    search_targets,
    start_units,
)
from anklegait.errors import ParameterError
from anklegait.spring.material import MARAGING_300

pytest.importorskip("gmsh", reason="the spring extra (gmsh) is not installed")
pytest.importorskip("skfem", reason="the spring extra (scikit-fem) is not installed")

TINY = SpringBudget(n_samples=4, n_refine=0, n_verify=2, mesh_mm=1.5, verify_mesh_mm=1.0,
                    solid_mesh_mm=1.5, solid_layers=1)  # fmt: skip


def _case(peak_nm: float) -> LoadCase:
    t = np.arange(0, 4000) / 1000.0
    spec = spectrum_from_torque(peak_nm / 2 * (1 - np.cos(2 * np.pi * t)), 4.0, 1.2, "ankle", 3)
    return LoadCase((spec,), (1.0,), peak_nm, 7.5)


def test_the_chosen_spring_meets_every_criterion_in_3d() -> None:
    case = _case(10.0)
    ch = choose_spring(case, TINY)
    v = ch.final
    assert ch.row is not None and v is not None and ch.solid is v
    assert v.basis == "3-D" and v.meets_all
    # by hand from the 3-D solve: its ratios on the verified plane-stress values
    k3 = ch.row["built_stiffness_nm_per_deg"] * ch.solid_solve["stiffness_ratio_3d_2d"]
    c3 = ch.row["built_max_von_mises_mpa"] / case.worst_torque_nm
    c3 *= ch.solid_solve["stress_ratio_3d_2d"]
    assert v.stiffness_nm_per_deg == pytest.approx(k3)
    assert abs(k3 / 7.5 - 1) <= 0.05
    assert MARAGING_300.yield_mpa / (c3 * case.worst_torque_nm) >= MIN_SAFETY_FACTOR
    assert goodman_factor(case.spectra[0].cycles_per_stride, c3) >= 1.0
    assert miner_damage(case.spectra[0].cycles_per_stride, c3) <= 1.0
    assert ch.row["outer_diameter_mm"] <= 60.0
    assert ch.row["plate_mm"] <= case.max_thickness_mm == 20.0
    assert ch.passed


def test_a_heavier_load_fails_the_same_spring() -> None:
    case = _case(10.0)
    v = judge(case, 7.5, 60.0, 50.0, 1.5, "plane stress")  # 600 MPa at 10 Nm: SF 3.2
    assert v.meets_safety
    heavy = judge(_case(40.0), 7.5, 60.0, 50.0, 1.5, "plane stress")
    assert not heavy.meets_safety and not heavy.meets_goodman
    assert "safety factor" in " ".join(heavy.failures())


def test_a_spring_too_thick_for_the_envelope_fails_it() -> None:
    v = judge(_case(10.0), 7.5, 60.0, 50.0, 21.0, "plane stress")  # 3 x 21 mm > 60 mm
    assert v.meets_safety and not v.meets_envelope and not v.meets_all
    assert "axial envelope" in " ".join(v.failures())


def test_the_search_keeps_every_spring_inside_a_tight_envelope() -> None:
    # 3 springs in 4.5 mm: at most 1.5 mm each (the seed's plate)
    case = replace(_case(10.0), envelope=SpringEnvelope(max_stack_axial_mm=4.5))
    ch = choose_spring(case, TINY)
    for fam in ch.searches.values():
        assert fam["counts"]["thicker_than_max"] >= 0
    if ch.row is not None:
        assert ch.row["plate_mm"] <= 1.5 + 1e-9
    assert ch.passed == (ch.final is not None and ch.final.meets_all)
    if not ch.passed and ch.final is not None:
        assert ch.final.meets_envelope  # the closest is inside the envelope, not chosen


def test_the_dedicated_search_judges_as_the_flow_does() -> None:
    for peak in (10.0, 40.0):
        case = _case(peak)
        t = lightest_targets(case)
        allowed = min(search_targets(case).allowable_mpa, max_mpa_per_nm(case) * peak)
        assert t.allowable_mpa == pytest.approx(allowed)
        assert t.min_safety_factor >= MIN_SAFETY_FACTOR
        assert t.max_stress_fraction * MARAGING_300.yield_mpa == pytest.approx(allowed)
        assert t.target_k_nm_per_deg == case.target_k_nm_per_deg and t.torque_nm == peak


def test_the_dedicated_search_is_never_heavier_than_the_screened_spring() -> None:
    b = replace(TINY, dedicated_samples=2, dedicated_refine=2, dedicated_rounds=2)
    shapes = choose_spring(_case(10.0), b).shapes
    case = replace(_case(10.0), target_k_nm_per_deg=9.0)  # another stiffness, the same shapes
    starts = start_units(case, shapes)
    assert starts and all(0 < len(v) <= DEDICATED_STARTS for v in starts.values())
    screened = choose_from_shapes(case, shapes, b)
    ded = choose_dedicated(case, shapes, b)
    # it evaluated every start again, the screen's lightest passing shape first among them
    units = {tuple(r["unit"]) for r in ded.shapes}
    assert all(u in units for v in starts.values() for u in v)
    t = lightest_targets(case)
    light = [r for r, _ in screen_case(case, shapes, search_targets(case), 27.0)[1]
             if r["built_max_von_mises_mpa"] <= t.allowable_mpa]  # fmt: skip
    found = [r["built_mass_g"] for r in ded.shapes if r["meets_all"]]
    if light:  # on the search mesh: no heavier than the screen's lightest passing shape
        assert min(found) <= light[0]["built_mass_g"] + 1e-9
    # both meet every criterion in 3-D; the flow keeps the lighter
    for ch in (screened, ded):
        assert ch.passed and ch.final is not None and ch.final.basis == "3-D"
        assert ch.final.meets_all and ch.row is not None
    kept = min((screened, ded), key=lambda c: c.row["built_mass_g"] if c.row else 1e9)
    assert kept.row is not None and screened.row is not None
    assert kept.row["built_mass_g"] <= screened.row["built_mass_g"]


def test_a_bad_spring_budget_names_the_field() -> None:
    with pytest.raises(ParameterError, match=r"SpringBudget\.dedicated_rounds"):
        SpringBudget(dedicated_rounds=0)
    with pytest.raises(ParameterError, match=r"SpringBudget\.dedicated_refine"):
        SpringBudget(dedicated_refine=-1)

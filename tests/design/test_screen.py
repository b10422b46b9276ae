"""The stiffness search's pre-screen: the boundary refinement, the energy bound by hand (and
its independence of the spring count), and the screened shapes verified in 3-D."""

from __future__ import annotations

import math

import numpy as np
import pytest

from anklegait.design.criteria import MIN_SAFETY_FACTOR, LoadCase, judge, max_mpa_per_nm
from anklegait.design.fatigue import goodman_factor, miner_damage
from anklegait.design.loads import spectrum_from_torque
from anklegait.design.screen import (
    binding_criterion,
    criterion_margins,
    energy_bound,
    lighter_failures,
    refine_boundary,
)
from anklegait.design.spring_choice import search_targets
from anklegait.spring.material import MARAGING_300
from anklegait.spring.params import SEED_TABLE3


def _case(peak_nm: float, k_nm_per_deg: float, springs: int = 3) -> LoadCase:
    t = np.arange(0, 4000) / 1000.0
    torque = peak_nm / 2 * (1 - np.cos(2 * np.pi * t))
    spec = spectrum_from_torque(torque, 4.0, 1.2, "ankle", springs)
    return LoadCase((spec,), (1.0,), peak_nm, k_nm_per_deg, springs=springs)


def test_the_refinement_bisects_towards_the_boundary() -> None:
    new = refine_boundary([30.0, 60.0, 120.0, 240.0], lambda k: k >= 100.0, 3)
    assert new == pytest.approx([math.sqrt(60 * 120), 100.908, 92.533], rel=1e-4)
    assert refine_boundary([30.0, 60.0], lambda k: True, 3) == []  # no flip: nothing to refine


def test_the_energy_bound_by_hand() -> None:
    case = _case(87.2, 10.0)
    b = energy_bound(case, 30.0)
    k_nmm_per_rad = 10.0 * 1000 * 180 / math.pi
    e_j = (87.2e3) ** 2 / (2 * k_nmm_per_rad) / 1000
    assert b["stored_energy_per_spring_j"] == pytest.approx(e_j)
    sy = MARAGING_300.yield_mpa / MIN_SAFETY_FACTOR
    assert b["yield"]["allowed_peak_mpa"] == pytest.approx(sy)
    assert b["yield"]["energy_density_j_per_cm3"] == pytest.approx(sy**2 / (6 * 190_000))
    sf = max_mpa_per_nm(case) * 87.2
    assert b["fatigue"]["allowed_peak_mpa"] == pytest.approx(sf) and sf <= sy
    vol = 3 * e_j / (sf**2 / (6 * 190_000))
    assert b["fatigue"]["min_stack_volume_cm3"] == pytest.approx(vol)
    assert b["envelope_volume_cm3"] == pytest.approx(math.pi * 30**2 * 60 / 1000)


def test_the_stack_energy_does_not_depend_on_the_spring_count() -> None:
    # n springs carry T/n at K/n: the stack stores T²/(2K) whatever n; the stiffer stack less
    three = energy_bound(_case(87.2, 10.0, 3), 30.0)
    one = energy_bound(_case(3 * 87.2, 30.0, 1), 30.0)
    assert one["stored_energy_stack_j"] == pytest.approx(three["stored_energy_stack_j"])
    assert one["fatigue"]["min_stack_mass_g"] == pytest.approx(three["fatigue"]["min_stack_mass_g"])
    stiff = energy_bound(_case(87.2, 200.0, 3), 600.0)
    assert stiff["stored_energy_stack_j"] == pytest.approx(three["stored_energy_stack_j"] / 20)


def test_screened_shapes_give_a_spring_that_meets_every_criterion_in_3d() -> None:
    pytest.importorskip("gmsh", reason="the spring extra (gmsh) is not installed")
    pytest.importorskip("skfem", reason="the spring extra (scikit-fem) is not installed")
    from anklegait.design.spring_choice import SpringBudget, choose_from_shapes, choose_spring

    b = SpringBudget(n_samples=4, n_refine=0, n_verify=2, mesh_mm=1.5, verify_mesh_mm=1.0,
                     solid_mesh_mm=1.5, solid_layers=1)  # fmt: skip
    shapes = choose_spring(_case(10.0, 7.5), b).shapes
    assert shapes
    case = _case(10.0, 9.0)  # another stiffness: the same shapes, no new search
    ch = choose_from_shapes(case, shapes, b)
    assert ch.passed
    v = ch.final
    assert ch.row is not None and v is not None and v.basis == "3-D" and v.meets_all
    c3 = ch.row["built_max_von_mises_mpa"] / case.worst_torque_nm
    c3 *= ch.solid_solve["stress_ratio_3d_2d"]
    assert v.mpa_per_nm == pytest.approx(c3)
    k3 = ch.row["built_stiffness_nm_per_deg"] * ch.solid_solve["stiffness_ratio_3d_2d"]
    assert abs(k3 / 9.0 - 1) <= 0.05
    assert MARAGING_300.yield_mpa / (c3 * case.worst_torque_nm) >= MIN_SAFETY_FACTOR
    assert goodman_factor(case.spectra[0].cycles_per_stride, c3) >= 1.0
    assert miner_damage(case.spectra[0].cycles_per_stride, c3) <= 1.0
    assert ch.row["outer_diameter_mm"] <= 60.0 and ch.row["plate_mm"] <= 20.0


def test_margins_name_the_binding_criterion_and_the_lighter_shapes_failures() -> None:
    case = _case(10.0, 7.5)
    c = max_mpa_per_nm(case)
    v = judge(case, 7.5, 0.9 * c, 50.0, 18.0, "plane stress")
    m = criterion_margins(v)
    assert m["thickness"] == pytest.approx(20.0 / 18.0)
    assert m["diameter"] == pytest.approx(60.0 / 50.0)
    assert min(m["safety"], m["goodman"], m["miner"]) > 1.0
    assert binding_criterion(v) == min(m, key=lambda k: m[k])
    assert binding_criterion(judge(case, 7.5, 0.5 * c, 50.0, 19.9, "plane stress")) == "thickness"
    # one solved shape stressed twice c_max at the case's rotation: lighter than 1 kg, it fails
    row = {"family": "hairpin", "params": SEED_TABLE3.to_dict(), "stiffness_nm_per_deg": 7.5,
           "max_von_mises_mpa": 2.0 * c * 10.0, "torque_nm": 10.0, "area_mm2": 1000.0}  # fmt: skip
    out = lighter_failures(case, [row], search_targets(case), 1000.0)
    assert out["lighter_shapes"] == 1
    assert out["failing"]["safety"] + out["failing"]["goodman"] + out["failing"]["miner"] >= 1
    assert out["best_lighter"]["margin"] < 1.0
    assert lighter_failures(case, [row], search_targets(case), 0.0)["lighter_shapes"] == 0

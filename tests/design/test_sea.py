"""The whole flow on a tiny budget: design.json's keys, and the loop with the built stack is
reproducible from its seed."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from types import SimpleNamespace
from typing import Any, cast

import pytest

from anklegait.control.fieldtest import run_field_test
from anklegait.design.criteria import SpringEnvelope
from anklegait.design.screen import Screen
from anklegait.design.sea import (
    SeaDesignError,
    SeaDesignSettings,
    StiffnessTry,
    lighter_passing,
    lightest_screened_k,
    run_sea_design,
    spring_mass_g,
    stack_mass_g,
    walking_tracking,
)
from anklegait.design.spring_choice import SpringBudget
from anklegait.design.stiffness import CurvePoint
from anklegait.report import Report
from anklegait.report.sections.sea import add_sea_section
from anklegait.sim.components import default_prosthesis

pytest.importorskip("gmsh", reason="the spring extra (gmsh) is not installed")
pytest.importorskip("skfem", reason="the spring extra (scikit-fem) is not installed")

#: The planar path (no torsion bar, the first passing stiffness): the torsion bar's flow is
#: tested with :data:`TORSION`.
TINY = SeaDesignSettings(
    speeds_mps=(1.2,), cycles=3, seed=2, grid_nm_per_deg=(22.5, 60.0),
    budget=SpringBudget(n_samples=3, n_refine=0, n_verify=1, mesh_mm=1.5,
                        verify_mesh_mm=1.0, solid_mesh_mm=1.5, solid_layers=1,
                        dedicated_samples=2, dedicated_refine=1, dedicated_rounds=1),
    torsion=False, mass_aim=False,
)  # fmt: skip
#: Both families, the mass aim on: the optimum's planar search, then one torsion bar.
TORSION = replace(TINY, grid_nm_per_deg=(22.5, 480.0), refine_steps=0, torsion=True,
                  mass_aim=True)  # fmt: skip


def test_the_flow_writes_the_issue_keys_and_its_loop_reproduces(tmp_path: Path) -> None:
    d = run_sea_design(TINY)
    j = d.to_json()
    for key in ("stack_stiffness_nm_per_deg", "springs", "placement", "spring", "load",
                "field_test", "seed", "mass", "stiffness_search", "envelope"):  # fmt: skip
        assert key in j
    ss = j["stiffness_search"]
    assert ss["energy_optimal_nm_per_deg"] in (22.5, 60.0)
    assert ss["tries"][0]["stack_stiffness_nm_per_deg"] == ss["energy_optimal_nm_per_deg"]
    search = [t for t in ss["tries"] if t["source"] != "dedicated search"]
    assert all(not t["passed"] for t in search[:-1])  # it stops at the first pass
    dedicated = [t for t in ss["tries"] if t["source"] == "dedicated search"]
    if ss["passed"]:
        assert search[-1]["passed"] and j["spring"] is not None
        # a dedicated search ran at the chosen stiffness when its spring came from the screen
        assert len(dedicated) == (1 if search[-1]["source"] == "screened shapes" else 0)
        for t in dedicated:
            assert t["stack_stiffness_nm_per_deg"] == ss["chosen_nm_per_deg"]
        # the spring built is the lightest passing one at the chosen stiffness
        passing = [t["spring"]["mass_g"] for t in [search[-1], *dedicated] if t["passed"]]
        assert j["spring"]["mass_g"] == min(passing)
        assert j["mass"]["stack_mass_g"] == pytest.approx(3 * min(passing))
        assert j["spring"]["verdict"]["meets_all"]
        assert j["spring"]["thickness_mm"] <= 60.0 / 3 and j["spring"]["outer_diameter_mm"] <= 60
        # step 4 ran with the finally chosen stack
        assert j["field_test_stack_nm_per_deg"] == j["stack_stiffness_nm_per_deg"]
        assert j["stack_stiffness_nm_per_deg"] == ss["built_stack_nm_per_deg"]
    else:
        assert j["spring"] is None and j["stack_stiffness_nm_per_deg"] is None
    assert set(j["load"]["1.2"]) >= {"peak_torque_per_spring_nm", "cycles_per_stride"}
    assert j["seed"]["fails"] == j["seed"]["spring"]["fails"]
    # the loop with the built stack, run again from the seed, gives the same metrics
    cfg = replace(TINY.base(), speed_mps=1.2, stiffness_nm_per_deg=j["field_test_stack_nm_per_deg"])
    again = run_field_test(cfg).metrics
    for k in ("energy_per_stride_j", "angle_rms_error_deg", "peak_deflection_deg"):
        assert again[k] == j["field_test"]["1.2"][k]
    assert j["mass"]["ideal_stack_mass_g"] > 0
    b = j["energy_bound_at_optimum"]
    assert b["stack_nm_per_deg"] == ss["energy_optimal_nm_per_deg"]
    assert b["fatigue"]["min_stack_volume_cm3"] >= b["yield"]["min_stack_volume_cm3"] > 0
    if j["spring"] is not None and j["spring"]["miner_damage_1e7"] > 0:
        assert j["spring"]["life_strides"] == pytest.approx(1e7 / j["spring"]["miner_damage_1e7"])
    if j["levers"] is not None:  # the other placement: torque / belt ratio, stiffness / ratio²
        pl = j["levers"]["placement"]
        belt = default_prosthesis("sea").belt.ratio
        assert pl["ankle"]["worst_torque_nm"] / pl["motor"]["worst_torque_nm"] == pytest.approx(
            belt
        )
        assert pl["ankle"]["target_k_nm_per_deg"] / pl["motor"]["target_k_nm_per_deg"] == (
            pytest.approx(belt**2)
        )
    report = Report(tmp_path)
    add_sea_section(report, j)
    page = report.write().read_text()
    assert "seed (3 × Table 3)" in page and "ideal-bending limit" in page


def test_nothing_passing_within_the_sweep_is_said_and_nothing_is_chosen(tmp_path: Path) -> None:
    # one spring in 0.35 mm on the axis: no spring of the searched families is thin enough
    s = replace(TINY, springs=1, envelope=SpringEnvelope(max_stack_axial_mm=0.35))
    j = run_sea_design(s).to_json()
    ss = j["stiffness_search"]
    assert not ss["passed"] and ss["chosen_nm_per_deg"] is None
    # the optimum gets the full search; the other stiffness only the pre-screen, since no
    # solved shape passes there
    assert [t["stack_stiffness_nm_per_deg"] for t in ss["tries"]] == [
        ss["energy_optimal_nm_per_deg"]]  # fmt: skip
    other = next(k for k in (22.5, 60.0) if k != ss["energy_optimal_nm_per_deg"])
    screened = {x["stack_nm_per_deg"]: x for x in ss["screen"]}
    assert other in screened and not screened[other]["feasible"]
    assert j["energy_bound_at_optimum"]["stored_energy_stack_j"] > 0
    assert all(not t["passed"] and t["fails"] for t in ss["tries"])
    assert j["spring"] is None and j["stack_stiffness_nm_per_deg"] is None
    assert "NO spring meets every criterion" in j["no_spring_passes"]
    assert j["field_test_stack_nm_per_deg"] == ss["energy_optimal_nm_per_deg"]
    closest = j["closest_spring"]
    assert closest is None or (closest["chosen"] is False and closest["thickness_mm"] <= 0.35)
    report = Report(tmp_path)
    add_sea_section(report, j)
    assert "NO spring meets every criterion" in report.write().read_text()


def test_one_torsion_bar_is_built_when_it_is_the_lighter_passing_stack(tmp_path: Path) -> None:
    d = run_sea_design(TORSION)
    j = d.to_json()
    ss = j["stiffness_search"]
    assert ss["passed"] and ss["chosen_nm_per_deg"] == 480.0
    sp = j["spring"]
    assert sp["family"] == "torsion" and j["springs"] == 1 and sp["plates"] == 1
    assert sp["basis"] == "axisymmetric 3-D" and sp["verdict"]["meets_all"]
    assert sp["outer_diameter_mm"] <= 60.0 and sp["stack_axial_mm"] <= 60.0
    assert sp["stiffness_nm_per_deg"] == pytest.approx(480.0, rel=0.05)
    assert j["stack_stiffness_nm_per_deg"] == pytest.approx(sp["stiffness_nm_per_deg"])
    # its mass is the one part's, heads included, and the stack is that one part
    assert j["mass"]["stack_mass_g"] == pytest.approx(sp["mass_g"])
    assert j["mass"]["meets_aim"] == (sp["mass_g"] <= j["mass"]["aim_stack_mass_g"])
    # the loads of one bar: the whole stack's torque
    chosen = next(t for t in ss["tries"] if t["stack_stiffness_nm_per_deg"] == 480.0)
    assert chosen["springs"] == 1 and chosen["source"] == "torsion sizing"
    # the loop ran with the built bar and reproduces from the seed
    cfg = replace(
        TORSION.base(), speed_mps=1.2, stiffness_nm_per_deg=j["stack_stiffness_nm_per_deg"]
    )
    assert (
        run_field_test(cfg).metrics["energy_per_stride_j"]
        == (j["field_test"]["1.2"]["energy_per_stride_j"])
    )
    # the optimum's planar springs and bar were both tried; the bar there fails (too long)
    first = ss["tries"][0]
    assert first["stack_stiffness_nm_per_deg"] == ss["energy_optimal_nm_per_deg"] == 22.5
    fams = [first["spring"] and first["spring"]["family"]] + [
        a["family"] for a in first["alternatives"]]  # fmt: skip
    assert "torsion" in fams and len(first["alternatives"]) == 1
    report = Report(tmp_path)
    add_sea_section(report, j)
    assert "torsion" in report.write().read_text()


def test_bad_settings_name_the_option() -> None:
    with pytest.raises(SeaDesignError, match="springs"):
        SeaDesignSettings(springs=0)
    with pytest.raises(SeaDesignError, match="max-tries"):
        SeaDesignSettings(max_tries=0)


def _fake_try(mass_g: float, passed: bool, springs: int = 3) -> StiffnessTry:
    point = CurvePoint(480.0, 50.0, {1.2: 40.0}, 0.2, 1.0, True)
    row = {"built_mass_g": mass_g}
    verdict = SimpleNamespace(meets_all=passed)
    choice = SimpleNamespace(passed=passed, row=row, final=verdict)
    case = SimpleNamespace(springs=springs)
    tr = StiffnessTry(point, [], {}, cast(Any, case), cast(Any, choice))
    tr.rejudged = cast(Any, verdict)
    return tr


def test_the_lighter_passing_spring_is_kept_never_a_heavier_or_failing_one() -> None:
    screened, light, heavy = _fake_try(107.0, True), _fake_try(60.0, True), _fake_try(150.0, True)
    failing = _fake_try(20.0, False)
    assert lighter_passing(screened, light) is light
    assert lighter_passing(screened, heavy) is screened
    assert lighter_passing(screened, failing) is screened
    assert lighter_passing(failing, heavy) is heavy
    assert spring_mass_g(lighter_passing(screened, light)) <= spring_mass_g(screened)
    # stacks are compared, not parts: one 90 g bar beats 3 × 35 g plates, not 3 × 25 g
    bar = _fake_try(90.0, True, springs=1)
    assert lighter_passing(_fake_try(35.0, True), bar) is bar
    assert lighter_passing(_fake_try(25.0, True), bar) is not bar
    assert stack_mass_g(bar) == 90.0 and stack_mass_g(light) == 180.0


def test_the_lightest_screened_stiffness_and_the_walking_tracking() -> None:
    def screen(k: float, mass: float | None) -> Screen:
        light = None if mass is None else {"mass_g": mass}
        return Screen(k, 3, k / 3, 80.0, 870.0, 64, int(mass is not None), 1.0, light)

    screens = {480.0: screen(480.0, 107.0), 640.0: screen(640.0, 48.3), 60.0: screen(60.0, None)}
    assert lightest_screened_k(screens) == 640.0
    assert lightest_screened_k({60.0: screen(60.0, None)}) is None
    s = SeaDesignSettings(speeds_mps=(1.2, 3.2))
    ft = {"1.2": {"delay_pct_cycle": 0.2, "angle_rms_error_deg": 1.0},
          "3.2": {"delay_pct_cycle": 9.0, "angle_rms_error_deg": 9.0}}  # fmt: skip
    w = walking_tracking(s, ft)
    assert w is not None and list(w["per_speed"]) == ["1.2"] and w["meets_targets"]
    ft["1.2"]["angle_rms_error_deg"] = 6.0
    w = walking_tracking(s, ft)
    assert w is not None and not w["meets_targets"]
    assert walking_tracking(s, None) is None

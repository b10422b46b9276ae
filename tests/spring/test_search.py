from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from typer.testing import CliRunner

from anklegait.cli import app
from anklegait.spring.families import HAIRPIN, HAIRPIN_BOUNDS, SPIRAL
from anklegait.spring.params import SEED_TABLE3, InvalidSpringError
from anklegait.spring.scaling import at_target
from anklegait.spring.search import (
    RESULT_KEYS,
    FeasibilityResult,
    _Search,
    latin_hypercube,
    pareto_front,
    refine_sizes,
    run_feasibility,
)
from anklegait.spring.settings import FeasibilitySettings, FeasibilityTargets, SearchBudget
from anklegait.spring.solve import evaluate_job

#: A tiny, fast budget: coarse meshes, serial, a little refinement and one verification.
TINY = FeasibilitySettings(
    family=HAIRPIN.with_divisions(0.0),
    budget=SearchBudget(
        n_samples=3,
        n_refine=1,
        n_verify=1,
        mesh_mm=1.6,
        verify_mesh_mm=1.2,
        backend="serial",
        seed=3,
    ),
)
TARGETS = FeasibilityTargets()


@pytest.fixture(scope="module")
def tiny_result() -> FeasibilityResult:
    return run_feasibility(TINY)


def test_sampling_is_seeded() -> None:
    a, b = latin_hypercube(TINY), latin_hypercube(TINY)
    c = latin_hypercube(FeasibilitySettings(budget=SearchBudget(n_samples=3, seed=4)))
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)
    assert a.shape == (3, 10) and a.min() >= 0.0 and a.max() <= 1.0


def test_search_is_reproducible(tiny_result: FeasibilityResult) -> None:
    again = run_feasibility(TINY)
    first = [(d["params"], d["max_von_mises_at_target_mpa"]) for d in tiny_result.designs]
    second = [(d["params"], d["max_von_mises_at_target_mpa"]) for d in again.designs]
    assert first == second
    assert len(first) >= 3


def test_result_has_the_documented_keys(tiny_result: FeasibilityResult) -> None:
    data = json.loads(json.dumps(tiny_result.to_json()))
    assert set(RESULT_KEYS) <= set(data)
    c = data["counts"]
    assert c["candidates"] == TINY.budget.n_samples + TINY.budget.n_refine
    assert c["evaluated"] + c["rejected"] + c["failed"] == c["candidates"]
    assert data["settings"]["slot_divisions"] == 0.0 and data["settings"]["family"] == "hairpin"
    d = data["designs"][0]
    for key in (
        "stiffness_nm_per_deg",
        "max_von_mises_at_target_mpa",
        "safety_factor_at_target",
        "mass_g",
        "stack_springs",
        "thickness_at_target_mm",
        "outer_diameter_mm",
        "meets_stress",
        "meets_fatigue",
    ):
        assert key in d
    assert data["pareto_mass"] and data["pareto_diameter"]
    v = data["verification"][0]
    assert v["mesh_mm"] == 1.2 and v["search_mesh_mm"] == 1.6


def test_stiffness_is_proportional_to_thickness() -> None:
    rows = [
        evaluate_job(
            {"params": SEED_TABLE3.with_(thickness_mm=t).to_dict(), "mesh_mm": 1.6, "torque_nm": 20}
        )
        for t in (1.0, 3.0)
    ]
    k1, k3 = (r["stiffness_nm_per_deg"] for r in rows)
    assert k3 / k1 == pytest.approx(3.0, rel=0.01)
    # ... so both give the same stress and thickness once scaled to the target stiffness
    s1, s3 = (at_target(r, TARGETS) for r in rows)
    assert s3["max_von_mises_at_target_mpa"] == pytest.approx(
        s1["max_von_mises_at_target_mpa"], rel=0.01
    )
    assert s3["thickness_at_target_mm"] == pytest.approx(s1["thickness_at_target_mm"], rel=0.01)
    assert rows[0]["area_mm2"] == pytest.approx(rows[1]["area_mm2"], rel=1e-9)


def test_rejected_designs_are_counted_with_reasons() -> None:
    # fillets up to 2.5 mm cannot fit a <= 2 mm inner ring: many samples must be rejected
    budget = SearchBudget(n_samples=4, n_refine=0, n_verify=0, mesh_mm=1.6, backend="serial")
    s = FeasibilitySettings(HAIRPIN.with_bounds({"fillet_mm": (1.9, 2.5)}), budget=budget)
    res = run_feasibility(s)
    c = res.counts
    assert c.rejected == 4 and c.evaluated == 0
    assert c.rejected_reasons["inner ring thinner than the fillet"] == 4
    assert res.verdict.any_meets_stress is False
    assert "lowest_stress" not in res.best and res.chosen is None


def test_mapping_respects_validation_for_plain_bounds() -> None:
    units = latin_hypercube(FeasibilitySettings(budget=SearchBudget(n_samples=32, seed=1)))
    assert HAIRPIN.bounds == HAIRPIN_BOUNDS
    designs = [HAIRPIN.from_unit(u[:-1], 1.5, 60.0) for u in units]
    assert sum(not p.problems() for p in designs) >= 24
    assert {p.n_arms for p in designs} <= set(range(2, 9))


def test_pareto_front_keeps_only_non_dominated() -> None:
    rows = [
        {"max_von_mises_at_target_mpa": s, "mass_g": m}
        for s, m in [(900, 50), (800, 60), (950, 70), (700, 100), (800, 55)]
    ]
    assert pareto_front(rows, "mass_g") == [0, 4, 3]


def test_cli_feasibility_writes_json(tmp_path: Path) -> None:
    out = tmp_path / "f.json"
    args = ["spring", "feasibility", "--json", str(out), "--samples", "2", "--refine", "0"]
    args += ["--verify", "0", "--mesh-mm", "1.6", "--backend", "serial", "--seed", "5"]
    res = CliRunner().invoke(app, args)
    assert res.exit_code == 0, res.output
    data = json.loads(out.read_text())
    assert set(RESULT_KEYS) <= set(data)
    assert data["settings"]["seed"] == 5


def test_cli_feasibility_rejects_bad_settings(tmp_path: Path) -> None:
    args = ["spring", "feasibility", "--json", str(tmp_path / "f.json"), "--samples", "0"]
    res = CliRunner().invoke(app, args)
    assert res.exit_code != 0
    assert "n_samples" in res.output


def test_cli_defaults_match_the_settings() -> None:
    import inspect

    from anklegait.cli.spring import feasibility

    t, b = FeasibilityTargets(), SearchBudget()
    opts = {k: v.default.default for k, v in inspect.signature(feasibility).parameters.items()}
    budget = {"samples": "n_samples", "refine": "n_refine", "verify": "n_verify", "seed": "seed"}
    budget |= {"mesh_mm": "mesh_mm", "verify_mesh_mm": "verify_mesh_mm", "backend": "backend"}
    for opt, name in budget.items():
        assert opts[opt] == getattr(b, name), opt
    targets = ("target_k_nm_per_deg", "torque_nm", "max_stress_fraction", "min_safety_factor")
    for opt in (*targets, "max_outer_diameter_mm", "fatigue_cases"):
        assert opts[opt] == getattr(t, opt), opt
    assert opts["family"] == FeasibilitySettings().family.name


def test_energy_fraction_of_a_uniformly_stressed_volume_is_one() -> None:
    from anklegait.spring.material import MARAGING_300 as M
    from anklegait.spring.scaling import energy_fraction

    # 20 Nm through 1 rad stores 10 J; 10 000 mm³ at σ with σ²/2E = 1 N/mm² holds 10 J too
    sigma = (2.0 * M.youngs_mpa) ** 0.5
    frac = energy_fraction(20.0, float(np.degrees(1.0)), 10_000.0, sigma, M)
    assert frac == pytest.approx(1.0)


def _row(k: float, vm: float, t: float = 2.0, area: float = 1000.0) -> dict[str, Any]:
    return {
        "params": SEED_TABLE3.with_(thickness_mm=t).to_dict(),
        "family": "hairpin",
        "stiffness_nm_per_deg": k,
        "max_von_mises_mpa": vm,
        "torque_nm": 20.0,
        "area_mm2": area,
    }


def test_built_plate_is_rounded_and_checked_against_every_criterion() -> None:
    s = TARGETS
    # k 3 Nm/° per 2 mm -> t* = 5 mm exactly; stress at 20 Nm on 5 mm = 1000 * 2/5 = 400 MPa
    r = at_target(_row(3.0, 1000.0), s)
    assert r["plate_mm"] == pytest.approx(5.0)
    assert r["built_stiffness_nm_per_deg"] == pytest.approx(7.5)
    assert r["built_max_von_mises_mpa"] == pytest.approx(400.0)
    assert r["built_mass_g"] == pytest.approx(1000 * 5.0 * 8.0 / 1000)
    assert r["meets_all"] and r["built_goodman_factor"] == pytest.approx(1.5)
    # 1000 MPa on 5 mm: SF 1.9 passes, the fully reversed case fails, 0-to-peak passes narrowly
    hot = at_target(_row(3.0, 2500.0), s)
    assert hot["meets_safety"] and not hot["meets_goodman"] and not hot["meets_all"]
    pulsating = at_target(_row(3.0, 2300.0), FeasibilityTargets(fatigue_cases="pulsating"))
    assert pulsating["meets_goodman"] and pulsating["meets_all"]
    # the ideal-bending mass at the design's own stress, and the utilisation against it
    assert 0 < r["utilisation"] == pytest.approx(r["ideal_mass_g"] / r["mass_g"])
    assert r["utilisation"] == pytest.approx(3 * r["energy_fraction"])


def test_outside_the_envelope_fails() -> None:
    s = FeasibilityTargets(max_outer_diameter_mm=40.0)
    assert not at_target(_row(3.0, 1000.0), s)["meets_envelope"]


def test_spiral_mapping_stays_in_the_envelope() -> None:
    from anklegait.spring.search import unit_to_design

    s = FeasibilitySettings(family=SPIRAL, budget=SearchBudget(n_samples=32, seed=2))
    designs = [unit_to_design(u, s) for u in latin_hypercube(s)]
    assert latin_hypercube(s).shape == (32, 12)
    assert all(2 * p.outer_radius_mm <= 60.0 + 1e-9 for p in designs)
    assert sum(not p.problems() for p in designs) >= 16
    assert {p.family for p in designs} == {"spiral"}


def test_settings_reject_bad_start_units() -> None:
    with pytest.raises(InvalidSpringError, match=r"SearchBudget\.start_units: need 10"):
        FeasibilitySettings(budget=SearchBudget(start_units=((0.5, 0.5),)))


def test_rescreen_scales_the_torque_exactly() -> None:
    """Judging a row again at a third of the torque: the stress at the target is a third, and
    so the mass at the target (a function of the in-plane shape) is unchanged."""
    from anklegait.spring.search import rescreen
    from tests.spring.rows import spiral_row

    row = spiral_row()
    s20, s7 = FeasibilityTargets(), FeasibilityTargets(torque_nm=20.0 / 3.0)
    a, b = at_target(row, s20), at_target(row, s7)
    assert b["max_von_mises_at_target_mpa"] == pytest.approx(a["max_von_mises_at_target_mpa"] / 3)
    assert b["built_max_von_mises_mpa"] == pytest.approx(a["built_max_von_mises_mpa"] / 3)
    assert b["mass_g"] == pytest.approx(a["mass_g"])
    out = rescreen([row], "spiral", s7)
    assert out.designs == 1 and out.verified is False
    assert out.meet_all == (1 if b["meets_all"] else 0)
    assert out.to_json()["criteria"]["family"] == "spiral"


def test_refinement_rounds_share_the_budget() -> None:
    assert refine_sizes(8, 1) == [8]
    assert refine_sizes(7, 2) == [4, 3]
    assert sum(refine_sizes(12, 5)) == 12
    with pytest.raises(InvalidSpringError, match="refine_rounds"):
        refine_sizes(8, 0)


@pytest.mark.parametrize(("field", "value"), [("refine_parents", "best"), ("refine_rounds", 0)])
def test_settings_reject_bad_refinement(field: str, value: Any) -> None:
    with pytest.raises(InvalidSpringError, match=f"SearchBudget\\.{field}"):
        SearchBudget(**{field: value})


def _scored_row(mass_g: float, meets_all: bool, stress_mpa: float) -> dict[str, Any]:
    return {"thickness_ok": True, "meets_all": meets_all, "built_mass_g": mass_g,
            "mass_g": mass_g, "max_von_mises_at_target_mpa": stress_mpa,
            "outer_diameter_mm": 50.0}  # fmt: skip


def test_lightest_refinement_steps_from_the_lightest_passing_designs() -> None:
    s = FeasibilitySettings(budget=SearchBudget(refine_parents="lightest", n_refine=6))
    search = _Search(s, lambda _m: None)
    masses = [(90.0, True, 800.0), (40.0, False, 2000.0), (60.0, True, 850.0),
              (70.0, True, 700.0), (80.0, True, 600.0), (10.0, True, 900.0)]  # fmt: skip
    for i, (m, ok, st) in enumerate(masses):
        search.rows.append(_scored_row(m, ok, st))
        search.units.append(np.full(10, i / 10.0))
    parents = search.parents()
    assert [round(float(u[0]) * 10) for u in parents] == [5, 2, 3]  # 10 g, 60 g, 70 g
    steps = search.refine(6, 1)
    assert steps.shape == (6, 10) and np.all((steps >= 0) & (steps <= 1))
    # none passes: the Pareto fronts, as the default
    pareto = _Search(replace(s, budget=SearchBudget(refine_parents="pareto")), lambda _m: None)
    nobody = _Search(s, lambda _m: None)
    for srch in (pareto, nobody):
        for i, (m, _, st) in enumerate(masses):
            srch.rows.append(_scored_row(m, False, st))
            srch.units.append(np.full(10, i / 10.0))
    expected = [float(u[0]) for u in pareto.parents()]
    assert expected and [float(u[0]) for u in nobody.parents()] == expected

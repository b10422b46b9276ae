from __future__ import annotations

import itertools
from typing import Any

import numpy as np
import pytest

from anklegait.spring import study
from anklegait.spring.criteria import fatigue_check, fatigue_verdict, stack_count
from anklegait.spring.families import KNOWN_SPIRAL_START
from anklegait.spring.study import (
    FACTORS,
    choose_design,
    choose_from_array,
    factor_statistics,
    l16_failure,
    stack_design,
    taguchi_l16,
)


def test_l16_is_orthogonal() -> None:
    oa = taguchi_l16()
    assert oa.shape == (16, 5)
    for i, j in itertools.combinations(range(5), 2):
        assert len(set(zip(oa[:, i], oa[:, j], strict=True))) == 16


def test_choice_recovers_the_best_additive_design() -> None:
    oa = taguchi_l16()[:, :4]
    k_eff = np.array([[0, 1, 2, 3], [0, 0.5, 1, 1.5], [3, 2, 1, 0], [0, 2, 4, 6]], dtype=float)
    s_eff = np.array([[0, -0.1, -0.2, -0.3], [0, 0, 0, 0], [0, 0.1, 0.2, 0.3], [0.3, 0.2, 0.1, 0]])
    k = np.array([1.0 + sum(k_eff[j, c] for j, c in enumerate(row)) for row in oa])
    s = np.exp(np.array([7.0 + sum(s_eff[j, c] for j, c in enumerate(row)) for row in oa]))
    target = 1.0 + 3 + 0 + 0 + 4  # reachable by several level sets
    ch = choose_from_array(oa, k, s, target=target, tolerance=1e-6)
    assert ch["within_tolerance"]
    assert ch["predicted_stiffness_nm_per_deg"] == pytest.approx(target)
    best = min(
        (sum(s_eff[j, c] for j, c in enumerate(combo)), combo)
        for combo in itertools.product(range(4), repeat=4)
        if abs(1.0 + sum(k_eff[j, c] for j, c in enumerate(combo)) - target) < 1e-9
    )
    assert tuple(ch["levels"]) == best[1]


def test_statistics_detect_linear_and_monotone_responses() -> None:
    rows = []
    for f in FACTORS:
        for lv in (1.0, 2.0, 3.0, 4.0, 5.0):
            rows.append(
                {
                    "factor": f,
                    "level": lv,
                    "stiffness_nm_per_deg": 2 * lv + 1,
                    "max_von_mises_mpa": 1000 / lv**2,
                }
            )
    out = factor_statistics(rows)
    assert len(out) == 4
    for s in out:
        assert s["pearson_r_stiffness"] == pytest.approx(1.0)
        assert s["spearman_rho_stress"] == pytest.approx(-1.0)
        assert 0.0 <= s["shapiro_stiffness_p"] <= 1.0


def test_stack_count() -> None:
    assert stack_count(7.5)["springs"] == 3
    assert stack_count(7.5)["total_nm_per_deg"] == pytest.approx(22.5)
    assert stack_count(30.0)["springs"] == 1


def test_fatigue_the_seed_half_yield_is_not_safe_for_1e7_cycles() -> None:
    f = fatigue_check(972.0)
    assert not f["safe_pulsating"] and not f["safe_reversed"]
    assert f["goodman_factor_pulsating"] == pytest.approx(1 / (486 / 600 + 486 / 2060))
    assert fatigue_check(500.0)["safe_pulsating"]
    assert "NOT safe" in fatigue_verdict(f, "seed")


def _verified(mass: float, ok: bool, sf: float = 2.0, goodman: float = 1.1) -> dict:
    return {
        "built_mass_g": mass,
        "meets_all": ok,
        "meets_envelope": True,
        "meets_min_plate": True,
        "built_safety_factor": sf,
        "built_goodman_factor": goodman,
    }


def test_chosen_is_the_lightest_that_meets_every_criterion() -> None:
    first = [_verified(30.0, True), _verified(10.0, False), {"failed": "x"}]
    second = [_verified(25.0, True), _verified(40.0, True)]
    chosen = choose_design([*first, *second])
    assert chosen is not None and chosen["built_mass_g"] == 25.0
    # none meets them all: the one closest to meeting them, flagged
    chosen = choose_design([_verified(5.0, False, 1.2, 0.5), _verified(9.0, False, 1.4, 0.9)])
    assert chosen is not None and chosen["built_mass_g"] == 9.0
    assert choose_design([]) is None


def test_stack_shares_the_torque_evenly() -> None:
    chosen = {
        "stiffness_nm_per_deg": 7.4,
        "mass_g": 20.0,
        "max_von_mises_mpa": 600.0,
        "safety_factor": 3.17,
        "goodman_factor": 1.0,
        "params": {"thickness_mm": 4.0},
    }
    st = stack_design(chosen, 20.0)
    assert st["springs"] == 3 and st["stack_mass_g"] == pytest.approx(60.0)
    assert st["per_spring_stress_at_sea_torque_mpa"] == pytest.approx(200.0)
    assert st["sea_torque_limit_nm"] == pytest.approx(60.0)


def test_l16_failure_names_every_missed_criterion() -> None:
    f = fatigue_check(2974.0)
    why = l16_failure({"safety_factor": 1900 / 2974}, f)
    assert "safety factor 0.64 < 1.5" in why and "0-to-peak" in why and "reversed" in why


def _fake_3d(need_mm: float, stiff_ok: bool = True) -> Any:
    """A solid check whose 3-D-corrected design meets the criteria from a ``need_mm`` plate."""

    def check(chosen: dict[str, Any], s: Any) -> dict[str, Any]:
        t = chosen["params"]["thickness_mm"]
        c3 = {
            "meets_all": t >= need_mm,
            "plate_meeting_stress_mm": max(t, need_mm),
            "meets_stiffness_at_that_plate": stiff_ok,
            "stiffness_at_that_plate_nm_per_deg": 7.6,
            "max_von_mises_at_that_plate_mpa": 600.0,
        }
        return {"chosen_3d": c3, "checked_mm": t}

    return check


def _confirm(row: dict[str, Any], fs: Any, torque_nm: float) -> dict[str, Any]:
    params = {**row["params"], "thickness_mm": row["plate_mm"]}
    return {**_CHOSEN, "params": params, "mass_g": 10.0 * row["plate_mm"]}


_CHOSEN = {
    "params": {"thickness_mm": 5.55},
    "family": "spiral",
    "mass_g": 55.5,
    "stiffness_nm_per_deg": 7.5,
    "max_von_mises_mpa": 610.0,
}


def test_a_design_failing_in_3d_gets_the_plate_the_3d_check_asks_for(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setattr(study, "solid_check", _fake_3d(5.7))
    monkeypatch.setattr(study, "confirm_design", _confirm)
    kept, solid = study.check_in_3d(dict(_CHOSEN), study.StudySettings())
    assert kept["params"]["thickness_mm"] == 5.7 and solid["checked_mm"] == 5.7
    assert kept["criteria_basis"] == "3-D corrected" and kept["meets_all_3d"]
    assert kept["plane_stress_choice"]["mass_g"] == 55.5


def test_a_design_passing_in_3d_is_kept(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(study, "solid_check", _fake_3d(5.0))
    kept, _ = study.check_in_3d(dict(_CHOSEN), study.StudySettings())
    assert kept["params"]["thickness_mm"] == 5.55 and "plane_stress_choice" not in kept
    assert kept["criteria_basis"] == "3-D corrected"


def test_no_thicker_plate_when_it_would_leave_the_stiffness_window(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setattr(study, "solid_check", _fake_3d(5.7, stiff_ok=False))
    kept, _ = study.check_in_3d(dict(_CHOSEN), study.StudySettings())
    assert kept["params"]["thickness_mm"] == 5.55
    assert kept["criteria_basis"] == "plane stress (misses in 3-D)" and not kept["meets_all_3d"]


def test_a_failed_3d_solve_is_reported(monkeypatch: pytest.MonkeyPatch) -> None:
    def broken(chosen: dict[str, Any], s: Any) -> dict[str, Any]:
        raise RuntimeError("singular")

    monkeypatch.setattr(study, "solid_check", broken)
    kept, solid = study.check_in_3d(dict(_CHOSEN), study.StudySettings())
    assert solid == {"failed": "singular"} and kept == _CHOSEN


def test_a_failed_3d_solve_of_the_thicker_plate_keeps_that_plate_and_the_first_choice(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    first_check = _fake_3d(5.7)

    def second_fails(chosen: dict[str, Any], s: Any) -> dict[str, Any]:
        if chosen["params"]["thickness_mm"] > 5.6:
            raise RuntimeError("singular")
        return first_check(chosen, s)

    monkeypatch.setattr(study, "solid_check", second_fails)
    monkeypatch.setattr(study, "confirm_design", _confirm)
    kept, solid = study.check_in_3d(dict(_CHOSEN), study.StudySettings())
    assert solid == {"failed": "singular"}
    assert kept["params"]["thickness_mm"] == 5.7 and kept["meets_all_3d"] is None
    assert kept["plane_stress_choice"]["mass_g"] == 55.5
    assert "failed" in kept["criteria_basis"]
    from anklegait.report.sections.spring import basis_sentence

    (sentence,) = basis_sentence(kept)
    assert "5.55 mm" in sentence and "5.70 mm" in sentence and "that check failed" in sentence


def test_torque_per_stack_designs_each_spring_for_its_share() -> None:
    s = study.StudySettings(torque_per="stack", stack_springs=3)
    assert s.spring_torque_nm == pytest.approx(20.0 / 3)
    assert study.StudySettings().spring_torque_nm == 20.0
    fs = study._with_backend(s.searches[1], s)
    assert fs.targets.torque_nm == pytest.approx(20.0 / 3)
    assert fs.family.bounds["n_arms"] == study.STACK_SPIRAL_BOUNDS["n_arms"]
    per_spring = study._with_backend(s.searches[1], study.StudySettings())
    assert per_spring.family.bounds["n_arms"] == (2, 4)
    # the hairpin box has no per-stack overrides
    assert study._with_backend(s.searches[0], s).family.bounds == s.searches[0].family.bounds
    # the per-spring search also evaluates the best design known; the per-stack box does not
    assert study.StudySettings().searches[1].budget.start_units == (KNOWN_SPIRAL_START,)
    assert fs.budget.start_units == ()
    with pytest.raises(ValueError, match="torque_per"):
        study.StudySettings(torque_per="plate")
    with pytest.raises(ValueError, match="stack_springs"):
        study.StudySettings(stack_springs=0)


def test_stack_of_springs_designed_for_a_third_of_the_torque() -> None:
    chosen = {
        "stiffness_nm_per_deg": 7.4,
        "mass_g": 18.0,
        "max_von_mises_mpa": 420.0,  # at 20/3 Nm, its share
        "safety_factor": 4.5,
        "goodman_factor": 1.4,
        "params": {"thickness_mm": 4.6},
    }
    st = stack_design(chosen, 20.0, 20.0 / 3)
    assert st["springs"] == 3 and st["stack_mass_g"] == pytest.approx(54.0)
    assert st["per_spring_stress_at_sea_torque_mpa"] == pytest.approx(420.0)
    assert st["sea_torque_limit_nm"] == pytest.approx(3 * 20.0 / 3 * 1.4)

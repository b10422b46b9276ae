from __future__ import annotations

import itertools

import numpy as np
import pytest

from anklegait.spring.study import (
    FACTORS,
    choose_from_array,
    factor_statistics,
    fatigue_check,
    fatigue_verdict,
    stack_count,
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

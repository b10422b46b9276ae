from __future__ import annotations

import math

import numpy as np
import pytest

from anklegait.spring.convergence import annulus_errors, converged_size, convergence_table
from anklegait.spring.params import CONTROL


def test_p2_energy_error_falls_at_slope_two() -> None:
    """P2 displacement: the H¹-seminorm error against the exact annulus field is O(h²)."""
    rows = annulus_errors([1.0, 0.7, 0.5, 0.35])
    h = np.log([r["mesh_mm"] for r in rows])
    e = np.log([r["h1_error_rel"] for r in rows])
    slope = float(np.polyfit(h, e, 1)[0])
    assert 1.8 < slope < 2.3
    assert all(abs(r["stiffness_error_rel"]) < 1e-3 for r in rows)


def test_spring_stiffness_converges_within_the_seed_tolerance() -> None:
    rows = convergence_table(CONTROL, (1.6, 1.0))
    assert math.isnan(rows[0]["stiffness_change_pct"])
    assert rows[1]["stiffness_change_pct"] < 3.0
    assert rows[1]["dofs"] > rows[0]["dofs"]
    assert converged_size(rows) == 1.0


def test_converged_size_needs_a_small_change() -> None:
    rows = [
        {"mesh_mm": 1.0, "stiffness_change_pct": math.nan},
        {"mesh_mm": 0.5, "stiffness_change_pct": 5.0},
        {"mesh_mm": 0.3, "stiffness_change_pct": 1.0},
    ]
    assert converged_size(rows) == 0.3
    with pytest.raises(RuntimeError, match="did not converge"):
        converged_size(rows[:2])

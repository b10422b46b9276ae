from __future__ import annotations

import math

import numpy as np
import pytest

from anklegait.spring.convergence import annulus_exact
from anklegait.spring.mesh import mesh_annulus, mesh_spring
from anklegait.spring.params import CONTROL
from anklegait.spring.solve import evaluate, evaluate_job, solve_mesh


@pytest.mark.parametrize(
    ("a", "b", "h", "torque"), [(5.0, 10.0, 1.0, 1.0), (10.0, 25.0, 2.0, 20.0)]
)
def test_annulus_matches_exact_torsion(a: float, b: float, h: float, torque: float) -> None:
    """T = 4π μ h θ / (1/a² − 1/b²) within 1 %; peak von Mises √3 T/(2π a² h) within 2 %."""
    sol = solve_mesh(mesh_annulus(a, b, 0.6), h, torque)
    exact = annulus_exact(a, b, h, torque)
    theta = math.radians(sol.result.rotation_deg)
    mu = 190_000.0 / 2.6
    torque_from_theta = 4 * math.pi * mu * h * theta / (1 / a**2 - 1 / b**2) / 1000.0
    assert torque_from_theta == pytest.approx(torque, rel=0.01)
    assert sol.result.stiffness_nm_per_deg == pytest.approx(exact["stiffness_nm_per_deg"], rel=0.01)
    assert sol.result.max_von_mises_mpa == pytest.approx(exact["max_von_mises_mpa"], rel=0.02)
    assert sol.result.max_von_mises_radius_mm == pytest.approx(a, abs=1e-6)


def test_linear_in_torque() -> None:
    sm = mesh_spring(CONTROL, 1.6)
    low, high = solve_mesh(sm, 1.5, 5.0).result, solve_mesh(sm, 1.5, 20.0).result
    assert low.stiffness_nm_per_deg == pytest.approx(high.stiffness_nm_per_deg, rel=1e-9)
    assert high.max_von_mises_mpa == pytest.approx(4 * low.max_von_mises_mpa, rel=1e-9)
    assert high.rotation_deg == pytest.approx(4 * low.rotation_deg, rel=1e-9)


def test_stiffness_proportional_to_thickness() -> None:
    sm = mesh_spring(CONTROL, 1.6)
    thin, thick = solve_mesh(sm, 1.0).result, solve_mesh(sm, 3.0).result
    assert thick.stiffness_nm_per_deg == pytest.approx(3 * thin.stiffness_nm_per_deg, rel=1e-9)
    assert thick.max_von_mises_mpa == pytest.approx(thin.max_von_mises_mpa / 3, rel=1e-9)


def test_rotational_symmetry_of_a_symmetric_spring() -> None:
    """Rotating a point by 2π/N rotates the displacement; each arm peaks alike."""
    sol = evaluate(CONTROL, 1.0)
    n = CONTROL.n_arms
    nv = sol.von_mises_mpa.size
    p = sol.mesh.p[:, :nv]
    ang = np.mod(np.arctan2(p[1], p[0]), 2 * np.pi)
    sector = np.floor(ang / (2 * np.pi / n)).astype(int) % n
    peaks = np.array([sol.von_mises_mpa[sector == k].max() for k in range(n)])
    assert peaks.max() / peaks.min() < 1.03
    # displacement magnitude on the mid radius at rotated positions
    rm = CONTROL.ring_inner_radius_mm + CONTROL.ring_mm / 2
    mags = []
    for k in range(n):
        a = 0.3 + 2 * np.pi * k / n
        i = int(np.argmin(np.hypot(p[0] - rm * np.cos(a), p[1] - rm * np.sin(a))))
        u = sol.displacement_mm[:, i]
        rot = np.array([[np.cos(-a), -np.sin(-a)], [np.sin(-a), np.cos(-a)]]) @ u
        mags.append(rot)
    mags_arr = np.array(mags)
    assert np.allclose(mags_arr, mags_arr[0], rtol=0.03, atol=0.02 * np.abs(mags_arr[0]).max())


def test_evaluate_job_is_json_ready() -> None:
    row = evaluate_job({"params": CONTROL.to_dict(), "mesh_mm": 1.6})
    for key in ("stiffness_nm_per_deg", "max_von_mises_mpa", "safety_factor", "dofs", "seconds"):
        assert key in row
    assert row["safety_factor"] == pytest.approx(1900.0 / row["max_von_mises_mpa"])
    assert 3.0 < row["stiffness_nm_per_deg"] < 12.0  # the seed's ballpark (7.5 Nm/°)

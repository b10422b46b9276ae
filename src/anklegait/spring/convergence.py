"""Mesh convergence: the seed's stiffness study on the spring and the P2 rate on the annulus."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from anklegait._extras import require
from anklegait.spring.material import MARAGING_300, Material
from anklegait.spring.mesh import mesh_annulus
from anklegait.spring.params import SpringParams
from anklegait.spring.solve import DEFAULT_TORQUE_NM, evaluate, solve_mesh

#: The seed's criterion: refine until the stiffness changes by less than this (3 %).
SEED_TOLERANCE = 0.03
DEFAULT_SIZES_MM = (1.6, 1.2, 0.8, 0.5, 0.35, 0.25)


def convergence_table(
    p: SpringParams,
    sizes_mm: Sequence[float] = DEFAULT_SIZES_MM,
    torque_nm: float = DEFAULT_TORQUE_NM,
) -> list[dict[str, Any]]:
    """One row per mesh size (coarse to fine): stiffness, its change, max von Mises, DOFs."""
    rows: list[dict[str, Any]] = []
    for size in sizes_mm:
        r = evaluate(p, size, torque_nm).result
        prev = rows[-1] if rows else None
        rows.append(
            {
                "mesh_mm": size,
                "dofs": r.dofs,
                "stiffness_nm_per_deg": r.stiffness_nm_per_deg,
                "stiffness_change_pct": (
                    100.0 * abs(r.stiffness_nm_per_deg / prev["stiffness_nm_per_deg"] - 1.0)
                    if prev
                    else math.nan
                ),
                "max_von_mises_mpa": r.max_von_mises_mpa,
                "stress_change_pct": (
                    100.0 * abs(r.max_von_mises_mpa / prev["max_von_mises_mpa"] - 1.0)
                    if prev
                    else math.nan
                ),
                "seconds": r.seconds,
            }
        )
    return rows


def converged_size(rows: Sequence[dict[str, Any]], tolerance: float = SEED_TOLERANCE) -> float:
    """Coarsest size whose stiffness differs from the next coarser one by < ``tolerance``."""
    for row in rows[1:]:
        if row["stiffness_change_pct"] < 100.0 * tolerance:
            return float(row["mesh_mm"])
    raise RuntimeError(f"stiffness did not converge to {tolerance:.0%} over {len(rows)} meshes")


def annulus_exact(
    inner_mm: float,
    outer_mm: float,
    thickness_mm: float,
    torque_nm: float,
    material: Material = MARAGING_300,
) -> dict[str, float]:
    """Exact torsion of an annulus (fixed inside, uniform shear outside): θ, k, max von Mises.

    T = 4π μ h θ / (1/a² − 1/b²); τ_rθ(r) = T / (2π r² h) is largest on the fixed radius a,
    where von Mises is √3 τ.
    """
    a, b, h, t_nmm = inner_mm, outer_mm, thickness_mm, 1000.0 * torque_nm
    theta = t_nmm * (1 / a**2 - 1 / b**2) / (4.0 * math.pi * material.shear_mpa * h)
    return {
        "rotation_rad": theta,
        "stiffness_nm_per_deg": torque_nm / theta * math.pi / 180.0,
        "max_von_mises_mpa": math.sqrt(3.0) * t_nmm / (2.0 * math.pi * a**2 * h),
    }


def _exact_grad(x: np.ndarray, y: np.ndarray, a: float, b_coef: float) -> np.ndarray:
    """∇u of u = u_θ(r) e_θ with u_θ = A r + B/r, A = −B/a² (fixed at r = a)."""
    r2 = x**2 + y**2
    g = -b_coef / a**2 + b_coef / r2
    return np.array(
        [
            [2 * b_coef * x * y / r2**2, -g + 2 * b_coef * y**2 / r2**2],
            [g - 2 * b_coef * x**2 / r2**2, -2 * b_coef * x * y / r2**2],
        ]
    )


def annulus_errors(
    sizes_mm: Sequence[float],
    inner_mm: float = 5.0,
    outer_mm: float = 10.0,
    torque_nm: float = 1.0,
    thickness_mm: float = 1.0,
    material: Material = MARAGING_300,
) -> list[dict[str, float]]:
    """Relative H¹-seminorm error of the P2 displacement against the exact field per size."""
    skfem = require("skfem", "spring")
    b_coef = -1000.0 * torque_nm / (4.0 * math.pi * material.shear_mpa * thickness_mm)
    exact = annulus_exact(inner_mm, outer_mm, thickness_mm, torque_nm, material)
    rows = []
    for size in sizes_mm:
        sm = mesh_annulus(inner_mm, outer_mm, size)
        sol = solve_mesh(sm, thickness_mm, torque_nm, material)
        basis = skfem.CellBasis(sm.mesh, skfem.ElementVector(skfem.ElementTriP2()), intorder=6)
        gh = basis.interpolate(sol.u).grad
        x = basis.mapping.F(basis.quadrature[0])
        ge = _exact_grad(x[0], x[1], inner_mm, b_coef)
        dx = basis.dx
        err = math.sqrt(float(np.sum(((gh - ge) ** 2).sum(axis=(0, 1)) * dx)))
        norm = math.sqrt(float(np.sum((ge**2).sum(axis=(0, 1)) * dx)))
        rows.append(
            {
                "mesh_mm": size,
                "dofs": sol.result.dofs,
                "h1_error_rel": err / norm,
                "stiffness_error_rel": sol.result.stiffness_nm_per_deg
                / exact["stiffness_nm_per_deg"]
                - 1.0,
            }
        )
    return rows

"""A 3-D check of the plane-stress model: the same plate with solid P2 tetrahedra.

The 2-D triangulation of a design is extruded through the thickness (each prism split into
three tetrahedra by the vertex-order rule, which keeps neighbouring prisms conforming). The
plate is symmetric about its mid-plane, so half of it is modelled (z from 0 to t/2, u_z = 0 on
z = 0). The bore face is held in x and y, the outer face carries the same tangential traction
τ = T/(2πR²t). The system is symmetric positive definite (the bore and mid-plane supports stop
all six rigid-body modes) and is solved by a sparse LU: the plate is thin, so its graph is
nearly two-dimensional and the fill stays moderate (AMG-preconditioned CG did not converge on
the spiral arms, even with the rigid-body modes as near-null space). Both models use the same
straight-sided triangles and P2 elements, so their difference is the plane-stress error alone
(not a meshing difference). Units: mm, N, MPa.
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from anklegait._extras import require
from anklegait.errors import ParameterError
from anklegait.spring.material import MARAGING_300, Material
from anklegait.spring.mesh import SpringMesh, mesh_design
from anklegait.spring.solve import (
    DEFAULT_TORQUE_NM,
    Design,
    _solve_spd,
    isotropic_stiffness,
    solve_mesh,
)


def extrude_tets(p2d: np.ndarray, tri: np.ndarray, z: np.ndarray) -> tuple[np.ndarray, ...]:
    """Points (3, n) and tetrahedra (4, m) of triangles ``tri`` (3, k) extruded through the
    levels ``z``; vertices sorted per triangle so the prism splits conform."""
    n, levels = p2d.shape[1], len(z)
    pts = np.vstack([np.tile(p2d, (1, levels)), np.repeat(np.asarray(z, dtype=float), n)[None, :]])
    t = np.sort(tri, axis=0)
    tets = []
    for lv in range(levels - 1):
        a, b, c = t + lv * n
        a2, b2, c2 = a + n, b + n, c + n
        tets += [np.array([a, b, c, c2]), np.array([a, b, b2, c2]), np.array([a, a2, b2, c2])]
    return pts, np.hstack(tets)


def _vm3(g: np.ndarray, lam: float, mu: float) -> np.ndarray:
    e = 0.5 * (g + np.swapaxes(g, 0, 1))
    tr = e[0, 0] + e[1, 1] + e[2, 2]
    s = 2 * mu * e
    for i in range(3):
        s[i, i] += lam * tr
    dev = s - (s[0, 0] + s[1, 1] + s[2, 2]) / 3.0 * np.eye(3)[:, :, None, None]
    return np.asarray(np.sqrt(1.5 * np.einsum("ij...,ij...->...", dev, dev)))


def solve_solid(
    p: Design,
    mesh_mm: float,
    layers: int = 2,
    torque_nm: float = DEFAULT_TORQUE_NM,
    material: Material = MARAGING_300,
) -> dict[str, Any]:
    """Stiffness and peak von Mises of ``p`` in 3-D (half plate, ``layers`` tetrahedral layers)
    beside the 2-D plane-stress model on the same triangles; JSON-ready."""
    sm = mesh_design(p.validate(), mesh_mm, order=1)
    out = solve_solid_mesh(sm, p.thickness_mm, layers, torque_nm, material)
    return {"family": p.family, "params": p.to_dict(), **out}


def solve_solid_mesh(
    sm: SpringMesh,
    thickness_mm: float,
    layers: int = 2,
    torque_nm: float = DEFAULT_TORQUE_NM,
    material: Material = MARAGING_300,
) -> dict[str, Any]:
    """:func:`solve_solid` on a straight-sided triangulation ``sm`` (order-1 mesh)."""
    skfem = require("skfem", "spring")

    if layers < 1:
        raise ParameterError(f"layers must be >= 1, got {layers}")
    t0 = time.perf_counter()
    plane = solve_mesh(sm, thickness_mm, torque_nm, material).result
    t_2d = time.perf_counter() - t0
    a, r_out, t = sm.fixed_radius_mm, sm.loaded_radius_mm, thickness_mm
    pts, tets = extrude_tets(sm.mesh.p, sm.mesh.t, np.linspace(0.0, t / 2.0, layers + 1))
    mesh = skfem.MeshTet1(pts, tets)
    element = skfem.ElementVector(skfem.ElementTetP2())
    scalar = skfem.CellBasis(mesh, skfem.ElementTetP2(), intorder=2)
    nu = material.poisson
    lam = material.youngs_mpa * nu / ((1 + nu) * (1 - 2 * nu))  # 3-D Lamé λ (not plane stress)
    mu = material.shear_mpa
    # P2 gradients are linear on straight tetrahedra: order 2 integrates the stiffness exactly.
    K = isotropic_stiffness(scalar, lam, mu)
    t_assemble = time.perf_counter() - t0 - t_2d

    r_f = np.linalg.norm(mesh.p[:2, mesh.facets], axis=0)
    z_f = mesh.p[2, mesh.facets]
    bf = mesh.boundary_facets()
    tol = 1e-6 * r_out + 1e-9
    bore = bf[np.all(np.abs(r_f[:, bf] - a) < tol, axis=0)]
    rim = bf[np.all(np.abs(r_f[:, bf] - r_out) < tol, axis=0)]
    mid = bf[np.all(np.abs(z_f[:, bf]) < 1e-9, axis=0)]
    rim_basis = skfem.FacetBasis(mesh, element, facets=rim, intorder=4)
    tau = 1000.0 * torque_nm / (2 * math.pi * r_out**2 * t)

    @skfem.LinearForm
    def traction(v: Any, w: Any) -> Any:
        r = np.sqrt(w.x[0] ** 2 + w.x[1] ** 2)
        return tau * (-w.x[1] * v[0] + w.x[0] * v[1]) / r

    # vector dof 3s + i is component i of scalar dof s (as in scikit-fem's ElementVector)
    on_bore, on_mid = scalar.get_dofs(bore).all(), scalar.get_dofs(mid).all()
    fixed = np.unique(np.concatenate([3 * on_bore, 3 * on_bore + 1, 3 * on_mid + 2]))
    u = _solve_spd(K, traction.assemble(rim_basis), fixed)
    t_solve = time.perf_counter() - t0 - t_2d - t_assemble

    @skfem.Functional
    def tangential(w: Any) -> Any:
        r = np.sqrt(w.x[0] ** 2 + w.x[1] ** 2)
        return (-w.x[1] * w["u"][0] + w.x[0] * w["u"][1]) / r

    area = 2 * math.pi * r_out * t / 2.0
    theta = float(tangential.assemble(rim_basis, u=rim_basis.interpolate(u))) / (area * r_out)
    k3 = torque_nm / theta * math.pi / 180.0
    verts = np.array([[0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]])
    nodal = skfem.CellBasis(mesh, element, quadrature=(verts, np.full(4, 1.0 / 24.0)))
    vm = _vm3(nodal.interpolate(u).grad, lam, mu)  # (n_elem, 4)
    total, count = np.zeros(mesh.p.shape[1]), np.zeros(mesh.p.shape[1])
    np.add.at(total, mesh.t.T.ravel(), vm.ravel())
    np.add.at(count, mesh.t.T.ravel(), 1.0)
    vm_v = total / np.maximum(count, 1.0)
    i = int(np.argmax(vm_v))
    return {
        "mesh_mm": sm.mesh_mm,
        "layers_half_thickness": layers,
        "dofs_3d": 3 * int(scalar.N),
        "dofs_2d": plane.dofs,
        "stiffness_2d_nm_per_deg": plane.stiffness_nm_per_deg,
        "stiffness_3d_nm_per_deg": k3,
        "stiffness_ratio_3d_2d": k3 / plane.stiffness_nm_per_deg,
        "max_von_mises_2d_mpa": plane.max_von_mises_mpa,
        "max_von_mises_3d_mpa": float(vm_v[i]),
        "stress_ratio_3d_2d": float(vm_v[i]) / plane.max_von_mises_mpa,
        "max_von_mises_3d_z_mm": float(mesh.p[2, i]),
        "max_von_mises_3d_xy_mm": [float(mesh.p[0, i]), float(mesh.p[1, i])],
        "max_von_mises_2d_xy_mm": list(plane.max_von_mises_xy_mm),
        "seconds_2d": t_2d,
        "seconds_3d": time.perf_counter() - t0 - t_2d,
        "seconds_3d_assembly": t_assemble,
        "seconds_3d_solve": t_solve,
        "solver": "sparse LU (SuperLU, symmetric minimum-degree ordering)",
    }

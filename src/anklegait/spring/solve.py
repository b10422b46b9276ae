"""P2 plane-stress linear elasticity with scikit-fem: stiffness, von Mises, safety factor.

Units are mm, N and MPa throughout (torques in N·mm inside, Nm at the interface). The bore is
fixed; the torque acts as a uniform tangential traction τ = T / (2π R² t) on the outer edge of
radius R (a deformable ring, as a moment load on a face). The rotation conjugate to that load
is θ = ∫ u_t ds / (2π R²), and the stiffness is T / θ.

A mesh of one 1/n sector (``SpringMesh.copies`` n, spiral arms) is solved with cyclic
symmetry: every slave-cut degree of freedom is the master-cut one turned by 2π/n
(u_s = R u_m), eliminated by u = T u_r before the solve; the sector carries T/n and turns as
the whole spring does.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from anklegait._extras import require
from anklegait.spring.material import MARAGING_300, Material
from anklegait.spring.mesh import SpringMesh, mesh_design
from anklegait.spring.params import InvalidSpringError, SpringParams
from anklegait.spring.spiral import SpiralParams

#: Default mesh size (mm); with the root refinement the stiffness is converged to < 0.1 % and
#: the peak stress to about 1.5 % (see docs/spring.md and ``anklegait spring convergence``).
DEFAULT_MESH_MM = 0.5
DEFAULT_TORQUE_NM = 20.0
#: Reference-triangle P2 nodes: vertices then mid-edges (where stresses are sampled).
_P2_NODES = np.array([[0.0, 1.0, 0.0, 0.5, 0.5, 0.0], [0.0, 0.0, 1.0, 0.0, 0.5, 0.5]])


@dataclass(frozen=True)
class SpringResult:
    """Metrics of one evaluation (JSON-ready through :meth:`to_dict`)."""

    stiffness_nm_per_deg: float
    stiffness_nm_per_rad: float
    rotation_deg: float
    max_von_mises_mpa: float
    max_von_mises_xy_mm: tuple[float, float]
    max_von_mises_radius_mm: float
    safety_factor: float
    torque_nm: float
    thickness_mm: float
    mesh_mm: float
    dofs: int
    elements: int
    mesh_seconds: float
    solve_seconds: float
    seconds: float

    def to_dict(self) -> dict[str, Any]:
        """Plain dict (tuples become lists)."""
        out = asdict(self)
        out["max_von_mises_xy_mm"] = list(self.max_von_mises_xy_mm)
        return out


@dataclass
class Solution:
    """A solved field for pictures: the mesh, displacement and vertex-averaged von Mises."""

    mesh: Any
    u: np.ndarray  # every P2 degree of freedom (mm)
    displacement_mm: np.ndarray  # (2, n_vertices)
    von_mises_mpa: np.ndarray  # (n_vertices,)
    result: SpringResult


def isotropic_stiffness(scalar_basis: Any, lam: float, mu: float) -> Any:
    """Stiffness matrix of isotropic linear elasticity (Lamé ``lam``, ``mu`` in MPa) for a vector
    field whose components each live on ``scalar_basis`` (2-D or 3-D).

    Vectorised over elements, one einsum per term, instead of scikit-fem's Python loop over the
    local pairs (144 for P2 triangles, 900 for P2 tetrahedra). Degrees of freedom are numbered as
    scikit-fem's ``ElementVector`` numbers them: component i of scalar dof s is ``dim·s + i``."""
    from scipy.sparse import coo_matrix

    nloc = len(scalar_basis.basis)
    g = np.stack([scalar_basis.basis[a][0].grad for a in range(nloc)])  # (a, dim, e, q)
    dim = g.shape[1]
    gw = g * scalar_basis.dx[None, None]
    ke = lam * np.einsum("aieq,bjeq->eaibj", gw, g, optimize=True)
    ke += mu * np.einsum("ajeq,bieq->eaibj", gw, g, optimize=True)
    dot = mu * np.einsum("akeq,bkeq->eab", gw, g, optimize=True)
    for i in range(dim):
        ke[:, :, i, :, i] += dot
    n = dim * nloc
    dofs = (dim * scalar_basis.element_dofs.T[:, :, None] + np.arange(dim)).reshape(-1, n)
    rows = np.repeat(dofs, n, axis=1).ravel()
    cols = np.tile(dofs, (1, n)).ravel()
    size = dim * scalar_basis.N
    return coo_matrix((ke.ravel(), (rows, cols)), shape=(size, size)).tocsr()


def elasticity_matrix(basis: Any, material: Material) -> Any:
    """Stiffness matrix (per mm thickness) with the plane-stress Lamé parameters, for the
    vector P2 ``basis`` (assembled on its scalar component's basis and quadrature)."""
    skfem = require("skfem", "spring")
    scalar = basis.with_element(skfem.ElementTriP2())
    return isotropic_stiffness(scalar, material.lame_plane_stress_mpa, material.shear_mpa)


def _facets_at_angle(mesh: Any, angle: float, tol: float = 1e-7) -> np.ndarray:
    """Boundary facets whose two vertices lie on the ray at ``angle`` (rad) from +x."""
    bf = mesh.boundary_facets()
    xy = mesh.p[:, mesh.facets[:, bf]]  # (2, 2 vertices, n)
    off = np.abs(np.remainder(np.arctan2(xy[1], xy[0]) - angle + math.pi, 2 * math.pi) - math.pi)
    return np.asarray(bf[np.all(off < tol, axis=0)])


def _cut_dofs(sm: SpringMesh, scalar: Any, turn: float) -> np.ndarray:
    """Scalar dofs on every cut of ``sm`` turned by ``turn`` (rad; each listed once)."""
    dofs = [scalar.get_dofs(_facets_at_angle(sm.mesh, a + turn)).all() for a in sm.cut_angles_rad]
    return np.unique(np.concatenate(dofs)).astype(np.int64)


def cyclic_map(sm: SpringMesh, basis: Any) -> tuple[Any, np.ndarray]:
    """T (n_dofs × n_kept) with u = T u_r for a cyclic-symmetric sector, and the kept dofs.

    Slave-cut nodes are matched to master-cut nodes turned by one pitch (to 1e-6 mm);
    component i of scalar dof s is 2s + i, as :func:`isotropic_stiffness` numbers them."""
    from scipy.sparse import coo_matrix
    from scipy.spatial import cKDTree

    skfem = require("skfem", "spring")
    scalar = basis.with_element(skfem.ElementTriP2())
    beta = 2.0 * math.pi / sm.copies
    c, s = math.cos(beta), math.sin(beta)
    rot = np.array([[c, -s], [s, c]])
    m = _cut_dofs(sm, scalar, 0.0)
    sl = _cut_dofs(sm, scalar, beta)
    matched = m.size > 0 and m.size == sl.size
    if matched:
        dist, idx = cKDTree(scalar.doflocs[:, sl].T).query((rot @ scalar.doflocs[:, m]).T)
        matched = float(np.max(dist)) <= 1e-6
    if not matched:
        raise RuntimeError(
            f"cyclic cut at {np.degrees(sm.cut_angles_rad).round(3).tolist()} deg: {m.size} "
            f"master and {sl.size} slave nodes do not match under the rotation"
        )
    sl = sl[idx]
    n = 2 * scalar.N
    is_slave = np.zeros(n, dtype=bool)
    is_slave[2 * sl] = is_slave[2 * sl + 1] = True
    kept = np.flatnonzero(~is_slave)
    col = np.full(n, -1)
    col[kept] = np.arange(kept.size)
    rows = [kept]
    cols = [np.arange(kept.size)]
    vals = [np.ones(kept.size)]
    for i in range(2):
        for j in range(2):
            rows.append(2 * sl + i)
            cols.append(col[2 * m + j])
            vals.append(np.full(sl.size, rot[i, j]))
    T = coo_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, kept.size)
    ).tocsr()
    return T, kept


def _solve_spd(K: Any, f: np.ndarray, fixed: np.ndarray) -> np.ndarray:
    """Sparse LU of the condensed symmetric system with a symmetric (A+Aᵀ) ordering."""
    skfem = require("skfem", "spring")
    from scipy.sparse.linalg import splu

    A, b, x, interior = skfem.condense(K, f, D=fixed)
    lu = splu(A.tocsc(), permc_spec="MMD_AT_PLUS_A", options={"SymmetricMode": True})
    x = np.asarray(x, dtype=float).copy()
    x[interior] = lu.solve(np.asarray(b, dtype=float))
    return x


def _stresses(mesh: Any, element: Any, u: np.ndarray, material: Material) -> np.ndarray:
    """von Mises (MPa) at every element's six P2 nodes, shape (n_elements, 6)."""
    skfem = require("skfem", "spring")
    weights = np.full(_P2_NODES.shape[1], 1.0 / 12.0)
    nodal = skfem.CellBasis(mesh, element, quadrature=(_P2_NODES, weights))
    g = nodal.interpolate(u).grad  # (2, 2, n_elem, 6)
    exx, eyy, exy = g[0, 0], g[1, 1], 0.5 * (g[0, 1] + g[1, 0])
    lam, mu = material.lame_plane_stress_mpa, material.shear_mpa
    sxx = lam * (exx + eyy) + 2 * mu * exx
    syy = lam * (exx + eyy) + 2 * mu * eyy
    sxy = 2 * mu * exy
    vm = np.sqrt(sxx**2 - sxx * syy + syy**2 + 3.0 * sxy**2)
    return np.asarray(vm)


def _vertex_average(mesh: Any, vm: np.ndarray) -> np.ndarray:
    """Average element-vertex values at the mesh vertices (as FE packages report)."""
    n_vert = int(mesh.t.max()) + 1
    total = np.zeros(n_vert)
    count = np.zeros(n_vert)
    np.add.at(total, mesh.t.ravel(), vm[:, :3].T.ravel())
    np.add.at(count, mesh.t.ravel(), 1.0)
    return total / count


def solve_mesh(
    sm: SpringMesh,
    thickness_mm: float,
    torque_nm: float = DEFAULT_TORQUE_NM,
    material: Material = MARAGING_300,
) -> Solution:
    """Solve the fixed-bore, torqued-rim problem on ``sm``."""
    skfem = require("skfem", "spring")
    t0 = time.perf_counter()
    element = skfem.ElementVector(skfem.ElementTriP2())
    basis = skfem.CellBasis(sm.mesh, element, intorder=4)
    rim = skfem.FacetBasis(sm.mesh, element, facets=sm.loaded_facets, intorder=4)
    radius = sm.loaded_radius_mm
    torque_nmm = 1000.0 * torque_nm
    tau = torque_nmm / (2.0 * math.pi * radius**2 * thickness_mm)

    @skfem.LinearForm
    def traction(v: Any, w: Any) -> Any:
        r = np.sqrt(w.x[0] ** 2 + w.x[1] ** 2)
        return tau * (-w.x[1] * v[0] + w.x[0] * v[1]) / r

    K = elasticity_matrix(basis, material)
    f = traction.assemble(rim)
    fixed = basis.get_dofs(sm.fixed_facets).all()
    if sm.copies > 1:
        T, kept = cyclic_map(sm, basis)
        fixed_r = np.flatnonzero(np.isin(kept, fixed))
        u = T @ _solve_spd((T.T @ K @ T).tocsr(), T.T @ f, fixed_r)
    else:
        u = _solve_spd(K, f, fixed)

    @skfem.Functional
    def tangential(w: Any) -> Any:
        r = np.sqrt(w.x[0] ** 2 + w.x[1] ** 2)
        return (-w.x[1] * w["u"][0] + w.x[0] * w["u"][1]) / r

    arc = 2.0 * math.pi * radius**2 / sm.copies
    theta = float(tangential.assemble(rim, u=rim.interpolate(u))) / arc
    vm_nodes = _stresses(sm.mesh, element, u, material)
    vm_vertex = _vertex_average(sm.mesh, vm_nodes)
    i_max = int(np.argmax(vm_vertex))
    xy = sm.mesh.p[:, i_max]
    solve_s = time.perf_counter() - t0
    k_rad = torque_nm / theta
    result = SpringResult(
        stiffness_nm_per_deg=k_rad * math.pi / 180.0,
        stiffness_nm_per_rad=k_rad,
        rotation_deg=math.degrees(theta),
        max_von_mises_mpa=float(vm_vertex[i_max]),
        max_von_mises_xy_mm=(float(xy[0]), float(xy[1])),
        max_von_mises_radius_mm=float(np.hypot(*xy)),
        safety_factor=material.yield_mpa / float(vm_vertex[i_max]),
        torque_nm=torque_nm,
        thickness_mm=thickness_mm,
        mesh_mm=sm.mesh_mm,
        dofs=int(basis.N),
        elements=int(sm.mesh.t.shape[1]),
        mesh_seconds=sm.seconds,
        solve_seconds=solve_s,
        seconds=sm.seconds + solve_s,
    )
    return Solution(sm.mesh, u, np.asarray(u[basis.nodal_dofs]), vm_vertex, result)


Design = SpringParams | SpiralParams
#: The geometry class of each family name (``family`` in jobs, rows and JSON); the search's
#: view of the families is :data:`anklegait.spring.families.FAMILIES`.
PARAMS_TYPES: dict[str, type[SpringParams] | type[SpiralParams]] = {
    cls.family: cls for cls in (SpringParams, SpiralParams)
}


def design_from_dict(params: dict[str, Any], family: str = SpringParams.family) -> Design:
    """The parameter set of ``family`` from its ``to_dict()`` (not validated)."""
    if family not in PARAMS_TYPES:
        raise InvalidSpringError(f"family: must be one of {sorted(PARAMS_TYPES)}, got {family!r}")
    return PARAMS_TYPES[family](**params)


def evaluate(
    p: Design,
    mesh_mm: float = DEFAULT_MESH_MM,
    torque_nm: float = DEFAULT_TORQUE_NM,
    material: Material = MARAGING_300,
    sector: bool = False,
) -> Solution:
    """Mesh, solve and post-process one design of either family (validated before meshing).

    ``sector``: solve a spiral design on one cyclic-symmetric sector (n_arms× fewer unknowns,
    same stiffness and stress; the returned mesh is that sector, so pictures want False)."""
    p.validate()
    sm = mesh_design(p, mesh_mm, sector=sector)
    return solve_mesh(sm, p.thickness_mm, torque_nm, material)


def plate_area_mm2(mesh: Any) -> float:
    """Plate area (mm²) integrated on the curved P2 mesh."""
    skfem = require("skfem", "spring")
    basis = skfem.CellBasis(mesh, skfem.ElementTriP2(), intorder=2)
    one = skfem.Functional(lambda w: 1.0 + 0.0 * w.x[0])
    return float(one.assemble(basis))


def evaluate_job(job: dict[str, Any]) -> dict[str, Any]:
    """The one picklable evaluation job (``parallel_map`` worker) of the study and the search.

    ``job``: ``{"params": {...}, "family": "hairpin"|"spiral", "mesh_mm", "torque_nm"}`` and
    optionally ``"sector"`` (default True: a spiral design is solved on one symmetric sector).
    Returns the parameters, the family, every :class:`SpringResult` field and the plate area;
    a mesh or solve failure comes back as ``{"params", "family", "failed": reason}``."""
    family = job.get("family", SpringParams.family)
    p = design_from_dict(job["params"], family)
    mesh_mm = job.get("mesh_mm", DEFAULT_MESH_MM)
    try:
        p.validate()
        sm = mesh_design(p, mesh_mm, sector=job.get("sector", True))
        res = solve_mesh(sm, p.thickness_mm, job.get("torque_nm", DEFAULT_TORQUE_NM)).result
        area = sm.copies * plate_area_mm2(sm.mesh)
    except Exception as exc:  # a failed mesh/solve is counted by the caller, not fatal here
        return {"params": p.to_dict(), "family": family, "failed": f"{type(exc).__name__}: {exc}"}
    return {"params": p.to_dict(), "family": family, **res.to_dict(), "area_mm2": area}

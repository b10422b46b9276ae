"""A third spring family: the hollow torsion bar with splined heads, solved by axisymmetric FEA.

A body of revolution twisted about its axis has one displacement, the circumferential
``u_θ = r·ψ(r, z)`` (Michell's solution: the exact 3-D linear elasticity of the part, no
plane-stress or thin-plate idealisation). ψ (rad) minimises the strain energy
``U = ½ ∫ G r² |∇ψ|² dV = π G ∫ r³ |∇ψ|² dr dz``, so the FEA is the weighted Laplace problem
``div(r³ ∇ψ) = 0`` on the part's (r, z) profile with P2 triangles (scikit-fem), ψ = 0 on one
head's splined surface and ψ = θ on the other's. Then the torque is ``T = 2U/θ``, the shear
stresses are ``τ_rθ = G r ∂ψ/∂r`` and ``τ_zθ = G r ∂ψ/∂z`` and von Mises is ``√3 |τ|``.

The profile (mm): a uniform tube of outer radius ``bar_radius_mm`` and length ``length_mm``,
quarter-circle fillets of ``fillet_mm`` into two heads of radius ``bar + fillet + shoulder``
and ``head_length_mm`` each, a bore of ``bore_radius_mm`` through it all (0: solid). The heads
carry the torque on their outer (splined) surface, clamped there. A planar spring's stress
peaks at its arms' roots and bends; a torsion bar's is nearly uniform along the tube, which is
why it stores more energy per gram (``docs/spring.md``, "Torsion bar").
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass
from typing import Any, ClassVar

import numpy as np

from anklegait._checks import check_positive
from anklegait._extras import require
from anklegait.spring.material import MARAGING_300, Material
from anklegait.spring.mesh import gmsh_session, size_near_curves, to_skfem
from anklegait.spring.params import InvalidSpringError

#: The thinnest wall (mm) a bored bar may have (gun drilling and heat treatment).
MIN_WALL_MM = 0.5
#: Mesh size at the fillets as a fraction of the fillet radius.
FILLET_FRACTION = 0.12


@dataclass(frozen=True)
class TorsionBarParams:
    """One torsion bar (mm): tube radius, bore, uniform length, fillet, head length and the
    head's radial shoulder beyond the fillet."""

    bar_radius_mm: float
    bore_radius_mm: float
    length_mm: float
    fillet_mm: float
    head_length_mm: float
    shoulder_mm: float = 0.5
    family: ClassVar[str] = "torsion"

    def __post_init__(self) -> None:
        check_positive(self, allow_zero=("bore_radius_mm",), error=InvalidSpringError,
                       numbers_only=True)  # fmt: skip
        if self.bore_radius_mm > self.bar_radius_mm - MIN_WALL_MM:
            raise InvalidSpringError(
                f"TorsionBarParams.bore_radius_mm: must leave a {MIN_WALL_MM} mm wall inside "
                f"bar_radius_mm={self.bar_radius_mm}, got {self.bore_radius_mm}"
            )

    @property
    def head_radius_mm(self) -> float:
        """Outer radius of the heads (mm)."""
        return self.bar_radius_mm + self.fillet_mm + self.shoulder_mm

    @property
    def outer_diameter_mm(self) -> float:
        """The part's largest diameter (mm): the heads'."""
        return 2.0 * self.head_radius_mm

    @property
    def axial_length_mm(self) -> float:
        """The part's length on the axis (mm): heads, fillets and tube."""
        return 2.0 * (self.head_length_mm + self.fillet_mm) + self.length_mm

    def volume_mm3(self) -> float:
        """Exact volume (mm³): cylinders plus the two fillet rings (Pappus's theorem)."""
        ri, ro, rf = self.bore_radius_mm, self.bar_radius_mm, self.fillet_mm
        rh = self.head_radius_mm
        heads = 2.0 * math.pi * (rh**2 - ri**2) * self.head_length_mm
        tube = math.pi * (ro**2 - ri**2) * (self.length_mm + 2.0 * rf)
        # the fillet ring: the square rf × rf beside the tube minus the quarter disc, revolved
        centroid_r = ro + rf - 4.0 * rf / (3.0 * math.pi)  # of the quarter disc about its centre
        quarter = math.pi * rf**2 / 4.0
        square = rf**2
        ring = 2.0 * math.pi * (square * (ro + 0.5 * rf) - quarter * centroid_r)
        return heads + tube + 2.0 * ring

    def mass_g(self, m: Material = MARAGING_300) -> float:
        """Mass (g)."""
        return self.volume_mm3() * m.density_g_cm3 / 1000.0

    def to_dict(self) -> dict[str, float]:
        """The fields (mm)."""
        return asdict(self)


@dataclass
class TorsionMesh:
    """The profile's P2 mesh (x = r, y = z, mm) and the two heads' clamped facets."""

    mesh: Any  # skfem.MeshTri2
    fixed_facets: np.ndarray
    turned_facets: np.ndarray
    mesh_mm: float
    seconds: float


def _profile(occ: Any, p: TorsionBarParams) -> int:
    """The (r, z) profile as one OCC plane surface (counter-clockwise)."""
    ri, ro, rf, rh, h = (p.bore_radius_mm, p.bar_radius_mm, p.fillet_mm, p.head_radius_mm,
                         p.head_length_mm)  # fmt: skip
    z1, z2, top = h + rf, h + rf + p.length_mm, p.axial_length_mm
    pts = [(ri, 0.0), (rh, 0.0), (rh, h), (ro + rf, h), (ro, z1), (ro, z2), (ro + rf, top - h),
           (rh, top - h), (rh, top), (ri, top)]  # fmt: skip
    tag = [occ.addPoint(x, y, 0.0) for x, y in pts]
    c1, c2 = occ.addPoint(ro + rf, z1, 0.0), occ.addPoint(ro + rf, z2, 0.0)
    lines = [occ.addLine(tag[0], tag[1]), occ.addLine(tag[1], tag[2]), occ.addLine(tag[2], tag[3]),
             occ.addCircleArc(tag[3], c1, tag[4]), occ.addLine(tag[4], tag[5]),
             occ.addCircleArc(tag[5], c2, tag[6]), occ.addLine(tag[6], tag[7]),
             occ.addLine(tag[7], tag[8]), occ.addLine(tag[8], tag[9]),
             occ.addLine(tag[9], tag[0])]  # fmt: skip
    return int(occ.addPlaneSurface([occ.addCurveLoop(lines)]))


def _fillet_field(gmsh: Any, p: TorsionBarParams, mesh_mm: float) -> None:
    """Mesh size ``FILLET_FRACTION × fillet`` at the fillets, growing to ``mesh_mm``."""
    near = min(mesh_mm, FILLET_FRACTION * p.fillet_mm)
    arcs = [abs(c) for d, c in gmsh.model.getEntities(1)
            if gmsh.model.getType(d, c) == "Circle"]  # fmt: skip
    rf = p.fillet_mm
    size_near_curves(gmsh, arcs, near, mesh_mm, 0.5 * rf, 0.5 * rf + 4.0 * mesh_mm, 40)


def mesh_torsion_bar(p: TorsionBarParams, mesh_mm: float) -> TorsionMesh:
    """P2 triangles (curved fillets) of ``p``'s profile, ``mesh_mm`` away from the fillets."""
    t0 = time.perf_counter()
    with gmsh_session("torsion_bar") as gmsh:
        surface = _profile(gmsh.model.occ, p)
        gmsh.model.occ.synchronize()
        _fillet_field(gmsh, p, mesh_mm)
        opt = gmsh.option
        for name, value in (("Mesh.MeshSizeMax", mesh_mm), ("Mesh.MeshSizeFromPoints", 0),
                            ("Mesh.MeshSizeFromCurvature", 0),
                            ("Mesh.MeshSizeExtendFromBoundary", 0), ("Mesh.ElementOrder", 2),
                            ("Mesh.SecondOrderLinear", 0)):  # fmt: skip
            opt.setNumber(name, value)
        gmsh.model.mesh.generate(2)
        tags, xyz, _ = gmsh.model.mesh.getNodes(2, surface, includeBoundary=True)
        _, _, conn = gmsh.model.mesh.getElements(2, surface)
    perm = np.argsort(tags)
    idx = perm[np.searchsorted(tags[perm], np.asarray(conn[0]).reshape(-1, 6))]
    mesh = to_skfem(np.asarray(xyz).reshape(-1, 3)[:, :2], idx)
    fixed, turned = head_facets(mesh, p.head_radius_mm, p.head_length_mm, p.axial_length_mm)
    return TorsionMesh(mesh, fixed, turned, mesh_mm, time.perf_counter() - t0)


def head_facets(
    mesh: Any, head_radius_mm: float, head_length_mm: float, top_mm: float
) -> tuple[np.ndarray, np.ndarray]:
    """Boundary facets on the heads' splined surfaces (r = head radius): the lower head's and
    the upper head's."""
    bf = mesh.boundary_facets()
    xy = mesh.p[:, mesh.facets[:, bf]]  # (2, 2, n)
    tol = 1e-6 * head_radius_mm + 1e-9
    on = np.all(np.abs(xy[0] - head_radius_mm) < tol, axis=0)
    zmid = xy[1].mean(axis=0)
    lower = on & (zmid < head_length_mm + tol)
    upper = on & (zmid > top_mm - head_length_mm - tol)
    if not lower.any() or not upper.any():
        raise RuntimeError("torsion bar: no facets found on a head's splined surface")
    return np.asarray(bf[lower]), np.asarray(bf[upper])


@dataclass(frozen=True)
class TorsionSolution:
    """The twisted bar: stiffness (Nm/°), peak von Mises per Nm (MPa/Nm) and where it sits
    (r, z mm), the mesh's volume (mm³) and size."""

    stiffness_nm_per_deg: float
    mpa_per_nm: float
    peak_at_mm: tuple[float, float]
    volume_mm3: float
    n_elements: int
    mesh_mm: float
    seconds: float

    def to_dict(self) -> dict[str, Any]:
        """The fields."""
        return asdict(self)


def stiffness_matrix(basis: Any, g_mpa: float) -> Any:
    """The strain energy's matrix, 2π G ∫ r³ ∇ψ·∇v dr dz (N·mm per rad²)."""
    skfem = require("skfem", "spring")

    @skfem.BilinearForm
    def energy(u: Any, v: Any, w: Any) -> Any:
        grad = u.grad[0] * v.grad[0] + u.grad[1] * v.grad[1]
        return 2.0 * math.pi * g_mpa * w.x[0] ** 3 * grad

    return energy.assemble(basis)


def solve_twist(
    mesh: Any, fixed_facets: np.ndarray, turned_facets: np.ndarray, m: Material = MARAGING_300
) -> TorsionSolution:
    """Turn ``turned_facets`` by 1 rad against ``fixed_facets`` on the (r, z) ``mesh`` (P2)."""
    skfem = require("skfem", "spring")
    t0 = time.perf_counter()
    basis, psi, torque_nmm = _twisted(mesh, fixed_facets, turned_facets, m)

    @skfem.Functional
    def volume(w: Any) -> Any:
        return 2.0 * math.pi * w.x[0]

    vm, where = _peak_von_mises(mesh, psi, m.shear_mpa)
    return TorsionSolution(
        stiffness_nm_per_deg=torque_nmm / 1000.0 * math.pi / 180.0,
        mpa_per_nm=vm / (torque_nmm / 1000.0),
        peak_at_mm=where,
        volume_mm3=float(volume.assemble(basis)),
        n_elements=int(mesh.t.shape[1]),
        mesh_mm=float("nan"),
        seconds=time.perf_counter() - t0,
    )


def von_mises_at_vertices(mesh: Any, psi: np.ndarray, g_mpa: float) -> np.ndarray:
    """Vertex-averaged von Mises (MPa) of the twist ``psi`` (rad per unit of twist)."""
    skfem = require("skfem", "spring")
    corners = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    nodal = skfem.CellBasis(mesh, skfem.ElementTriP2(), quadrature=(corners, np.full(3, 1 / 6)))
    grad = nodal.interpolate(psi).grad  # (2, n_elem, 3)
    r = np.asarray(nodal.global_coordinates())[0]
    vm = math.sqrt(3.0) * g_mpa * r * np.sqrt(grad[0] ** 2 + grad[1] ** 2)
    n_vert = int(mesh.t.max()) + 1
    total, count = np.zeros(n_vert), np.zeros(n_vert)
    np.add.at(total, mesh.t.T.ravel(), vm.ravel())
    np.add.at(count, mesh.t.T.ravel(), 1.0)
    return np.asarray(total / np.maximum(count, 1.0))


def _twisted(
    mesh: Any, fixed_facets: np.ndarray, turned_facets: np.ndarray, m: Material
) -> tuple[Any, np.ndarray, float]:
    """The P2 basis on ``mesh``, ψ (rad) with the turned facets at 1 rad and the torque it
    takes (N·mm): 2U/θ."""
    skfem = require("skfem", "spring")
    basis = skfem.CellBasis(mesh, skfem.ElementTriP2(), intorder=6)
    K = stiffness_matrix(basis, m.shear_mpa)
    fixed = basis.get_dofs(fixed_facets).all()
    turned = basis.get_dofs(turned_facets).all()
    x = np.zeros(basis.N)
    x[turned] = 1.0
    psi = skfem.solve(*skfem.condense(K, x=x, D=np.concatenate([fixed, turned])))
    return basis, np.asarray(psi), float(psi @ (K @ psi))


def stress_field(
    p: TorsionBarParams, torque_nm: float, mesh_mm: float, m: Material = MARAGING_300
) -> tuple[Any, np.ndarray]:
    """The mesh of ``p`` and its vertex-averaged von Mises (MPa) at ``torque_nm`` (for the
    drawing: :mod:`.torsion_draw`)."""
    tm = mesh_torsion_bar(p, mesh_mm)
    _, psi, torque_nmm = _twisted(tm.mesh, tm.fixed_facets, tm.turned_facets, m)
    vm = von_mises_at_vertices(tm.mesh, psi, m.shear_mpa) * (1000.0 * torque_nm / torque_nmm)
    return tm.mesh, vm


def _peak_von_mises(mesh: Any, psi: np.ndarray, g_mpa: float) -> tuple[float, tuple[float, float]]:
    """The largest vertex-averaged von Mises (MPa at 1 rad) and its (r, z) (mm)."""
    avg = von_mises_at_vertices(mesh, psi, g_mpa)
    i = int(np.argmax(avg))
    return float(avg[i]), (float(mesh.p[0, i]), float(mesh.p[1, i]))


def evaluate_torsion_bar(
    p: TorsionBarParams, mesh_mm: float, m: Material = MARAGING_300
) -> TorsionSolution:
    """Mesh and solve ``p`` (``mesh_mm`` away from the fillets)."""
    tm = mesh_torsion_bar(p, mesh_mm)
    sol = solve_twist(tm.mesh, tm.fixed_facets, tm.turned_facets, m)
    return TorsionSolution(**{**sol.to_dict(), "mesh_mm": mesh_mm,
                              "seconds": sol.seconds + tm.seconds})  # fmt: skip

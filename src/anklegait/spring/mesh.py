"""gmsh meshing (OpenCASCADE kernel) into second-order triangles, converted for scikit-fem.

gmsh is not re-entrant: one model at a time per process, guarded by a lock, initialised and
finalised around each mesh with its terminal output off. Root fillets are made by extruding
the fused plane region, filleting the vertical edges at the root corners and keeping the
bottom face; the mesh is refined near those fillets, where the stress peaks.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

import numpy as np

from anklegait._extras import require
from anklegait.spring.geometry import Layout, Sector, layout
from anklegait.spring.params import SpringParams

_LOCK = threading.Lock()
#: Mesh size near the root fillets, as a fraction of the nominal mesh size.
ROOT_REFINEMENT = 0.2
#: ... but never coarser than the fillet radius divided by this.
FILLET_DIVISIONS = 5.0


@dataclass
class SpringMesh:
    """A P2-ready mesh plus the facet sets carrying the boundary conditions."""

    mesh: Any  # skfem.MeshTri2
    fixed_facets: np.ndarray  # the bore (fixed support)
    loaded_facets: np.ndarray  # the outer edge (torque)
    fixed_radius_mm: float
    loaded_radius_mm: float
    mesh_mm: float
    seconds: float


@contextmanager
def gmsh_session(name: str) -> Iterator[Any]:
    """Initialise gmsh quietly with one model ``name``; always finalise."""
    gmsh = require("gmsh", "spring")
    with _LOCK:
        gmsh.initialize(readConfigFiles=False, interruptible=False)
        try:
            gmsh.option.setNumber("General.Terminal", 0)
            gmsh.option.setNumber("General.Verbosity", 0)
            gmsh.model.add(name)
            yield gmsh
        finally:
            gmsh.finalize()


def _sector(occ: Any, s: Sector) -> int:
    """An annular sector as an OCC plane surface (arcs split below 90° each)."""
    n = max(1, math.ceil((s.a1 - s.a0) / (math.pi / 2) - 1e-9))
    angles = np.linspace(s.a0, s.a1, n + 1)
    centre = occ.addPoint(s.cx, s.cy, 0.0)

    def ring(r: float) -> list[int]:
        return [occ.addPoint(s.cx + r * math.cos(a), s.cy + r * math.sin(a), 0.0) for a in angles]

    outer, inner = ring(s.r_out), ring(s.r_in)
    curves = [occ.addCircleArc(outer[i], centre, outer[i + 1]) for i in range(n)]
    curves.append(occ.addLine(outer[-1], inner[-1]))
    curves += [occ.addCircleArc(inner[i + 1], centre, inner[i]) for i in reversed(range(n))]
    curves.append(occ.addLine(inner[0], outer[0]))
    surface = occ.addPlaneSurface([occ.addCurveLoop(curves)])
    occ.remove([(0, centre)])
    return int(surface)


def _annulus(occ: Any, r_in: float, r_out: float) -> list[tuple[int, int]]:
    big = occ.addDisk(0.0, 0.0, 0.0, r_out, r_out)
    hole = occ.addDisk(0.0, 0.0, 0.0, r_in, r_in)
    out, _ = occ.cut([(2, big)], [(2, hole)])
    return list(out)


def _filleted_face(gmsh: Any, lay: Layout, fillet_mm: float) -> int:
    """Fuse the pieces, fillet the root corners; return the plane surface tag."""
    occ = gmsh.model.occ
    rings = _annulus(occ, lay.bore_r, lay.hub_r) + _annulus(occ, lay.ring_in_r, lay.outer_r)
    fused, _ = occ.fuse(rings, [(2, _sector(occ, s)) for s in lay.pieces])
    if len(fused) != 1:
        raise RuntimeError(f"spring geometry did not fuse into one region ({len(fused)} parts)")
    volume = [t for d, t in occ.extrude(fused, 0.0, 0.0, 1.0) if d == 3]
    occ.synchronize()
    eps = 1e-4
    edges = []
    for x, y in lay.corners:
        box = gmsh.model.getEntitiesInBoundingBox(
            x - eps, y - eps, -eps, x + eps, y + eps, 1 + eps, 1
        )
        edges += [t for _, t in box]
    if len(edges) != len(lay.corners):
        raise RuntimeError(f"found {len(edges)} of {len(lay.corners)} root edges to fillet")
    occ.fillet(volume, edges, [fillet_mm], removeVolume=True)
    occ.synchronize()
    big = 10.0 * lay.outer_r
    bottom = [t for _, t in gmsh.model.getEntitiesInBoundingBox(-big, -big, -eps, big, big, eps, 2)]
    if len(bottom) != 1:
        raise RuntimeError(f"expected one bottom face after filleting, found {len(bottom)}")
    occ.remove(gmsh.model.getEntities(3))
    occ.remove([e for e in gmsh.model.getEntities(2) if e[1] != bottom[0]], recursive=True)
    occ.synchronize()
    return int(bottom[0])


def _refine_near(
    gmsh: Any,
    surface: int,
    points: Sequence[tuple[float, float]],
    size: float,
    near: float,
    radius: float,
) -> None:
    """Mesh size ``near`` within ``radius`` of the fillet curves, growing to ``size``."""
    curves = []
    for _, c in gmsh.model.getBoundary([(2, surface)], oriented=False):
        x0, y0, _, x1, y1, _ = gmsh.model.getBoundingBox(1, abs(c))
        cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
        if min(math.hypot(cx - x, cy - y) for x, y in points) < 2.0 * radius:
            curves.append(abs(c))
    field = gmsh.model.mesh.field
    dist = field.add("Distance")
    field.setNumbers(dist, "CurvesList", curves)
    field.setNumber(dist, "Sampling", 30)
    thr = field.add("Threshold")
    field.setNumber(thr, "InField", dist)
    field.setNumber(thr, "SizeMin", near)
    field.setNumber(thr, "SizeMax", size)
    field.setNumber(thr, "DistMin", 0.5 * radius)
    field.setNumber(thr, "DistMax", 0.5 * radius + 3.0 * size)
    field.setAsBackgroundMesh(thr)


def _generate(gmsh: Any, surface: int, mesh_mm: float) -> tuple[np.ndarray, np.ndarray]:
    """Second-order mesh of ``surface``: node xy (n, 2) and 6-node connectivity (m, 6)."""
    opt = gmsh.option
    opt.setNumber("Mesh.MeshSizeMax", mesh_mm)
    opt.setNumber("Mesh.MeshSizeFromPoints", 0)
    opt.setNumber("Mesh.MeshSizeFromCurvature", 0)
    opt.setNumber("Mesh.MeshSizeExtendFromBoundary", 0)
    opt.setNumber("Mesh.ElementOrder", 2)
    opt.setNumber("Mesh.SecondOrderLinear", 0)
    gmsh.model.mesh.generate(2)
    tags, xyz, _ = gmsh.model.mesh.getNodes(2, surface, includeBoundary=True)
    types, _, conn = gmsh.model.mesh.getElements(2, surface)
    if list(types) != [9]:
        raise RuntimeError(f"expected only 6-node triangles (type 9), got types {list(types)}")
    order = np.argsort(tags)
    idx = order[np.searchsorted(tags[order], np.asarray(conn[0]).reshape(-1, 6))]
    return np.asarray(xyz).reshape(-1, 3)[:, :2], idx


def to_skfem(xy: np.ndarray, tri6: np.ndarray) -> Any:
    """A scikit-fem ``MeshTri2`` from gmsh's 6-node triangles (curved edges kept)."""
    skfem = require("skfem", "spring")
    verts = np.unique(tri6[:, :3])
    renum = np.full(xy.shape[0], -1, dtype=np.int64)
    renum[verts] = np.arange(verts.size)
    m1 = skfem.MeshTri1(
        np.ascontiguousarray(xy[verts].T), np.ascontiguousarray(renum[tri6[:, :3]].T)
    )
    nv = verts.size
    a = renum[tri6[:, [0, 1, 2]]].ravel()
    b = renum[tri6[:, [1, 2, 0]]].ravel()
    mids = tri6[:, [3, 4, 5]].ravel()
    keys = np.minimum(a, b) * nv + np.maximum(a, b)
    keys, first = np.unique(keys, return_index=True)
    facets = m1.facets.astype(np.int64)
    fkeys = facets[0] * nv + facets[1]
    pos = np.searchsorted(keys, fkeys)
    if not np.array_equal(keys[pos], fkeys):
        raise RuntimeError("gmsh mid-edge nodes do not match the mesh edges")
    m2 = skfem.MeshTri2.from_mesh(m1)
    doflocs = m2.doflocs.copy()
    doflocs[:, nv:] = xy[mids[first[pos]]].T
    return skfem.MeshTri2(doflocs, np.ascontiguousarray(m2.t))


def _facets_on_circle(mesh: Any, radius: float) -> np.ndarray:
    """Boundary facets whose two vertices lie on the circle of ``radius`` about the origin."""
    bf = mesh.boundary_facets()
    r = np.linalg.norm(mesh.p[:, mesh.facets[:, bf]], axis=0)
    on = np.all(np.abs(r - radius) < 1e-6 * radius + 1e-9, axis=0)
    return np.asarray(bf[on])


def _finish(
    xy: np.ndarray, tri6: np.ndarray, r_fix: float, r_load: float, mesh_mm: float, t0: float
) -> SpringMesh:
    mesh = to_skfem(xy, tri6)
    fixed, loaded = _facets_on_circle(mesh, r_fix), _facets_on_circle(mesh, r_load)
    if fixed.size == 0 or loaded.size == 0:
        raise RuntimeError("no boundary facets found on the bore or the outer edge")
    return SpringMesh(mesh, fixed, loaded, r_fix, r_load, mesh_mm, time.perf_counter() - t0)


def mesh_spring(
    p: SpringParams, mesh_mm: float, root_refinement: float = ROOT_REFINEMENT
) -> SpringMesh:
    """Mesh the spring ``p`` with nominal size ``mesh_mm`` (finer near the root fillets)."""
    if not mesh_mm > 0:
        raise ValueError(f"mesh_mm must be > 0, got {mesh_mm}")
    t0 = time.perf_counter()
    lay = layout(p)
    with gmsh_session("spring") as gmsh:
        surface = _filleted_face(gmsh, lay, p.fillet_mm)
        near = min(mesh_mm * root_refinement, p.fillet_mm / FILLET_DIVISIONS)
        _refine_near(gmsh, surface, lay.corners, mesh_mm, near, p.fillet_mm)
        xy, tri6 = _generate(gmsh, surface, mesh_mm)
    return _finish(xy, tri6, lay.bore_r, lay.outer_r, mesh_mm, t0)


def mesh_annulus(inner_mm: float, outer_mm: float, mesh_mm: float) -> SpringMesh:
    """Mesh a plain annulus (the verification case with an exact solution)."""
    if not 0 < inner_mm < outer_mm:
        raise ValueError(f"annulus needs 0 < inner_mm < outer_mm, got {inner_mm}, {outer_mm}")
    t0 = time.perf_counter()
    with gmsh_session("annulus") as gmsh:
        (surface,) = [t for _, t in _annulus(gmsh.model.occ, inner_mm, outer_mm)]
        gmsh.model.occ.synchronize()
        xy, tri6 = _generate(gmsh, surface, mesh_mm)
    return _finish(xy, tri6, inner_mm, outer_mm, mesh_mm, t0)

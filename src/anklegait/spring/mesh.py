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
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from anklegait._extras import require
from anklegait.errors import ParameterError
from anklegait.spring.geometry import Layout, Sector, layout
from anklegait.spring.params import SpringParams
from anklegait.spring.spiral import (
    SAMPLES,
    SpiralParams,
    arm_edges,
    centreline,
    root_corners,
    rotate,
)

_LOCK = threading.Lock()
#: How far (mm) a fillet corner may lie from its predicted position (spline-circle crossings
#: are predicted on the sampled edge polyline).
CORNER_TOLERANCE_MM = 0.1
#: The arm a symmetry sector holds (between the gap mid-lines half a pitch either side).
SECTOR_ARM = 1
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
    #: Rotational copies the mesh stands for: 1, the whole spring; n, one 1/n sector whose
    #: two cut lines are cyclic-symmetric (the master cuts at ``cut_angles_rad`` from +x, the
    #: slave cuts one pitch 2π/n further counter-clockwise; nodes match across them).
    copies: int = 1
    cut_angles_rad: tuple[float, ...] = ()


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
    pieces = [_sector(occ, s) for s in lay.pieces]
    radii = (lay.bore_r, lay.hub_r, lay.ring_in_r, lay.outer_r)
    return _fuse_and_fillet(gmsh, radii, pieces, lay.corners, fillet_mm)


def _fuse_and_fillet(
    gmsh: Any,
    radii: tuple[float, float, float, float],
    pieces: Sequence[int],
    corners: Sequence[tuple[float, float]],
    fillet_mm: float,
) -> int:
    """Fuse two rings (bore, hub, ring inner, outer radius) with the arm ``pieces`` (surface
    tags), fillet the vertical edges at ``corners`` of the extruded union, keep its bottom."""
    occ = gmsh.model.occ
    rings = _annulus(occ, radii[0], radii[1]) + _annulus(occ, radii[2], radii[3])
    fused, _ = occ.fuse(rings, [(2, t) for t in pieces])
    if len(fused) != 1:
        raise RuntimeError(f"spring geometry did not fuse into one region ({len(fused)} parts)")
    volume = [t for d, t in occ.extrude(fused, 0.0, 0.0, 1.0) if d == 3]
    occ.synchronize()
    eps, tol = 1e-4, CORNER_TOLERANCE_MM
    edges = []
    for x, y in corners:
        box = gmsh.model.getEntitiesInBoundingBox(
            x - tol, y - tol, -eps, x + tol, y + tol, 1 + eps, 1
        )
        vertical = []
        for _, t in box:
            x0, y0, _, x1, y1, _ = gmsh.model.getBoundingBox(1, t)
            if max(x1 - x0, y1 - y0) < 2 * eps:  # a straight vertical edge
                vertical.append((math.hypot((x0 + x1) / 2 - x, (y0 + y1) / 2 - y), t))
        edges += [min(vertical)[1]] if vertical else []
    if len(edges) != len(corners):
        raise RuntimeError(f"found {len(edges)} of {len(corners)} root edges to fillet")
    occ.fillet(volume, edges, [fillet_mm], removeVolume=True)
    occ.synchronize()
    big = 10.0 * radii[3]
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
    size_near_curves(gmsh, curves, near, size, 0.5 * radius, 0.5 * radius + 3.0 * size, 30)


def size_near_curves(
    gmsh: Any, curves: Sequence[int], near: float, size: float, dist_min: float,
    dist_max: float, sampling: int,
) -> None:  # fmt: skip
    """The background mesh size: ``near`` within ``dist_min`` of ``curves`` (mm), growing
    linearly to ``size`` at ``dist_max`` (gmsh Distance + Threshold fields)."""
    field = gmsh.model.mesh.field
    dist = field.add("Distance")
    field.setNumbers(dist, "CurvesList", list(curves))
    field.setNumber(dist, "Sampling", sampling)
    thr = field.add("Threshold")
    field.setNumber(thr, "InField", dist)
    field.setNumber(thr, "SizeMin", near)
    field.setNumber(thr, "SizeMax", size)
    field.setNumber(thr, "DistMin", dist_min)
    field.setNumber(thr, "DistMax", dist_max)
    field.setAsBackgroundMesh(thr)


def _generate(
    gmsh: Any, surface: int, mesh_mm: float, order: int = 2
) -> tuple[np.ndarray, np.ndarray]:
    """Mesh of ``surface``: node xy (n, 2) and 6-node (order 2) or 3-node connectivity.

    gmsh's Laplacian smoothing pass is off: it took a quarter to a third of the meshing time
    and moved the stiffness by < 0.01 % and the peak stress by < 0.15 % (docs/spring.md)."""
    opt = gmsh.option
    opt.setNumber("Mesh.Smoothing", 0)
    opt.setNumber("Mesh.MeshSizeMax", mesh_mm)
    opt.setNumber("Mesh.MeshSizeFromPoints", 0)
    opt.setNumber("Mesh.MeshSizeFromCurvature", 0)
    opt.setNumber("Mesh.MeshSizeExtendFromBoundary", 0)
    opt.setNumber("Mesh.LcIntegrationPrecision", 1e-3)  # 40x faster 1-D meshing of splines
    opt.setNumber("Mesh.ElementOrder", order)
    opt.setNumber("Mesh.SecondOrderLinear", 0)
    gmsh.model.mesh.generate(2)
    tags, xyz, _ = gmsh.model.mesh.getNodes(2, surface, includeBoundary=True)
    types, _, conn = gmsh.model.mesh.getElements(2, surface)
    kind, nodes = (9, 6) if order == 2 else (2, 3)
    if list(types) != [kind]:
        raise RuntimeError(f"expected only {nodes}-node triangles (type {kind}), got {list(types)}")
    perm = np.argsort(tags)
    idx = perm[np.searchsorted(tags[perm], np.asarray(conn[0]).reshape(-1, nodes))]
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
    if tri6.shape[1] == 3:  # straight-sided triangles (the 3-D check extrudes these)
        skfem = require("skfem", "spring")
        used = np.unique(tri6)
        renum = np.full(xy.shape[0], -1, dtype=np.int64)
        renum[used] = np.arange(used.size)
        mesh = skfem.MeshTri1(np.ascontiguousarray(xy[used].T), np.ascontiguousarray(renum[tri6].T))
    else:
        mesh = to_skfem(xy, tri6)
    fixed, loaded = _facets_on_circle(mesh, r_fix), _facets_on_circle(mesh, r_load)
    if fixed.size == 0 or loaded.size == 0:
        raise RuntimeError("no boundary facets found on the bore or the outer edge")
    return SpringMesh(mesh, fixed, loaded, r_fix, r_load, mesh_mm, time.perf_counter() - t0)


def mesh_spring(
    p: SpringParams, mesh_mm: float, root_refinement: float = ROOT_REFINEMENT, order: int = 2
) -> SpringMesh:
    """Mesh the spring ``p`` with nominal size ``mesh_mm`` (finer near the root fillets);
    ``order`` 2 gives curved 6-node triangles, 1 straight 3-node ones."""
    if not mesh_mm > 0:
        raise ParameterError(f"mesh_mm must be > 0, got {mesh_mm}")
    t0 = time.perf_counter()
    lay = layout(p)
    with gmsh_session("spring") as gmsh:
        surface = _filleted_face(gmsh, lay, p.fillet_mm)
        near = min(mesh_mm * root_refinement, p.fillet_mm / FILLET_DIVISIONS)
        _refine_near(gmsh, surface, lay.corners, mesh_mm, near, p.fillet_mm)
        xy, tri6 = _generate(gmsh, surface, mesh_mm, order)
    return _finish(xy, tri6, lay.bore_r, lay.outer_r, mesh_mm, t0)


def _spiral_arm(occ: Any, p: SpiralParams, arm: int) -> int:
    """One tapered spiral arm as an OCC plane surface bounded by two splines."""
    left, right = arm_edges(p, arm)
    lt = [occ.addPoint(float(x), float(y), 0.0) for x, y in left]
    rt = [occ.addPoint(float(x), float(y), 0.0) for x, y in right]
    curves = [  # counter-clockwise, so the face's normal is +z like the rings'
        occ.addSpline(rt),
        occ.addLine(rt[-1], lt[-1]),
        occ.addSpline(lt[::-1]),
        occ.addLine(lt[0], rt[0]),
    ]
    return int(occ.addPlaneSurface([occ.addCurveLoop(curves)]))


def spiral_mesh_mm(p: SpiralParams, mesh_mm: float, divisions: float = 2.0) -> float:
    """Nominal size for ``p``: ``mesh_mm``, at most the narrowest arm width / ``divisions``."""
    return min(mesh_mm, min(p.mid_width_mm, p.root_width_mm, p.outer_root_width_mm) / divisions)


def mesh_spiral(
    p: SpiralParams,
    mesh_mm: float,
    root_refinement: float = ROOT_REFINEMENT,
    order: int = 2,
    sector: bool = False,
) -> SpringMesh:
    """Mesh the spiral-arm spring ``p`` with size ``mesh_mm`` (finer near the root fillets).

    ``sector``: mesh one 1/``n_arms`` sector (one arm, cut through both rings on the gap
    mid-lines, nodes matched across the cuts) for a cyclic-symmetric solve, n_arms× smaller.
    The caller chooses ``mesh_mm``; :func:`spiral_mesh_mm` caps it by the arm width."""
    if not mesh_mm > 0:
        raise ParameterError(f"mesh_mm must be > 0, got {mesh_mm}")
    t0 = time.perf_counter()
    p.validate()
    corners = root_corners(p)
    radii = (p.bore_radius_mm, p.hub_radius_mm, p.ring_inner_radius_mm, p.outer_radius_mm)
    with gmsh_session("spiral") as gmsh:
        occ = gmsh.model.occ
        arms = [SECTOR_ARM] if sector else list(range(p.n_arms))  # the sector holds arm 1
        corners = [c for k in arms for c in corners[4 * k : 4 * k + 4]]
        pieces = [_spiral_arm(occ, p, k) for k in arms]
        surface = _fuse_and_fillet(gmsh, radii, pieces, corners, p.fillet_mm)
        cuts: tuple[float, ...] = ()
        if sector:
            surface, cuts = _cut_sector(gmsh, p, surface)
        near = min(mesh_mm * root_refinement, p.fillet_mm / FILLET_DIVISIONS)
        _refine_near(gmsh, surface, corners, mesh_mm, near, p.fillet_mm)
        xy, tri6 = _generate(gmsh, surface, mesh_mm, order)
    sm = _finish(xy, tri6, radii[0], radii[3], mesh_mm, t0)
    return replace(sm, copies=p.n_arms, cut_angles_rad=cuts) if sector else sm


def sector_cut_angles_rad(p: SpiralParams) -> tuple[float, float]:
    """Angles (rad) of the master cut through the hub ring and through the outer ring: the
    mid-line of the gap between arm 0 and arm 1, which leaves the hub and meets the ring
    radially (so both cuts are radial segments)."""
    half = math.pi / p.n_arms
    return half, half + math.radians(p.sweep_deg)


def _arc(
    occ: Any, centre: int, radius: float, start: float, stop: float
) -> tuple[int, int, list[int]]:
    """Counter-clockwise arc from angle ``start`` to ``stop`` (rad) in two halves (each < π,
    so gmsh's three-point arcs are unambiguous): its start and end point and its curves."""
    angles = (start, 0.5 * (start + stop), stop)
    pts = [occ.addPoint(radius * math.cos(t), radius * math.sin(t), 0.0) for t in angles]
    curves = [occ.addCircleArc(pts[0], centre, pts[1]), occ.addCircleArc(pts[1], centre, pts[2])]
    return pts[0], pts[2], curves


def _gap_line(occ: Any, p: SpiralParams, angle: float, p_in: int, p_out: int) -> list[int]:
    """Curves from ``p_in`` (inside the bore) to ``p_out`` (outside the rim) along arm 0's
    centre line turned by ``angle``: radial through the hub ring, a spline through the gap
    between two arms, radial through the outer ring."""
    x, y = centreline(p, np.linspace(0.0, 1.0, 4 * SAMPLES))
    mid = rotate(np.column_stack([x, y]), angle)
    pts = [occ.addPoint(float(u), float(v), 0.0) for u, v in mid]
    return [occ.addLine(p_in, pts[0]), occ.addSpline(pts), occ.addLine(pts[-1], p_out)]


def _cut_sector(gmsh: Any, p: SpiralParams, surface: int) -> tuple[int, tuple[float, float]]:
    """Keep the 1/n_arms sector of ``surface`` between two neighbouring gap mid-lines (it
    holds arm 1 whole) and make the mesh periodic across its cuts: the sector's face and the
    master cut angles."""
    occ = gmsh.model.occ
    beta = 2.0 * math.pi / p.n_arms
    cuts = sector_cut_angles_rad(p)
    r_in, r_out = 0.5 * p.bore_radius_mm, p.outer_radius_mm + 1.0
    centre = occ.addPoint(0.0, 0.0, 0.0)
    p0, p3, inner = _arc(occ, centre, r_in, cuts[0], cuts[0] + beta)
    p1, p2, outer = _arc(occ, centre, r_out, cuts[1], cuts[1] + beta)
    first = _gap_line(occ, p, cuts[0], p0, p1)
    second = _gap_line(occ, p, cuts[0] + beta, p3, p2)
    loop = [*first, *outer, *(-c for c in reversed(second)), *(-c for c in reversed(inner))]
    wedge = occ.addPlaneSurface([occ.addCurveLoop(loop)])
    kept, _ = occ.intersect([(2, surface)], [(2, wedge)])
    occ.synchronize()
    if len(kept) != 1:
        raise RuntimeError(f"the symmetry sector is not one region ({len(kept)} parts)")
    face = int(kept[0][1])
    _make_periodic(gmsh, face, cuts, beta)
    return face, cuts


def _make_periodic(gmsh: Any, face: int, cuts: tuple[float, float], beta: float) -> None:
    """Tie each slave cut (a master cut turned by ``beta``) to its master by the rotation."""
    radial = []  # (curve, angle, inner radius, outer radius) of the straight radial edges
    for _, c in gmsh.model.getBoundary([(2, face)], oriented=False):
        ends = gmsh.model.getBoundary([(1, abs(c))], oriented=False)
        xy = [gmsh.model.getValue(0, abs(t), [])[:2] for _, t in ends]
        ang = [math.atan2(y, x) for x, y in xy]
        if len(ang) == 2 and abs(math.remainder(ang[0] - ang[1], 2 * math.pi)) < 1e-9:
            r = sorted(math.hypot(x, y) for x, y in xy)
            radial.append((abs(c), ang[0], r[0], r[1]))

    def at(angle: float) -> list[tuple[int, float, float, float]]:
        return [e for e in radial if abs(math.remainder(e[1] - angle, 2 * math.pi)) < 1e-9]

    co, si = math.cos(beta), math.sin(beta)
    rot = [co, -si, 0.0, 0.0, si, co, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0]
    masters = {e for cut in cuts for e in at(cut)}
    if len(masters) != 2:
        raise RuntimeError(f"expected two cuts (hub and ring), found {len(masters)}")
    for master in masters:
        slave = [
            e for e in at(master[1] + beta) if abs(e[2] - master[2]) + abs(e[3] - master[3]) < 1e-6
        ]
        if len(slave) != 1:
            raise RuntimeError(f"no cut matches the one at {math.degrees(master[1]):.3f} deg")
        gmsh.model.mesh.setPeriodic(1, [slave[0][0]], [master[0]], rot)


def mesh_design(
    p: SpringParams | SpiralParams, mesh_mm: float, order: int = 2, sector: bool = False
) -> SpringMesh:
    """Mesh a design of either family (``order`` 2: curved P2-ready; 1: straight triangles).

    ``sector``: a spiral design is meshed as one cyclic-symmetric 1/n_arms sector (solved as
    fast, same answer); the hairpin family is always meshed whole."""
    if isinstance(p, SpiralParams):
        return mesh_spiral(p, mesh_mm, order=order, sector=sector)
    return mesh_spring(p, mesh_mm, order=order)


def mesh_annulus(inner_mm: float, outer_mm: float, mesh_mm: float, order: int = 2) -> SpringMesh:
    """Mesh a plain annulus (the verification case with an exact solution)."""
    if not 0 < inner_mm < outer_mm:
        raise ParameterError(f"annulus needs 0 < inner_mm < outer_mm, got {inner_mm}, {outer_mm}")
    t0 = time.perf_counter()
    with gmsh_session("annulus") as gmsh:
        (surface,) = [t for _, t in _annulus(gmsh.model.occ, inner_mm, outer_mm)]
        gmsh.model.occ.synchronize()
        xy, tri6 = _generate(gmsh, surface, mesh_mm, order)
    return _finish(xy, tri6, inner_mm, outer_mm, mesh_mm, t0)

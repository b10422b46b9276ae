from __future__ import annotations

import numpy as np
import pytest

from anklegait.spring.mesh import mesh_annulus
from anklegait.spring.solid import extrude_tets, solve_solid_mesh


def test_extruded_prisms_conform() -> None:
    """Every interior facet is shared by exactly two tetrahedra (no hanging diagonals)."""
    skfem = pytest.importorskip("skfem")
    sm = mesh_annulus(5.0, 10.0, 2.0, order=1)
    pts, tets = extrude_tets(sm.mesh.p, sm.mesh.t, np.linspace(0.0, 1.0, 3))
    mesh = skfem.MeshTet1(pts, tets)
    assert tets.shape[1] == 6 * sm.mesh.t.shape[1]
    vol = skfem.Functional(lambda w: 1.0 + 0.0 * w.x[0]).assemble(
        skfem.CellBasis(mesh, skfem.ElementTetP1())
    )
    area = skfem.Functional(lambda w: 1.0 + 0.0 * w.x[0]).assemble(
        skfem.CellBasis(sm.mesh, skfem.ElementTriP1())
    )
    assert vol == pytest.approx(area * 1.0, rel=1e-12)
    bnd = mesh.boundary_facets().size
    expected = 2 * sm.mesh.t.shape[1] + 2 * 2 * sm.mesh.boundary_facets().size
    assert bnd == expected


def test_annulus_in_torsion_has_no_thickness_effect() -> None:
    """Pure in-plane shear: plane stress is exact, so 3-D and 2-D agree."""
    sm = mesh_annulus(5.0, 10.0, 1.6, order=1)
    r = solve_solid_mesh(sm, 2.0, layers=1)
    assert r["stiffness_ratio_3d_2d"] == pytest.approx(1.0, abs=2e-3)
    assert r["stress_ratio_3d_2d"] == pytest.approx(1.0, abs=0.03)
    assert r["dofs_3d"] > r["dofs_2d"]

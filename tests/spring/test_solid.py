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


@pytest.mark.parametrize("dim", [2, 3])
def test_vectorised_assembly_matches_scikit_fem(dim: int) -> None:
    """The einsum assembly equals scikit-fem's own bilinear form (P2 triangles on a curved
    mesh, P2 tetrahedra on a stretched one)."""
    skfem = pytest.importorskip("skfem")
    from skfem.helpers import ddot, sym_grad, trace

    from anklegait.spring.solve import isotropic_stiffness

    if dim == 2:
        mesh = mesh_annulus(5.0, 10.0, 2.5).mesh  # curved 6-node triangles
        scalar, intorder = skfem.ElementTriP2(), 4
    else:
        m = skfem.MeshTet1().refined(1)
        mesh = skfem.MeshTet1(m.p * np.array([[2.0], [1.0], [0.5]]), m.t)
        scalar, intorder = skfem.ElementTetP2(), 2
    lam, mu = 1.7, 0.9

    @skfem.BilinearForm
    def form(u, v, _):  # type: ignore[no-untyped-def]
        eu = sym_grad(u)
        return lam * trace(eu) * trace(sym_grad(v)) + 2.0 * mu * ddot(eu, sym_grad(v))

    basis = skfem.CellBasis(mesh, skfem.ElementVector(scalar), intorder=intorder)
    ref = form.assemble(basis)
    ours = isotropic_stiffness(basis.with_element(scalar), lam, mu)
    assert abs(ours - ref).max() < 1e-12 * abs(ref).max()


def test_thin_plate_tends_to_plane_stress(monkeypatch: pytest.MonkeyPatch) -> None:
    """Radial spokes (0.6 mm wide, bending in-plane): a 0.06 mm plate is plane stress to < 0.5 %
    in stiffness; a 6 mm plate (10× the arm width) is stiffer, but by less than the
    plane-strain bound 1/(1 − ν²) = 1.099."""
    import anklegait.spring.mesh as mesh_mod
    from tests.spring.test_spiral import SPOKES

    monkeypatch.setattr(mesh_mod, "FILLET_DIVISIONS", 2.0)  # ratios on a coarse mesh suffice
    sm = mesh_mod.mesh_spiral(SPOKES, 1.6, order=1)
    thin = solve_solid_mesh(sm, 0.06, layers=1)
    thick = solve_solid_mesh(sm, 6.0, layers=1)
    assert thin["stiffness_ratio_3d_2d"] == pytest.approx(1.0, abs=5e-3)
    assert 1.0 < thick["stiffness_ratio_3d_2d"] < 1.0 / (1.0 - 0.3**2)
    assert thick["stiffness_ratio_3d_2d"] > thin["stiffness_ratio_3d_2d"]

from __future__ import annotations

import numpy as np
import pytest
import skfem

from anklegait.spring.material import MARAGING_300, Material
from anklegait.spring.solve import elasticity_matrix


def test_plane_stress_lame_parameters_explicit() -> None:
    e, nu = MARAGING_300.youngs_mpa, MARAGING_300.poisson
    assert MARAGING_300.lame_plane_stress_mpa == pytest.approx(e * nu / (1 - nu**2))
    assert MARAGING_300.shear_mpa == pytest.approx(e / (2 * (1 + nu)))


def test_uniaxial_plane_stress_patch() -> None:
    """A square pulled by σ on x = 1: ε_xx = σ/E and ε_yy = −ν σ/E (plane stress, not strain)."""
    mat = Material("test", 1000.0, 0.3, 10.0, 20.0, 5.0, 1.0)
    mesh = skfem.MeshTri2.from_mesh(skfem.MeshTri1.init_sqsymmetric().refined(1))
    e = skfem.ElementVector(skfem.ElementTriP2())
    basis = skfem.Basis(mesh, e)
    right = skfem.FacetBasis(mesh, e, facets=mesh.facets_satisfying(lambda x: x[0] > 1 - 1e-9))
    sigma = 2.0

    @skfem.LinearForm
    def pull(v, w):  # type: ignore[no-untyped-def]
        return sigma * v[0]

    K = elasticity_matrix(basis, mat)
    f = pull.assemble(right)
    left = basis.get_dofs(lambda x: x[0] < 1e-9).all("u^1")
    origin = int(np.argmin(np.hypot(*mesh.p[:, : basis.nodal_dofs.shape[1]])))
    corner = np.array([basis.nodal_dofs[1, origin]])
    u = skfem.solve(*skfem.condense(K, f, D=np.concatenate([left, corner])))
    ux, uy = u[basis.nodal_dofs[0]], u[basis.nodal_dofs[1]]
    p = mesh.p[:, : basis.nodal_dofs.shape[1]]
    assert np.allclose(ux, sigma / mat.youngs_mpa * p[0], atol=1e-9)
    assert np.allclose(uy, -mat.poisson * sigma / mat.youngs_mpa * p[1], atol=1e-9)


def test_material_rejects_bad_values() -> None:
    with pytest.raises(ValueError, match="poisson"):
        Material("x", 1.0, 0.5, 2.0, 3.0, 1.0, 1.0)
    with pytest.raises(ValueError, match="endurance_mpa <= yield_mpa"):
        Material("x", 1.0, 0.3, 2.0, 3.0, 2.5, 1.0)

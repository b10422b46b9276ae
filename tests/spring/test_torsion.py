"""The torsion bar's axisymmetric FEA: the uniform tube exactly, the fillet's stress
concentration against Roark's formula, mesh convergence, the exact volume and the checks."""

from __future__ import annotations

import math

import numpy as np
import pytest

from anklegait.spring.material import MARAGING_300
from anklegait.spring.params import InvalidSpringError
from anklegait.spring.torsion import (
    TorsionBarParams,
    evaluate_torsion_bar,
    solve_twist,
)

skfem = pytest.importorskip("skfem", reason="the spring extra (scikit-fem) is not installed")
pytest.importorskip("gmsh", reason="the spring extra (gmsh) is not installed")

G = MARAGING_300.shear_mpa


def _tube_mesh(ri: float, ro: float, length: float) -> tuple[object, np.ndarray, np.ndarray]:
    """A P2 mesh of the (r, z) rectangle and its two end faces' facets."""
    m1 = skfem.MeshTri.init_tensor(np.linspace(ri, ro, 5), np.linspace(0.0, length, 9))
    mesh = skfem.MeshTri2.from_mesh(m1)
    bf = mesh.boundary_facets()
    z = mesh.p[1, mesh.facets[:, bf]]
    bottom = bf[np.all(np.abs(z) < 1e-9, axis=0)]
    top = bf[np.all(np.abs(z - length) < 1e-9, axis=0)]
    return mesh, bottom, top


@pytest.mark.parametrize("ri", [0.0, 3.0])
def test_a_uniform_tube_is_exact(ri: float) -> None:
    # ψ = θ z / L is quadratic-representable: T = GJθ/L and τ = G r θ/L to round-off
    ro, length = 5.0, 20.0
    mesh, bottom, top = _tube_mesh(ri, ro, length)
    sol = solve_twist(mesh, bottom, top)
    j = math.pi * (ro**4 - ri**4) / 2.0
    k = G * j / length / 1000.0 * math.pi / 180.0
    assert sol.stiffness_nm_per_deg == pytest.approx(k, rel=1e-9)
    assert sol.mpa_per_nm == pytest.approx(math.sqrt(3.0) * 1000.0 * ro / j, rel=1e-9)
    assert sol.volume_mm3 == pytest.approx(math.pi * (ro**2 - ri**2) * length, rel=1e-12)


def _roark_torsion_kt(big_d: float, h: float, r: float) -> float:
    """Kt of a square shoulder with a fillet in a round shaft in torsion, 0.25 <= h/r <= 4
    (Roark's Formulas for Stress and Strain, 7th ed., Table 17.1, case 17c)."""
    x = h / r
    c1 = 0.953 + 0.680 * math.sqrt(x) - 0.053 * x
    c2 = -0.493 - 1.820 * math.sqrt(x) + 0.517 * x
    c3 = 1.621 + 0.908 * math.sqrt(x) - 0.529 * x
    c4 = -1.081 + 0.232 * math.sqrt(x) + 0.065 * x
    u = 2.0 * h / big_d
    return c1 + c2 * u + c3 * u**2 + c4 * u**3


@pytest.mark.parametrize("shoulder", [2.5, 4.5])
def test_the_fillet_concentration_matches_roark(shoulder: float) -> None:
    # long heads: the torque enters far from the fillet, as in the handbook's shaft
    ro, rf = 5.0, 2.0
    p = TorsionBarParams(ro, 0.0, 40.0, rf, 30.0, shoulder)
    sol = evaluate_torsion_bar(p, ro / 4.0)
    nominal = math.sqrt(3.0) * 2000.0 / (math.pi * ro**3)  # √3 × 16T/(πd³) per Nm
    kt = sol.mpa_per_nm / nominal
    assert kt == pytest.approx(_roark_torsion_kt(p.outer_diameter_mm, rf + shoulder, rf), rel=0.03)
    # the peak sits on the fillet, not in the heads or on the tube
    r, z = sol.peak_at_mm
    assert ro - 1e-6 <= r <= ro + rf and (
        z < p.head_length_mm + rf + 1e-6 or z > p.axial_length_mm - p.head_length_mm - rf - 1e-6
    )


def test_stiffness_and_peak_stress_converge_with_the_mesh() -> None:
    p = TorsionBarParams(6.0, 3.0, 15.0, 1.5, head_length_mm=8.0)
    sols = [evaluate_torsion_bar(p, 6.0 / n) for n in (2.0, 4.0, 8.0)]
    k = [s.stiffness_nm_per_deg for s in sols]
    c = [s.mpa_per_nm for s in sols]
    assert abs(k[2] / k[1] - 1.0) < 1e-4 and abs(k[1] / k[0] - 1.0) < 1e-3
    assert abs(c[2] / c[1] - 1.0) < 0.01
    assert sols[2].n_elements > sols[0].n_elements
    # the heads and fillets add compliance: softer than the uniform part alone
    j = math.pi * (6.0**4 - 3.0**4) / 2.0
    assert k[2] < G * j / 15.0 / 1000.0 * math.pi / 180.0


def test_the_exact_volume_is_the_meshed_volume() -> None:
    p = TorsionBarParams(7.0, 4.0, 12.0, 2.0, head_length_mm=10.0, shoulder_mm=1.0)
    sol = evaluate_torsion_bar(p, 2.0)
    assert sol.volume_mm3 == pytest.approx(p.volume_mm3(), rel=1e-6)
    assert p.mass_g() == pytest.approx(p.volume_mm3() * 8.0 / 1000.0)
    assert p.axial_length_mm == pytest.approx(2 * (p.head_length_mm + 2.0) + 12.0)
    assert p.outer_diameter_mm == pytest.approx(2 * (7.0 + 2.0 + 1.0))


def test_bad_bars_are_refused_naming_the_field() -> None:
    with pytest.raises(InvalidSpringError, match="bore_radius_mm"):
        TorsionBarParams(5.0, 4.8, 10.0, 1.0, 3.0)
    with pytest.raises(InvalidSpringError, match="length_mm"):
        TorsionBarParams(5.0, 0.0, -1.0, 1.0, 3.0)
    with pytest.raises(InvalidSpringError, match="fillet_mm"):
        TorsionBarParams(5.0, 0.0, 10.0, float("nan"), 3.0)

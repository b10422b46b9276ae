from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from skfem import CellBasis, ElementTriP2, ElementVector

from anklegait.errors import AnkleGaitError
from anklegait.spring.material import MARAGING_300
from anklegait.spring.mesh import mesh_spiral
from anklegait.spring.params import InvalidSpringError
from anklegait.spring.solve import cyclic_map, design_from_dict, evaluate_job, solve_mesh
from anklegait.spring.spiral import SPIRAL_EXAMPLE, SpiralParams, arm_edges, root_corners

#: Four straight radial spokes of constant width: a beam-theory case.
SPOKES = SpiralParams(
    n_arms=4,
    sweep_deg=0.0,
    root_width_mm=0.6,
    outer_root_width_mm=0.6,
    mid_width_mm=0.6,
    window_mm=14.0,
    t_inner_mm=2.0,
    ring_mm=2.4,
    fillet_mm=0.3,
    thickness_mm=1.0,
)


def test_example_is_valid_and_round_trips() -> None:
    assert SPIRAL_EXAMPLE.validate() is SPIRAL_EXAMPLE
    p = design_from_dict(SPIRAL_EXAMPLE.to_dict(), "spiral")
    assert p == SPIRAL_EXAMPLE and p.family == "spiral"
    assert p.outer_radius_mm == pytest.approx(10 + 1.5 + 11 + 2.4)


def test_width_profile_is_widest_at_the_roots() -> None:
    p = SPIRAL_EXAMPLE
    w = p.width_mm(np.array([0.0, 0.5, 1.0]))
    assert w.tolist() == pytest.approx([p.root_width_mm, p.mid_width_mm, p.outer_root_width_mm])
    left, right = arm_edges(p)
    # the edges are offset normal to the centre line by w/2 each
    gap = np.hypot(*(left - right).T)
    assert gap.min() == pytest.approx(p.mid_width_mm, rel=0.02)


@pytest.mark.parametrize(
    ("changes", "param"),
    [
        ({"n_arms": 1}, "n_arms"),
        ({"sweep_deg": 400.0}, "sweep_deg"),
        ({"t_inner_mm": 0.5}, "t_inner_mm"),
        ({"mid_width_mm": 0.1}, "mid_width_mm"),
        ({"n_arms": 8, "root_width_mm": 8.0}, "n_arms"),
        ({"sweep_deg": 300.0, "n_arms": 6}, "n_arms"),
        ({"sweep_deg": 150.0, "window_mm": 5.0, "root_width_mm": 3.0}, "sweep_deg"),
    ],
)
def test_invalid_sets_name_the_parameter(changes: dict[str, float], param: str) -> None:
    with pytest.raises(InvalidSpringError) as info:
        SPIRAL_EXAMPLE.with_(**changes).validate()
    assert isinstance(info.value, AnkleGaitError) and isinstance(info.value, ValueError)
    # every reason starts with its parameter; the message starts with the first one
    parts = str(info.value).split("; ")
    assert any(part.startswith(f"{param}: ") for part in parts)
    assert parts[0].split(":")[0] in SpiralParams.__dataclass_fields__


def test_root_corners_lie_on_the_rings() -> None:
    p = SPIRAL_EXAMPLE
    corners = np.array(root_corners(p))
    assert corners.shape == (4 * p.n_arms, 2)
    r = np.hypot(*corners.T)
    on = np.isclose(r, p.hub_radius_mm) | np.isclose(r, p.ring_inner_radius_mm)
    assert on.all()


def test_spokes_match_beam_theory() -> None:
    """Clamped-guided radial beams: k = N·4EI(a² + ab + b²)/ℓ³ (within 6 %: roots, rings)."""
    p = SPOKES
    res = solve_mesh(mesh_spiral(p, 0.3), p.thickness_mm).result
    a, b = p.hub_radius_mm, p.ring_inner_radius_mm
    length, inertia = b - a, p.thickness_mm * p.mid_width_mm**3 / 12.0
    k_nmm = p.n_arms * 4 * MARAGING_300.youngs_mpa * inertia * (a * a + a * b + b * b) / length**3
    k_exact = k_nmm / 1000.0 * math.pi / 180.0
    assert res.stiffness_nm_per_deg == pytest.approx(k_exact, rel=0.06)
    # peak bending stress at the hub root: E θ w/2 (6b/ℓ² − 2/ℓ), raised by the fillet
    theta = math.radians(res.rotation_deg)
    sigma = MARAGING_300.youngs_mpa * theta * p.mid_width_mm / 2 * (6 * b / length**2 - 2 / length)
    assert 1.0 < res.max_von_mises_mpa / sigma < 1.8


def test_spiral_stiffness_converges() -> None:
    """The seed's criterion (< 3 % change) between the search and the verification mesh."""
    p = SPIRAL_EXAMPLE
    rows = [
        evaluate_job({"params": p.to_dict(), "family": "spiral", "mesh_mm": m}) for m in (1.2, 0.6)
    ]
    k0, k1 = (r["stiffness_nm_per_deg"] for r in rows)
    s0, s1 = (r["max_von_mises_mpa"] for r in rows)
    assert abs(k0 / k1 - 1) < 0.03
    assert abs(s0 / s1 - 1) < 0.08
    assert rows[1]["dofs"] > rows[0]["dofs"]
    assert rows[0]["area_mm2"] == pytest.approx(rows[1]["area_mm2"], rel=1e-3)


def test_failed_mesh_is_reported_not_raised() -> None:
    row = evaluate_job(
        {"params": SPIRAL_EXAMPLE.with_(n_arms=1).to_dict(), "family": "spiral", "mesh_mm": 1.0}
    )
    assert row["failed"].startswith("InvalidSpringError: n_arms")


@pytest.mark.parametrize(
    "p", [SPIRAL_EXAMPLE, SPIRAL_EXAMPLE.with_(n_arms=2, sweep_deg=90.0), SPOKES], ids=str
)
def test_symmetry_sector_solves_like_the_whole_spring(p: SpiralParams) -> None:
    """One cyclic-symmetric 1/n sector: same stiffness, peak stress and plate area, n× smaller."""
    mesh_mm = 0.8
    whole = evaluate_job(
        {"params": p.to_dict(), "family": "spiral", "mesh_mm": mesh_mm, "sector": False}
    )
    part = evaluate_job({"params": p.to_dict(), "family": "spiral", "mesh_mm": mesh_mm})
    assert part["stiffness_nm_per_deg"] == pytest.approx(whole["stiffness_nm_per_deg"], rel=2e-4)
    assert part["max_von_mises_mpa"] == pytest.approx(whole["max_von_mises_mpa"], rel=0.02)
    assert part["area_mm2"] == pytest.approx(whole["area_mm2"], rel=1e-6)
    assert part["dofs"] < 1.3 * whole["dofs"] / p.n_arms


def test_sector_mesh_is_one_arm_with_matching_cuts() -> None:
    p = SPIRAL_EXAMPLE
    sm = mesh_spiral(p, 0.8, sector=True)
    assert sm.copies == p.n_arms and len(sm.cut_angles_rad) == 2
    ang = np.arctan2(sm.mesh.p[1], sm.mesh.p[0])
    span = np.ptp(np.unwrap(np.sort(ang)))
    assert span < 2 * math.pi * (1 - 1 / p.n_arms)  # not the whole ring
    basis = CellBasis(sm.mesh, ElementVector(ElementTriP2()))
    T, kept = cyclic_map(sm, basis)
    assert T.shape == (basis.N, kept.size) and kept.size < basis.N
    # a rigid rotation is cyclic-symmetric: T maps the kept part of it back onto all of it
    x, y = basis.doflocs[0], basis.doflocs[1]
    rigid = np.where(np.arange(basis.N) % 2 == 0, -y, x)
    assert np.allclose(T @ rigid[kept], rigid, atol=1e-9)


def test_cyclic_map_rejects_a_whole_spring() -> None:
    whole = mesh_spiral(SPIRAL_EXAMPLE, 1.2)
    fake = dataclasses.replace(whole, copies=4, cut_angles_rad=(0.3, 0.9))
    with pytest.raises(RuntimeError, match="cyclic cut at"):
        cyclic_map(fake, CellBasis(fake.mesh, ElementVector(ElementTriP2())))

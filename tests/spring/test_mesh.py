from __future__ import annotations

import numpy as np
import pytest

from anklegait.spring.geometry import layout
from anklegait.spring.mesh import mesh_annulus, mesh_spring
from anklegait.spring.params import CONTROL


def test_annulus_is_second_order_with_curved_edges() -> None:
    sm = mesh_annulus(5.0, 10.0, 1.0)
    m = sm.mesh
    assert type(m).__name__ == "MeshTri2"
    nv = int(m.t.max()) + 1
    # mid-edge nodes of boundary facets lie on the circles (not on the chords)
    bf = sm.loaded_facets
    mids = m.doflocs[:, nv + bf]
    assert np.allclose(np.hypot(*mids), 10.0, atol=1e-9)
    assert sm.fixed_facets.size > 20 and sm.loaded_facets.size > 40


def test_spring_mesh_is_finer_at_the_roots() -> None:
    sm = mesh_spring(CONTROL, 1.0)
    m = sm.mesh
    nv = int(m.t.max()) + 1
    p = m.doflocs[:, :nv]
    edge = np.linalg.norm(p[:, m.facets[0]] - p[:, m.facets[1]], axis=0)
    mid = 0.5 * (p[:, m.facets[0]] + p[:, m.facets[1]])
    corners = np.array(layout(CONTROL).corners).T
    dist = np.min(np.hypot(mid[0][:, None] - corners[0], mid[1][:, None] - corners[1]), axis=1)
    near, far = edge[dist < CONTROL.fillet_mm].mean(), edge[dist > 5.0].mean()
    assert near < 0.25 * far
    assert sm.fixed_radius_mm == pytest.approx(CONTROL.bore_radius_mm)
    assert sm.loaded_radius_mm == pytest.approx(CONTROL.outer_radius_mm)


def test_mesh_size_must_be_positive() -> None:
    with pytest.raises(ValueError, match="mesh_mm must be > 0"):
        mesh_spring(CONTROL, 0.0)

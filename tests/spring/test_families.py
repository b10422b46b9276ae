from __future__ import annotations

import numpy as np
import pytest

from anklegait.spring.families import (
    FAMILIES,
    HAIRPIN,
    KNOWN_SPIRAL_START,
    SPIRAL,
    design_mesh_mm,
    get_family,
)
from anklegait.spring.params import InvalidSpringError, SpringParams
from anklegait.spring.solve import PARAMS_TYPES
from anklegait.spring.spiral import SPIRAL_EXAMPLE, SpiralParams


def test_registry_matches_the_geometry_classes() -> None:
    assert list(FAMILIES) == ["hairpin", "spiral"]
    for name, fam in FAMILIES.items():
        assert fam.params_type is PARAMS_TYPES[name] and fam.params_type.family == name
        assert set(fam.bounds) <= set(fam.dimensions)
    with pytest.raises(InvalidSpringError, match="family: must be one of"):
        get_family("leaf")


def test_from_unit_gives_the_family_s_design() -> None:
    u = np.full(len(HAIRPIN.dimensions), 0.5)
    assert isinstance(HAIRPIN.from_unit(u, 2.0, 60.0), SpringParams)
    p = SPIRAL.from_unit(KNOWN_SPIRAL_START[:-1], 2.0, 60.0)
    assert isinstance(p, SpiralParams) and not p.problems()
    assert 2 * p.outer_radius_mm <= 60.0 + 1e-9
    with pytest.raises(ValueError):
        HAIRPIN.from_unit(u[:-1], 2.0, 60.0)  # one coordinate short


def test_bounds_overrides_are_checked() -> None:
    box = SPIRAL.with_bounds({"n_arms": (2.0, 6.0)})
    assert box.bounds["n_arms"] == (2.0, 6.0) and SPIRAL.bounds["n_arms"] == (2, 4)
    with pytest.raises(InvalidSpringError, match="not in the spiral box"):
        SPIRAL.with_bounds({"arms": (2.0, 6.0)})
    with pytest.raises(InvalidSpringError, match="hi < lo"):
        HAIRPIN.with_bounds({"d_mm": (2.0, 1.0)})


def test_mesh_is_capped_by_the_narrowest_feature() -> None:
    p = SpringParams()  # U-turn slot radius 4 - 1.5 = 2.5 mm
    assert HAIRPIN.mesh_mm(p, 1.0) == pytest.approx(2.5 / 3.0)
    assert HAIRPIN.mesh_mm(p, 1.0, 2.0) == pytest.approx(2.5 / 6.0)
    assert HAIRPIN.with_divisions(0.0).mesh_mm(p, 1.0) == 1.0
    narrowest = min(SPIRAL_EXAMPLE.mid_width_mm, SPIRAL_EXAMPLE.root_width_mm)
    assert design_mesh_mm(SPIRAL_EXAMPLE, 1.0, 3.0) == pytest.approx(narrowest / 3.0)
    assert SPIRAL.mesh_mm(SPIRAL_EXAMPLE, 0.1) == 0.1

from __future__ import annotations

import json

import pytest

from anklegait.spring.families import HAIRPIN, SPIRAL
from anklegait.spring.params import InvalidSpringError
from anklegait.spring.settings import FeasibilitySettings, FeasibilityTargets, SearchBudget


@pytest.mark.parametrize(
    ("cls", "field", "value"),
    [
        (FeasibilityTargets, "torque_nm", 0.0),
        (FeasibilityTargets, "fatigue_cases", "reversed"),
        (FeasibilityTargets, "plate_step_mm", -0.05),
        (FeasibilityTargets, "stiffness_tolerance", -0.01),
        (SearchBudget, "n_samples", 0),
        (SearchBudget, "n_refine", -1),
        (SearchBudget, "verify_mesh_mm", 0.0),
        (SearchBudget, "sample_thickness_mm", (3.0, 1.0)),
        (SearchBudget, "backend", "mpi"),
        (SearchBudget, "workers", 0),
    ],
)
def test_a_bad_value_names_its_field(cls: type, field: str, value: object) -> None:
    with pytest.raises(InvalidSpringError, match=rf"^{cls.__name__}\.{field}: must be"):
        cls(**{field: value})


def test_settings_json_is_the_flat_legacy_layout() -> None:
    s = FeasibilitySettings(
        SPIRAL.with_bounds({"n_arms": (2.0, 6.0)}).with_divisions(0.6),
        FeasibilityTargets(torque_nm=5.0),
        SearchBudget(seed=7),
    )
    data = json.loads(json.dumps(s.to_json()))
    assert data["family"] == "spiral" and data["torque_nm"] == 5.0 and data["seed"] == 7
    assert data["spiral_bounds"]["n_arms"] == [2.0, 6.0] and data["width_divisions"] == 0.6
    assert data["bounds"] == json.loads(json.dumps(dict(HAIRPIN.bounds)))
    assert data["slot_divisions"] == HAIRPIN.mesh_divisions
    assert data["dimensions"] == list(SPIRAL.dimensions)
    assert len(data) == 30 and data["max_spring_thickness_mm"] is None
    assert data["refine_parents"] == "pareto" and data["refine_rounds"] == 1


def test_the_seed_s_family_beside_another_search_is_the_registered_one() -> None:
    s = FeasibilitySettings(SPIRAL.with_divisions(0.6))
    assert s.family_for("spiral").mesh_divisions == 0.6
    assert s.family_for("hairpin") is HAIRPIN

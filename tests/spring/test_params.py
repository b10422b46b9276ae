from __future__ import annotations

import pytest

from anklegait.spring.params import CONTROL, SEED_TABLE3, InvalidSpringError, SpringParams


def test_control_and_table3_are_valid() -> None:
    assert CONTROL.validate() is CONTROL
    assert SEED_TABLE3.problems() == []
    assert (CONTROL.r_outer_mm, CONTROL.t_inner_mm, CONTROL.l_mm, CONTROL.d_mm) == (4, 1, 9, 1.5)


@pytest.mark.parametrize(
    ("changes", "reason"),
    [
        ({"t_inner_mm": 0.4}, "inner ring thinner than the fillet"),
        ({"ring_mm": 0.3}, "outer ring thinner than the fillet"),
        ({"n_arms": 8}, "neighbouring pair arms overlap (self-intersecting)"),
        ({"r_outer_mm": 6.0}, "arms cross the rings (self-intersecting)"),
        ({"d_mm": 3.8}, "branches of a pair arm touch or overlap (self-intersecting)"),
        ({"l_mm": 3.0}, "branches shorter than their root"),
        ({"d_mm": -1.0}, "d_mm: must be > 0"),
        ({"n_arms": 1}, "n_arms: must be >= 2"),
    ],
)
def test_invalid_sets_are_rejected_with_the_reason(changes: dict[str, float], reason: str) -> None:
    p = CONTROL.with_(**changes)
    with pytest.raises(InvalidSpringError, match=r"invalid spring parameters") as info:
        p.validate()
    assert reason in str(info.value)


def test_every_problem_is_listed() -> None:
    problems = CONTROL.with_(t_inner_mm=0.3, ring_mm=0.2).problems()
    assert len(problems) == 2


def test_derived_radii() -> None:
    p = SpringParams()
    assert p.hub_radius_mm == pytest.approx(11.0)
    assert p.ring_inner_radius_mm == pytest.approx(22.5)
    assert p.outer_radius_mm == pytest.approx(24.9)
    assert p.mid_radius_mm == pytest.approx(16.75)
    assert p.root_gap_mm == pytest.approx(1.75)


def test_error_is_an_anklegait_error_that_names_the_parameter() -> None:
    from anklegait.errors import AnkleGaitError

    with pytest.raises(AnkleGaitError) as info:
        CONTROL.with_(t_inner_mm=0.4).validate()
    assert isinstance(info.value, ValueError)
    assert str(info.value).startswith("t_inner_mm: inner ring thinner than the fillet")

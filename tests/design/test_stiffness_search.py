"""The stiffness search: the energy optimum first, then the sweep's points cheapest first; the
first that passes is chosen, and nothing passing is reported as such. The search's thickness
bound (no FEA: the exact scaling on a made-up row)."""

from __future__ import annotations

from dataclasses import dataclass
from types import SimpleNamespace

import pytest

from anklegait.design.criteria import EnvelopeError, SpringEnvelope
from anklegait.design.sea import energy_cost, search_stiffness, stiffness_order
from anklegait.design.stiffness import CurvePoint
from anklegait.spring.params import InvalidSpringError
from anklegait.spring.scaling import built_plate
from anklegait.spring.settings import FeasibilityTargets


def _pt(k: float, obj: float, track: bool = True) -> CurvePoint:
    return CurvePoint(k, obj, {1.2: obj * 1.1, 3.2: obj * 0.9}, 1.0, 2.0, track)


# a curve whose energy optimum (30) fails: 40 is next cheapest, 22.5 after it, 80 fails tracking
CURVE = [_pt(15.0, 12.0), _pt(22.5, 10.8), _pt(30.0, 10.0), _pt(40.0, 10.3), _pt(80.0, 9.0, False)]


@dataclass
class _Try:
    k: float
    passed: bool


def test_the_order_is_the_optimum_then_cheapest_first_among_tracking() -> None:
    assert [c.stiffness_nm_per_deg for c in stiffness_order(CURVE)] == [30.0, 40.0, 22.5, 15.0]


def test_the_first_passing_stiffness_is_chosen_when_the_optimum_fails() -> None:
    passing = {22.5, 40.0}
    tries, chosen = search_stiffness(
        stiffness_order(CURVE),
        lambda c: _Try(c.stiffness_nm_per_deg, c.stiffness_nm_per_deg in passing),
    )
    assert chosen == 1 and [t.k for t in tries] == [30.0, 40.0]  # stops at the first pass
    cost = energy_cost(CURVE[3], CURVE[2], (0.85, 0.15))
    assert cost["objective_w"] == pytest.approx(0.3)
    assert cost["objective_pct"] == pytest.approx(3.0)
    assert cost["energy_per_stride_j"]["1.2"] == pytest.approx(0.33)
    assert cost["time_weighted_energy_per_stride_j"] == pytest.approx(0.85 * 0.33 + 0.15 * 0.27)


def test_nothing_passing_is_reported_as_such() -> None:
    tries, chosen = search_stiffness(
        stiffness_order(CURVE), lambda c: _Try(c.stiffness_nm_per_deg, False)
    )
    assert chosen is None and len(tries) == 4
    tries, chosen = search_stiffness(
        stiffness_order(CURVE), lambda c: _Try(c.stiffness_nm_per_deg, False), max_tries=2
    )
    assert chosen is None and len(tries) == 2


def test_the_envelope_is_validated_and_shared_by_the_stack() -> None:
    e = SpringEnvelope()
    assert e.max_spring_thickness_mm(3) == pytest.approx(20.0)
    with pytest.raises(EnvelopeError, match=r"SpringEnvelope\.max_stack_axial_mm"):
        SpringEnvelope(max_stack_axial_mm=0.0)
    with pytest.raises(EnvelopeError, match=r"SpringEnvelope\.min_plate_mm"):
        SpringEnvelope(min_plate_mm=7.0)
    with pytest.raises(InvalidSpringError, match="max_spring_thickness_mm"):
        FeasibilityTargets(max_spring_thickness_mm=0.01)


def test_the_thickness_bound_fails_a_plate_thicker_than_the_housing() -> None:
    # a shape of 1 Nm/° per mm: 10 Nm/° needs a 10 mm plate
    row = {"stiffness_nm_per_deg": 1.0, "max_von_mises_mpa": 10.0, "torque_nm": 20.0,
           "area_mm2": 1000.0}  # fmt: skip
    free = FeasibilityTargets(target_k_nm_per_deg=10.0, torque_nm=20.0)
    tight = FeasibilityTargets(
        target_k_nm_per_deg=10.0, torque_nm=20.0, max_spring_thickness_mm=5.0
    )
    a, b = built_plate(row, 1.0, 50.0, free), built_plate(row, 1.0, 50.0, tight)
    assert a["plate_mm"] == pytest.approx(10.0) and a["meets_all"] and a["meets_max_thickness"]
    assert not b["meets_max_thickness"] and not b["meets_all"]
    assert free.thickness_in_bounds(10.0) and not tight.thickness_in_bounds(10.0)


def test_the_search_goes_on_to_the_first_that_is_enough_else_keeps_the_first_passing() -> None:
    pts = [SimpleNamespace(stiffness_nm_per_deg=k) for k in (10.0, 20.0, 30.0, 40.0)]
    mass = {10.0: None, 20.0: 90.0, 30.0: 40.0, 40.0: 30.0}

    def one(pt: object) -> SimpleNamespace:
        m = mass[pt.stiffness_nm_per_deg]  # type: ignore[attr-defined]
        return SimpleNamespace(passed=m is not None, mass=m)

    tries, chosen = search_stiffness(pts, one, enough=lambda t: t.mass <= 48.0)
    assert len(tries) == 3 and chosen == 2  # 20 passes but is too heavy; 30 is enough
    tries, chosen = search_stiffness(pts, one, enough=lambda t: t.mass <= 10.0)
    assert len(tries) == 4 and chosen == 1  # none is enough: the first passing
    tries, chosen = search_stiffness(pts, one)
    assert len(tries) == 2 and chosen == 1

"""Drive-train components: validation, ratios, derived currents."""

from __future__ import annotations

import math

import pytest

from anklegait.sim.components import (
    KT_SOURCES,
    Battery,
    ComponentError,
    Motor,
    SeaSpring,
    default_prosthesis,
    kv_to_constant,
)


def test_ratio_is_planetary_times_belt() -> None:
    p = default_prosthesis()
    assert p.belt.ratio == pytest.approx(83 / 18)
    assert p.ratio == pytest.approx(9 * 83 / 18)


def test_kv100_constant_and_sources() -> None:
    assert kv_to_constant(100.0) == pytest.approx(0.0955, abs=1e-4)
    assert kv_to_constant(60.0) == pytest.approx(0.16, abs=2e-3)  # the paper's figure
    assert Motor().torque_constant_nm_per_a == pytest.approx(kv_to_constant(100.0))
    assert set(KT_SOURCES.values()) >= {0.16, 0.206, 0.114}


def test_currents_follow_kt_and_keep_torques() -> None:
    p = default_prosthesis()
    q = p.with_kt(0.16)
    assert q.peak_current_a < p.peak_current_a
    for x in (p, q):
        assert x.peak_current_a * x.motor.torque_constant_nm_per_a * 9 == pytest.approx(48.0)


def test_spring_stack_and_rigid() -> None:
    assert SeaSpring().stiffness_nm_per_rad == pytest.approx(22.5 * 180 / math.pi)
    assert SeaSpring(count=0).rigid
    assert math.isinf(SeaSpring(count=0).stiffness_nm_per_rad)
    p = default_prosthesis("sea").with_spring(40.0)
    assert p.spring.stiffness_nm_per_rad == pytest.approx(40 * 180 / math.pi)
    assert default_prosthesis("sea").with_spring(None).kind == "rigid"


@pytest.mark.parametrize(
    ("factory", "field"),
    [
        (lambda: Motor(resistance_ohm=-1.0), "Motor.resistance_ohm"),
        (lambda: Motor(inductance_h=float("nan")), "Motor.inductance_h"),
        (lambda: Motor(peak_output_torque_nm=10.0), "Motor.peak_output_torque_nm"),
        (lambda: Battery(usable_fraction=1.5), "Battery.usable_fraction"),
        (lambda: SeaSpring(count=-1), "SeaSpring.count"),
        (lambda: default_prosthesis("hydraulic"), "actuator"),  # type: ignore[arg-type]
    ],
)
def test_bad_values_name_the_field(factory: object, field: str) -> None:
    with pytest.raises(ComponentError, match=field):
        factory()  # type: ignore[operator]


def test_battery_energy() -> None:
    assert Battery(usable_fraction=1.0).energy_j == pytest.approx(72.0 * 3600)

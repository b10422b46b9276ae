"""The driver's position PID: saturation, anti-windup, derivative filter, NaN guard."""

from __future__ import annotations

import math

import pytest

from anklegait.control.lowlevel import GainError, PidGains, PositionPid


def _gains(**kw: float) -> PidGains:
    base = {"kp_a_per_rad": 100.0, "ki_a_per_rad_s": 1000.0, "kd_a_s_per_rad": 2.0,
            "derivative_cutoff_rad_s": 500.0, "current_limit_a": 10.0}  # fmt: skip
    base.update(kw)
    return PidGains(**base)


def test_saturates_and_does_not_wind_up() -> None:
    pid = PositionPid(_gains())
    for _ in range(2000):  # large error for 2 s: output saturated
        u = pid.step(1.0, 0.0, 0.0, 0.0)
    assert u == pytest.approx(10.0)
    # error reverses: a wound-up integral would keep the output saturated for long
    steps = 0
    while pid.step(-0.01, 0.0, 0.0, 0.0) > 0.0:
        steps += 1
    assert steps < 20


def test_integral_removes_steady_offset() -> None:
    pid = PositionPid(_gains(kp_a_per_rad=0.0, kd_a_s_per_rad=0.0, current_limit_a=100.0))
    us = [pid.step(0.01, 0.0, 0.0, 0.0) for _ in range(1000)]
    assert us[-1] == pytest.approx(1000.0 * 0.01 * 0.999, rel=1e-9)  # Ki·e·t, t = 999 periods


def test_velocity_feedforward_and_filtered_derivative() -> None:
    pid = PositionPid(_gains(kp_a_per_rad=0.0, ki_a_per_rad_s=0.0, current_limit_a=100.0))
    assert pid.step(0.0, 3.0, 0.0, 0.0) == pytest.approx(6.0)  # Kd · ω_ref
    pid.reset()
    # a position jump of 1 mrad: the unfiltered derivative would give Kd·1 rad/s = 2 A
    u = pid.step(0.0, 0.0, 0.0, 1e-3)
    g = pid.gains
    assert u == pytest.approx(-2.0 * g.filter_alpha * 1.0)
    assert abs(u) < 2.0


def test_nan_never_reaches_the_motor() -> None:
    pid = PositionPid(_gains())
    with pytest.raises(GainError, match="non-finite"):
        pid.step(math.nan, 0.0, 0.0, 0.0)


@pytest.mark.parametrize("kw", [{"kp_a_per_rad": -1.0}, {"rate_hz": 500.0},
                                {"current_limit_a": 0.0}])  # fmt: skip
def test_bad_gains(kw: dict[str, float]) -> None:
    with pytest.raises(GainError, match="PidGains"):
        _gains(**kw)

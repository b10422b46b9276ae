"""Gain tuning: the criterion holds and the nonlinear plant's step matches the prediction."""

from __future__ import annotations

import numpy as np
import pytest

from anklegait.control.fieldtest import tuned
from anklegait.control.servo import run_servo
from anklegait.control.tuning import (
    MIN_GAIN_MARGIN_DB,
    MIN_PHASE_MARGIN_DEG,
    linear_plant,
    margins,
    step_metrics,
)
from anklegait.sim.components import default_prosthesis
from anklegait.sim.plant import Plant


@pytest.mark.parametrize("actuator", ["rigid", "sea"])
def test_criterion_met(actuator: str) -> None:
    p = default_prosthesis(actuator)  # type: ignore[arg-type]
    t = tuned(p)
    pm, gm, wc = margins(linear_plant(p), t.gains)
    assert pm >= MIN_PHASE_MARGIN_DEG - 0.5 and gm >= MIN_GAIN_MARGIN_DB - 0.1
    assert wc == pytest.approx(t.crossover_rad_s, rel=0.05)
    assert t.max_closed_loop_pole < 1.0
    assert t.crossover_rad_s <= 2 * np.pi * 1000 / 20 + 1e-9


def test_sea_motor_feedback_criterion_met() -> None:
    p = default_prosthesis("sea")
    t = tuned(p, "motor")
    pm, gm, _ = margins(linear_plant(p, "motor"), t.gains)
    assert pm >= MIN_PHASE_MARGIN_DEG - 0.5 and gm >= MIN_GAIN_MARGIN_DB - 0.1
    assert t.max_closed_loop_pole < 1.0 and "encoder" in t.feedback


def test_rigid_bandwidth_above_sea() -> None:
    assert (
        tuned(default_prosthesis()).crossover_rad_s
        > tuned(default_prosthesis("sea")).crossover_rad_s
    )


@pytest.mark.parametrize("actuator", ["rigid", "sea"])
def test_step_response_matches_tuning(actuator: str) -> None:
    """A 5° step on the nonlinear plant (friction, quantised encoder, limits) against the
    linear sampled prediction of the tuning."""
    p = default_prosthesis(actuator)  # type: ignore[arg-type]
    t = tuned(p)
    n = 1000
    step = np.deg2rad(5.0)
    tr = run_servo(Plant(p), t.gains, np.full(n // 10, step), np.zeros(n // 10), np.zeros(n))
    rise, over, settle = step_metrics(tr.time_s, tr.ankle_angle_rad, step)
    assert rise == pytest.approx(t.step_rise_s, rel=0.3, abs=0.003)
    assert over == pytest.approx(t.step_overshoot_pct, abs=8.0)
    assert settle <= max(1.5 * t.step_settle_s, 0.1)
    assert abs(tr.ankle_angle_rad[-100:].mean() - step) < 0.02 * step

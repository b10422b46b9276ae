"""The current-based torque meter: its calibration without load recovers the drive train's
inertia, it reads zero on an unloaded motion the calibration never saw and the load's
torque on a loaded one, where the seed's constant idle current reads the inertia as torque."""

from __future__ import annotations

import numpy as np
import pytest

from anklegait.control.fieldtest import FieldTestConfig, FieldTestError, run_field_test
from anklegait.control.servo import ServoTrace, run_servo
from anklegait.control.torquemeter import (
    constant_idle_torque_nm,
    current_torque_nm,
    fit_idle_model,
)
from anklegait.control.tuning import tuned
from anklegait.sim.components import default_prosthesis
from anklegait.sim.plant import Plant

P = default_prosthesis("rigid")
KT = P.motor.torque_constant_nm_per_a


def _sine_run(load_nm: float, freq_hz: float = 1.3, seconds: float = 6.0) -> ServoTrace:
    """A ±12° sine the chirp calibration never ran, under a constant load (Nm)."""
    t = np.arange(0.0, seconds, 1e-3)
    amp = np.deg2rad(12.0)
    ref = amp * np.sin(2 * np.pi * freq_hz * t)
    vel = amp * 2 * np.pi * freq_hz * np.cos(2 * np.pi * freq_hz * t)
    return run_servo(Plant(P), tuned(P).gains, ref[::10], vel[::10], np.full(t.size, load_nm))


def test_calibration_recovers_the_inertia_at_the_ankle() -> None:
    m = fit_idle_model(P)
    inertia = m.inertia_a_per_rad_s2 * KT * P.ratio  # kg·m² seen at the ankle
    expected = P.reflected_inertia_kg_m2 + P.ankle_side_inertia_kg_m2
    assert inertia == pytest.approx(expected, rel=0.05)
    assert m.coulomb_a > 0.0 and m.viscous_a_per_rad_s > 0.0


def test_unloaded_motion_reads_no_torque_the_constant_idle_reads_the_inertia() -> None:
    tr = _sine_run(0.0)
    sl = slice(1000, -1000)
    meter = current_torque_nm(tr, P, KT)[sl]
    const = constant_idle_torque_nm(tr, P, KT, fit_idle_model(P).coulomb_a)[sl]
    acc_torque = P.reflected_inertia_kg_m2 * np.deg2rad(12.0) * (2 * np.pi * 1.3) ** 2
    assert np.sqrt(np.mean(meter**2)) < 0.1 * acc_torque
    assert np.sqrt(np.mean(const**2)) > 0.5 * acc_torque


@pytest.mark.parametrize("load_nm", [-40.0, 40.0])
def test_loaded_motion_reads_the_load_within_the_transmission_loss(load_nm: float) -> None:
    tr = _sine_run(load_nm)
    sl = slice(1000, -1000)
    meter = current_torque_nm(tr, P, KT)[sl]
    # the plant's load is dorsiflexion-positive on the ankle: the actuator holds −load,
    # which the meter reports plantarflexion-positive as +load
    err = meter - load_nm
    assert np.sqrt(np.mean(err**2)) < 0.05 * abs(load_nm)


def test_walking_field_test_torque_within_the_seed_bound() -> None:
    cfg = FieldTestConfig(speed_mps=1.2, cycles=8, seed=1, controller="impedance",
                          replay_noise_deg=0.0)  # fmt: skip
    m = run_field_test(cfg).metrics
    assert m["torque_rms_error_pct"] <= 3.0
    assert m["torque_rms_error_pct_constant_idle"] > 2.0 * m["torque_rms_error_pct"]


def test_replay_noise_is_checked_and_used() -> None:
    with pytest.raises(FieldTestError, match="replay noise"):
        FieldTestConfig(replay_noise_deg=-1.0)
    quiet = run_field_test(FieldTestConfig(cycles=4, seed=1, replay_noise_deg=0.0)).metrics
    noisy = run_field_test(FieldTestConfig(cycles=4, seed=1, replay_noise_deg=3.0)).metrics
    assert noisy["angle_rms_error_deg"] > quiet["angle_rms_error_deg"] + 0.5

"""One simulated walk: a synthetic trial, the estimator over its IMU, the controller's plan,
the driver loop on the plant. No scoring here (that is :mod:`anklegait.control.fieldtest`);
the controllers' optimisation runs its training strides through the same function.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from anklegait.control.controllers.base import Controller, LoopContext, LoopPlan
from anklegait.control.controllers.plans import rate_limit_rad_s
from anklegait.control.estimator import GaitEstimator, LabelReplayEstimator, estimate_all
from anklegait.control.midlevel import MidLevel
from anklegait.control.servo import ServoTrace, hold, run_servo
from anklegait.sim.ankle_load import AnkleLoad
from anklegait.sim.components import Prosthesis
from anklegait.sim.plant import Plant

Array = NDArray[np.float64]

WARMUP_CYCLES = 2
DRIVER_RATE_HZ = 1000.0
FRAME_RATE_HZ = 100.0


@dataclass(frozen=True)
class Trial:
    """A synthetic constant-speed trial: IMU (n, 6) and labels (n, 4) at 100 Hz, and the
    biological reference per driver period (phase %, speed m/s, angle deg, velocity rad/s,
    moment Nm, the stance load Nm that the plant sees)."""

    speed_mps: float
    seed: int
    stride_s: float
    imu: Array
    labels: Array
    phase_pct: Array
    speed: Array
    bio_angle_deg: Array
    bio_velocity_rad_s: Array
    bio_torque_nm: Array
    load_nm: Array

    @property
    def per(self) -> int:
        """Driver periods per frame."""
        return round(DRIVER_RATE_HZ / FRAME_RATE_HZ)


def _to_driver_rate(x100: Array, n: int, per: int, wrap: float | None = None) -> Array:
    t100 = np.arange(x100.size) * per
    t = np.arange(n, dtype=float)
    if wrap is None:
        return np.asarray(np.interp(t, t100, x100), dtype=np.float64)
    u = np.unwrap(x100 * 2 * np.pi / wrap)
    return np.asarray(np.mod(np.interp(t, t100, u) * wrap / (2 * np.pi), wrap), np.float64)


@functools.lru_cache(maxsize=64)
def make_trial(
    speed_mps: float, cycles: int, seed: int, body_mass_kg: float, load: AnkleLoad
) -> Trial:
    """The trial of a field test (cached: deterministic in its arguments)."""
    from anklegait.data.schema import IMU_COLUMNS, LABEL_COLUMNS
    from anklegait.data.synth import load_template, synthesize_cohort

    spm = float(load_template().cadence_spm(np.array([speed_mps]))[0])
    stride_s = 60.0 / spm
    dur = (cycles + WARMUP_CYCLES + 1.5) * stride_s
    ds = synthesize_cohort(
        n_subjects=1, speeds_mps=[speed_mps], ramps=False, seed=seed, duration_s=dur
    )
    f = ds.frame
    imu = f[list(IMU_COLUMNS)].to_numpy(float)
    labels = f[list(LABEL_COLUMNS)].to_numpy(float)
    per = round(DRIVER_RATE_HZ / FRAME_RATE_HZ)
    n = labels.shape[0] * per
    phase = _to_driver_rate(labels[:, 0], n, per, wrap=100.0)
    speed = _to_driver_rate(labels[:, 1], n, per)
    bio_torque = np.asarray(load.moment_nm(phase, speed, body_mass_kg), dtype=np.float64)
    stance = load.in_stance(phase, speed)
    return Trial(
        speed_mps, seed, stride_s, imu, labels, phase, speed,
        _to_driver_rate(labels[:, 2], n, per),
        np.deg2rad(_to_driver_rate(labels[:, 3], n, per)),
        bio_torque, np.where(stance, bio_torque, 0.0),
    )  # fmt: skip


@dataclass(frozen=True)
class Walk:
    """A simulated walk: the plan the controller made, the trace and the estimates."""

    plan: LoopPlan
    trace: ServoTrace
    estimates: Array
    plant: Plant


def estimator_latency_s(est: GaitEstimator) -> float:
    """How late the estimator's output is (s), as the estimator states it (0 if silent)."""
    return float(getattr(est, "latency_s", 0.0))


def replay_estimator(
    trial: Trial, delay_s: float = 0.02, noise_deg: float = 1.0
) -> LabelReplayEstimator:
    """The label-replay stand-in of a trial (seeded by the trial's seed): ``noise_deg`` of
    smooth angle noise (sd) and 10 °/s of velocity noise per degree."""
    return LabelReplayEstimator(
        trial.labels, delay_s=delay_s, seed=trial.seed, angle_noise_deg=noise_deg,
        velocity_noise_dps=10.0 * noise_deg,
    )  # fmt: skip


def walk(
    p: Prosthesis,
    controller: Controller,
    trial: Trial,
    load: AnkleLoad,
    body_mass_kg: float,
    estimates: Array,
    latency_s: float,
) -> Walk:
    """Run the fitted ``controller`` over ``trial`` with the given 100 Hz ``estimates``."""
    n = trial.labels.shape[0] * trial.per
    ctx = LoopContext(p, load, body_mass_kg, estimates, latency_s, n,
                      FRAME_RATE_HZ, DRIVER_RATE_HZ)  # fmt: skip
    plan = controller.plan(ctx)
    plant = Plant(p, ankle_angle_rad=float(plan.ref_frames[0, 0]))
    tr = run_servo(plant, plan.gains, plan.ref_frames[:, 0], plan.ref_frames[:, 1],
                   trial.load_nm, FRAME_RATE_HZ, feedback=plan.feedback, law=plan.law)  # fmt: skip
    return Walk(plan, tr, estimates, plant)


def estimates_of(est: GaitEstimator, trial: Trial) -> Array:
    """The estimator's (n, 4) output over the trial's IMU, from a reset."""
    return estimate_all(est, trial.imu, FRAME_RATE_HZ)


def own_reference_deg(p: Prosthesis, estimates: Array, n: int, per: int) -> Array:
    """The estimator's own reference (deg) per driver period: its angle through the middle
    level, un-previewed and ungoverned (the seed's "Bio" curve is the network's output)."""
    frames = MidLevel(rate_limit_rad_s(p), p.motion_range_deg).run(estimates)
    return np.rad2deg(hold(frames[:, 0], n, per, frames[:, 1], 1.0 / DRIVER_RATE_HZ))

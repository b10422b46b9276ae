"""Building blocks of the controllers' plans: references, feed-forward torques, friction."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from anklegait.control.controllers.base import ControllerError, LoopContext
from anklegait.control.controllers.learned import (
    INERTIAL_CHOICES,
    LearnedInertia,
    learned_acceleration,
)
from anklegait.control.governor import Envelope, govern, stride_frames
from anklegait.control.midlevel import MidLevel
from anklegait.control.reference import (
    acceleration_deg_s2,
    expected_load_nm,
    phase_at_driver_rate,
    phase_rate_pct_s,
    preview,
    stride_time_s,
)
from anklegait.control.servo import hold
from anklegait.sim.components import Prosthesis

Array = NDArray[np.float64]

#: Velocity (rad/s at the ankle) over which the Coulomb feed-forward's sign is smoothed.
FRICTION_SMOOTHING_RAD_S = 0.02


def rate_limit_rad_s(p: Prosthesis) -> float:
    """No-load ankle speed at the bus voltage (rad/s): the middle level's rate limit."""
    return p.battery.voltage_v / p.motor.torque_constant_nm_per_a / p.ratio


def driver_latency_s(ctx: LoopContext) -> float:
    """The driver's own latency (s): one period of computation + half a period of ZOH."""
    return 1.5 / ctx.driver_rate_hz


@dataclass(frozen=True)
class References:
    """Reference frames (rad, rad/s) after the middle level and the governor, and per
    driver period: phase (%), speed (m/s), reference velocity (rad/s) and acceleration
    (rad/s²), the expected external load (Nm); the governor's scale per frame."""

    frames: Array
    phase_pct: Array
    speed_mps: Array
    velocity_rad_s: Array
    acceleration_rad_s2: Array
    load_nm: Array
    scale: Array


def references(
    ctx: LoopContext, lead_s: float, governed: bool, inertial: str = "template",
    learning: LearnedInertia | None = None,
) -> References:  # fmt: skip
    """The run's references, ``lead_s`` ahead of the estimates (0 = as estimated); the
    inertial acceleration from the load model's template at the estimated phase or, with
    ``inertial="learned"``, from the reference's own past strides (:mod:`.learned`, the
    template during its warm-up)."""
    if inertial not in INERTIAL_CHOICES:
        raise ControllerError(f"inertial: must be one of {INERTIAL_CHOICES}, got {inertial!r}")
    p, load = ctx.prosthesis, ctx.load
    est = preview(ctx.estimates, load, lead_s)
    mid = MidLevel(rate_limit_rad_s(p), p.motion_range_deg, ctx.frame_rate_hz)
    frames = mid.run(est)
    ok = np.isfinite(est).all(axis=1)
    acc_f = np.where(ok, np.deg2rad(acceleration_deg_s2(load, est[:, 0], est[:, 1])), 0.0)
    rate = phase_rate_pct_s(load, est[:, 1])
    learned = None
    if inertial == "learned":
        spec = learning if learning is not None else LearnedInertia()
        valid = np.asarray(ok, dtype=np.bool_)
        learned = learned_acceleration(frames[:, 0], est[:, 0], rate, valid, ctx.frame_rate_hz,
                                       spec)  # fmt: skip
        acc_f = np.where(learned[2], learned[0], acc_f)
    load_f = expected_load_nm(load, est[:, 0], est[:, 1], ctx.body_mass_kg)
    scale = np.ones(frames.shape[0])
    if governed:
        stride = float(np.median(stride_time_s(load, est[ok, 1]))) if ok.any() else 1.0
        frames_per_stride = stride_frames(stride, ctx.frame_rate_hz)
        ang, vel, acc_f, scale = govern(
            Envelope.of(p), frames[:, 0], frames[:, 1], acc_f, load_f, frames_per_stride
        )
        frames = np.column_stack([ang, vel])
    n, per = ctx.n_driver, ctx.per
    phase = phase_at_driver_rate(est, load, n, per, ctx.driver_rate_hz)
    speed = hold(est[:, 1], n, per)
    frame_s = 1.0 / ctx.frame_rate_hz

    def model(ph: Array) -> tuple[Array, Array]:
        acc = np.where(ok, np.deg2rad(acceleration_deg_s2(load, ph, est[:, 1])), 0.0)
        return acc, expected_load_nm(load, np.where(ok, ph, np.nan), est[:, 1], ctx.body_mass_kg)

    # the model at each frame's phase and one frame ahead (a prediction, so causal), linear
    # in between: the 1 kHz feed-forward without evaluating the model 1000 times a second
    ahead = est[:, 0] + rate * frame_s
    (acc0, load0), (acc1, load1) = model(est[:, 0]), model(ahead)
    if learned is not None:
        acc0, acc1 = np.where(learned[2], learned[0], acc0), np.where(learned[2], learned[1], acc1)
    acc = within_frames(acc0, acc1, n, per) * hold(scale, n, per)
    return References(
        frames=frames,
        phase_pct=phase,
        speed_mps=speed,
        velocity_rad_s=hold(frames[:, 1], n, per),
        acceleration_rad_s2=acc,
        load_nm=within_frames(load0, load1, n, per),
        scale=scale,
    )


def within_frames(at_frame: Array, next_frame: Array, n: int, per: int) -> Array:
    """Per driver period: linear from each frame's value to its one-frame-ahead value."""
    k = np.arange(n)
    fr = np.minimum(k // per, at_frame.size - 1)
    u = (k - fr * per) / per
    return np.asarray(at_frame[fr] + u * (next_frame[fr] - at_frame[fr]), dtype=np.float64)


def friction_nm(p: Prosthesis, velocity_rad_s: Array, load_nm: Array, motor_side: bool) -> Array:
    """The drive train's friction at the ankle (Nm) at ``velocity_rad_s``: the motor's
    Coulomb drag and the transmission's load-dependent loss (smoothed sign), viscous
    friction of the motor side (and of the ankle side unless ``motor_side``)."""
    n = p.ratio
    coulomb = p.motor.coulomb_friction_nm * n + (1.0 - p.efficiency) * np.abs(load_nm)
    visc = p.motor.viscous_friction_nm_s_per_rad * n * n
    if not motor_side:
        visc += p.belt.ankle_viscous_friction_nm_s_per_rad
    sign = np.tanh(velocity_rad_s / FRICTION_SMOOTHING_RAD_S)
    return np.asarray(coulomb * sign + visc * velocity_rad_s, dtype=np.float64)


def torque_per_amp_nm(p: Prosthesis) -> float:
    """Ankle torque per amp of q-axis current (Nm/A)."""
    return p.motor.torque_constant_nm_per_a * p.ratio


def lowpass_alpha(cutoff_hz: float, rate_hz: float) -> float:
    """First-order discrete low-pass coefficient for ``cutoff_hz`` at ``rate_hz``."""
    dt = 1.0 / rate_hz
    return dt / (dt + 1.0 / (2.0 * math.pi * cutoff_hz))

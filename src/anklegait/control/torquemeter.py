"""Ankle torque from the motor current, as a lab measures it on a rigid actuator.

The seed computes torque "from the motor's current minus the idle current without load" and
blames its torque error on an inaccurate idle current (§IV.C). The idle current of a geared
actuator is not a constant: unloaded, the motor still accelerates the reflected inertia
(about 0.18 kg·m² at the ankle here, larger than the foot's) and overcomes drag. So the meter
here is calibrated the way a bench test would be, and never on the strides it scores:

1. **Calibration without load.** The unloaded actuator follows a chirp (0.3-4 Hz, ±15°,
   20 s) under the tuned PID; a least-squares fit of its current against the encoder's
   acceleration, velocity and a smoothed sign of velocity gives the idle current as a
   function of motion (:class:`IdleCurrentModel`).
2. **Measurement.** The current and that idle current, both low-passed (2nd-order
   Butterworth, zero phase, ``cutoff_hz``: the gait's content is below 10 Hz; the driver
   loop's current ripple is not torque the foot feels), times Kt × ratio; then the
   transmission's catalogue efficiency η (planetary × belt) by the direction of the power:
   η of the motor's torque reaches the ankle while the actuator delivers power, 1/η while
   the ankle drives it back.

The seed's constant idle current stays available (:func:`constant_idle_torque_nm`) so the
two readings can be compared.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from anklegait.control.servo import ServoTrace, run_servo
from anklegait.control.tuning import tuned
from anklegait.sim.components import Prosthesis
from anklegait.sim.plant import Plant

Array = NDArray[np.float64]

#: The driver loop's rate (Hz) the traces are sampled at.
RATE_HZ = 1000.0
#: Low-pass cutoff (Hz) of the current and idle current before they become torque.
CUTOFF_HZ = 15.0
#: Velocity (rad/s at the ankle) over which the Coulomb term's sign is smoothed.
SIGN_WIDTH_RAD_S = 0.05
#: Samples of the encoder-derivative moving averages (9 ms at 1 kHz).
SMOOTH_SAMPLES = 9


@dataclass(frozen=True)
class IdleCurrentModel:
    """Idle current (A) = inertia × α + viscous × ω + coulomb × sgn(ω) + offset, with α
    (rad/s²) and ω (rad/s) of the encoder's ankle angle."""

    inertia_a_per_rad_s2: float
    viscous_a_per_rad_s: float
    coulomb_a: float
    offset_a: float

    def current_a(self, encoder_ankle_rad: Array) -> Array:
        """The idle current (A) of this motion (1 kHz encoder angle, rad)."""
        w, a, sgn = _motion(encoder_ankle_rad)
        out = self.inertia_a_per_rad_s2 * a
        out += self.viscous_a_per_rad_s * w
        out += self.coulomb_a * sgn
        out += self.offset_a
        return out


def _smooth(x: Array) -> Array:
    return np.convolve(x, np.ones(SMOOTH_SAMPLES) / SMOOTH_SAMPLES, mode="same")


def _motion(encoder_ankle_rad: Array) -> tuple[Array, Array, Array]:
    """Velocity (rad/s), acceleration (rad/s²) and the smoothed sign of velocity."""
    dt = 1.0 / RATE_HZ
    w = _smooth(np.gradient(encoder_ankle_rad, dt))
    a = _smooth(np.gradient(w, dt))
    sgn = np.minimum(np.maximum(w * (1.0 / SIGN_WIDTH_RAD_S), -1.0), 1.0)
    return w, a, sgn


def _features(encoder_ankle_rad: Array) -> Array:
    w, a, sgn = _motion(encoder_ankle_rad)
    return np.column_stack([a, w, sgn, np.ones_like(w)])


def calibration_run(p: Prosthesis, seconds: float = 20.0) -> ServoTrace:
    """The unloaded chirp (0.3-4 Hz, ±15°) under the tuned PID: the bench's idle test."""
    dt = 1.0 / RATE_HZ
    t = np.arange(0.0, seconds, dt)
    f_hz = 0.3 + (4.0 - 0.3) * t / t[-1]
    phase = 2.0 * np.pi * np.cumsum(f_hz) * dt
    amp = np.deg2rad(15.0)
    ref = amp * np.sin(phase)
    vel = amp * np.cos(phase) * 2.0 * np.pi * f_hz
    per = round(RATE_HZ / 100.0)
    return run_servo(Plant(p), tuned(p).gains, ref[::per], vel[::per], np.zeros(t.size))


@functools.lru_cache(maxsize=32)
def fit_idle_model(p: Prosthesis) -> IdleCurrentModel:
    """Least-squares idle-current model from :func:`calibration_run` (cached per drive
    train: the run is deterministic)."""
    tr = calibration_run(p)
    edge = 200  # the filters' start and end transients
    x = _features(tr.encoder_ankle_rad)[edge:-edge]
    coef, *_ = np.linalg.lstsq(x, tr.current_a[edge:-edge], rcond=None)
    return IdleCurrentModel(*(float(c) for c in coef))


def _lowpass(x: Array, cutoff_hz: float) -> Array:
    from scipy.signal import butter, filtfilt

    b, a = butter(2, cutoff_hz / (RATE_HZ / 2.0))
    return np.asarray(filtfilt(b, a, x, axis=-1), dtype=np.float64)


def current_torque_nm(
    tr: ServoTrace,
    p: Prosthesis,
    kt_nm_per_a: float,
    model: IdleCurrentModel | None = None,
    cutoff_hz: float = CUTOFF_HZ,
) -> Array:
    """Ankle torque (Nm, plantarflexion-positive) from the trace's current; see the module
    docstring. ``kt_nm_per_a`` is the torque constant the lab believes (the datasheet's)."""
    model = model if model is not None else fit_idle_model(p)
    raw = np.vstack([tr.current_a - model.current_a(tr.encoder_ankle_rad),
                     np.gradient(tr.encoder_ankle_rad, 1.0 / RATE_HZ)])  # fmt: skip
    net, w = _lowpass(raw, cutoff_hz)
    motor_side = -kt_nm_per_a * p.ratio * net
    eta = p.efficiency
    # power to the ankle: plantarflexion-positive torque × plantarflexion velocity (−w)
    return np.where(motor_side * w < 0.0, motor_side * eta, motor_side / eta)


def constant_idle_torque_nm(tr: ServoTrace, p: Prosthesis, kt_nm_per_a: float,
                            idle_a: float) -> Array:  # fmt: skip
    """The seed's literal reading: (current − a constant idle current × sgn ω) × Kt × ratio
    (Nm, plantarflexion-positive), unfiltered."""
    return -kt_nm_per_a * p.ratio * (tr.current_a - idle_a * np.sign(tr.motor_velocity_rad_s))

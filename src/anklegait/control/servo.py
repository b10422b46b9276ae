"""The driver loop: position PID (1 kHz) + plant, fused into one scalar-Python loop.

Speed without a compiler: the loop body inlines the PID law of
:func:`anklegait.control.lowlevel.pid_update` and calls the step of
:func:`anklegait.sim.plant.make_stepper`
(a plain function on float tuples: no attribute look-ups, no numpy scalars) and writes into
preallocated lists; everything before and after
(references, load, measurement processing) is vectorised numpy. The tests check that this
loop gives the same trajectory as stepping :class:`~anklegait.sim.plant.Plant` and
:class:`~anklegait.control.lowlevel.PositionPid` one call at a time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from anklegait.control.lowlevel import PidGains, saturate
from anklegait.sim.plant import Plant, make_stepper, substeps

Array = NDArray[np.float64]

#: Resolution of the SEA's deflection sensor (rad). ASSUMPTION: a 14-bit absolute encoder
#: across the spring (0.022°).
DEFLECTION_QUANTUM_RAD = 2.0 * math.pi / 16384


@dataclass(frozen=True)
class ServoTrace:
    """1 kHz records of a driver-loop run (SI units, ankle frame unless named)."""

    time_s: Array
    ref_rad: Array
    ankle_angle_rad: Array  # true
    encoder_ankle_rad: Array  # motor encoder / ratio (quantised)
    measured_ankle_rad: Array  # encoder − measured deflection (= encoder when rigid)
    deflection_rad: Array  # measured spring deflection (0 when rigid)
    motor_velocity_rad_s: Array
    current_a: Array
    voltage_v: Array
    ankle_velocity_rad_s: Array


def run_servo(
    plant: Plant,
    gains: PidGains,
    ref_angle_rad: Array,
    ref_velocity_rad_s: Array,
    load_torque_nm: Array,
    frame_rate_hz: float = 100.0,
    current_ff_a: Array | None = None,
    feedback: str = "output",
) -> ServoTrace:
    """Run the loop for ``load_torque_nm.size`` driver periods.

    ``ref_*`` are middle-level frames at ``frame_rate_hz``; between frames the reference is
    extrapolated with the frame's velocity (first-order hold). ``load_torque_nm`` is the
    external ankle torque per driver period (dorsiflexion positive). ``current_ff_a``: an
    optional current feed-forward per frame (A), added to the PID output before saturation.
    ``feedback`` (SEA): "output" = encoder − measured deflection, "motor" = encoder only.
    """
    dt = gains.dt_s
    n = int(load_torque_nm.size)
    per = round(gains.rate_hz / frame_rate_hz)
    k_idx = np.arange(n)
    fr = np.minimum(k_idx // per, ref_angle_rad.size - 1)
    ref = ref_angle_rad[fr] + ref_velocity_rad_s[fr] * (k_idx - fr * per) * dt
    rv = ref_velocity_rad_s[fr]
    ff = np.zeros(n) if current_ff_a is None else np.asarray(current_ff_a, float)[fr]
    prm = plant.params
    ratio = prm[5]
    rigid = bool(prm[17])
    on_encoder = rigid or feedback == "motor"
    quantum = 2.0 * math.pi / plant.prosthesis.encoder_counts_per_rev
    qd = DEFLECTION_QUANTUM_RAD
    m = substeps(prm, dt)
    h = dt / m
    kp, ki_dt, kd, alpha, imax = gains.as_tuple()
    inv_dt = 1.0 / dt
    x = plant.raw
    step = make_stepper(prm)
    iq, iqd = 1.0 / quantum, 1.0 / qd
    last = round(x[0] * iq) * quantum / ratio
    integ = vf = u_prev = 0.0
    refs, rvs, loads, ffs = ref.tolist(), rv.tolist(), load_torque_nm.tolist(), ff.tolist()
    th_m, th_a, w_m, cur, volt, w_a = ([0.0] * n for _ in range(6))
    for k in range(n):
        # measurement: quantised encoder (and deflection sensor with the SEA)
        enc = round(x[0] * iq) * quantum / ratio
        y = enc if on_encoder else enc - round((x[0] / ratio - x[2]) * iqd) * qd
        # the PID of lowlevel.pid_update, inlined but for its saturation (tests check they agree)
        e = refs[k] - y
        vf += alpha * ((enc - last) * inv_dt - vf)
        last = enc
        u, integ = saturate(kp * e + integ + kd * (rvs[k] - vf) + ffs[k], e, integ, ki_dt, imax)
        if m == 1:
            x = step(x, u_prev, loads[k], h)
        else:
            for _ in range(m):
                x = step(x, u_prev, loads[k], h)
        u_prev = u
        th_m[k], w_m[k], th_a[k], w_a[k], cur[k], volt[k] = x[0], x[1], x[2], x[3], x[4], x[6]
    plant.raw = x
    plant.time_s += n * dt
    tm = np.asarray(th_m)
    enc_a = np.round(tm / quantum) * quantum / ratio
    ta = np.asarray(th_a)
    defl = np.zeros(n) if rigid else np.round((tm / ratio - ta) / qd) * qd
    return ServoTrace(
        time_s=np.asarray((k_idx + 1) * dt, dtype=np.float64),
        ref_rad=ref,
        ankle_angle_rad=ta,
        encoder_ankle_rad=enc_a,
        measured_ankle_rad=enc_a - defl,
        deflection_rad=defl,
        motor_velocity_rad_s=np.asarray(w_m),
        current_a=np.asarray(cur),
        voltage_v=np.asarray(volt),
        ankle_velocity_rad_s=np.asarray(w_a),
    )

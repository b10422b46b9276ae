"""The fused driver loop equals the step-by-step objects."""

from __future__ import annotations

import math

import numpy as np
import pytest

from anklegait.control.fieldtest import tuned
from anklegait.control.lowlevel import PositionPid
from anklegait.control.servo import DEFLECTION_QUANTUM_RAD, run_servo
from anklegait.sim.components import default_prosthesis
from anklegait.sim.plant import Plant


@pytest.mark.parametrize("actuator", ["rigid", "sea"])
def test_fused_loop_equals_objects(actuator: str) -> None:
    p = default_prosthesis(actuator)  # type: ignore[arg-type]
    g = tuned(p).gains
    n = 600
    t = np.arange(n // 10) / 100.0
    ra, rv = 0.3 * np.sin(2 * np.pi * 1.5 * t), 0.3 * 2 * np.pi * 1.5 * np.cos(2 * np.pi * 1.5 * t)
    load = 60.0 * np.sin(np.arange(n) * 0.01)
    fused = run_servo(Plant(p), g, ra, rv, load)
    plant, pid = Plant(p), PositionPid(g)
    q = 2 * math.pi / p.encoder_counts_per_rev
    u_prev = 0.0
    angles = []
    for k in range(n):
        s = plant.state
        enc = round(s.motor_angle_rad / q) * q / p.ratio
        if k == 0:
            pid.reset(enc)
        d = 0.0 if p.spring.rigid else round(s.spring_deflection_rad / DEFLECTION_QUANTUM_RAD)
        y = enc - d * DEFLECTION_QUANTUM_RAD
        f = k // 10
        u = pid.step(ra[f] + rv[f] * (k % 10) * g.dt_s, rv[f], y, enc)
        angles.append(plant.step(u_prev, g.dt_s, float(load[k])).ankle_angle_rad)
        u_prev = u
    np.testing.assert_allclose(fused.ankle_angle_rad, angles, rtol=0, atol=1e-12)

"""A minimal physical stand-in for the prosthesis plant and the driver's position PID.

Used when ``anklegait.sim`` is not installed in this tree; same step API. A current-driven
motor (first-order current loop, current limit) on a rigid drive train to the ankle, with the
reflected rotor inertia, viscous and Coulomb friction, and a first-order winding thermal
model. Figures are the AK10-9 ones of ``docs/hardware.md`` (Kt 0.16 Nm/A rotor side, 9:1,
83:18 belt, rotor inertia 1002 g·cm², phase resistance 0.0655 Ω); friction and thermal
figures are assumptions, stated here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

PLANETARY = 9.0
BELT = 83.0 / 18.0


@dataclass(frozen=True)
class StandinParams:
    """Stand-in plant parameters (SI units; friction and thermal figures are assumptions)."""

    kt_nm_per_a: float = 0.16
    rotor_inertia_kg_m2: float = 1.002e-4
    foot_inertia_kg_m2: float = 0.01
    viscous_nm_s_per_rad: float = 0.5  # at the ankle (assumed)
    coulomb_nm: float = 0.8  # at the ankle (assumed)
    current_limit_a: float = 30.0
    current_tau_s: float = 0.0005
    resistance_ohm: float = 0.0655 * 1.5
    thermal_resistance_k_per_w: float = 1.5  # assumed
    thermal_capacity_j_per_k: float = 300.0  # assumed
    ambient_c: float = 25.0
    bus_voltage_v: float = 24.0

    @property
    def ratio(self) -> float:
        """Rotor to ankle."""
        return PLANETARY * BELT

    @property
    def ankle_inertia_kg_m2(self) -> float:
        """Reflected rotor inertia plus the foot."""
        return self.rotor_inertia_kg_m2 * self.ratio**2 + self.foot_inertia_kg_m2


@dataclass(frozen=True)
class StandinState:
    """State of the stand-in plant (rad, rad/s, A, V, °C)."""

    motor_angle_rad: float
    motor_velocity_rad_s: float
    ankle_angle_rad: float
    ankle_velocity_rad_s: float
    current_a: float
    voltage_v: float
    winding_temp_c: float


class StandinPlant:
    """Rigid drive train: ``J θ̈ = N kt i − b θ̇ − c sign(θ̇) + τ_load`` at the ankle."""

    def __init__(self, params: StandinParams = StandinParams(), ankle_angle_rad: float = 0.0):
        self.p = params
        self._th, self._w, self._i = ankle_angle_rad, 0.0, 0.0
        self._temp = params.ambient_c

    def step(self, current_a: float, dt_s: float, load_torque_nm: float = 0.0) -> StandinState:
        """Advance ``dt_s`` (semi-implicit Euler; friction cannot reverse the motion)."""
        if not (math.isfinite(current_a) and math.isfinite(load_torque_nm)):
            raise ValueError("StandinPlant.step: inputs must be finite")
        p = self.p
        cmd = max(-p.current_limit_a, min(p.current_limit_a, current_a))
        self._i += (cmd - self._i) * min(1.0, dt_s / p.current_tau_s)
        tau = p.ratio * p.kt_nm_per_a * self._i + load_torque_nm
        j, b = p.ankle_inertia_kg_m2, p.viscous_nm_s_per_rad
        w_free = (self._w * j + tau * dt_s) / (j + b * dt_s)
        dw_c = p.coulomb_nm * dt_s / j
        self._w = 0.0 if abs(w_free) <= dw_c else w_free - math.copysign(dw_c, w_free)
        self._th += self._w * dt_s
        heat = (
            p.resistance_ohm * self._i**2
            - (self._temp - p.ambient_c) / p.thermal_resistance_k_per_w
        )
        self._temp += heat * dt_s / p.thermal_capacity_j_per_k
        return self.state

    @property
    def state(self) -> StandinState:
        """The present state."""
        n = self.p.ratio
        v = self.p.resistance_ohm * self._i + self.p.kt_nm_per_a * self._w * n
        return StandinState(self._th * n, self._w * n, self._th, self._w, self._i, v, self._temp)


class StandinPid:
    """PD + integral with clamping anti-windup, in A per ankle rad (1 kHz driver loop)."""

    def __init__(
        self,
        kp_a_per_rad: float = 60.0,
        ki_a_per_rad_s: float = 100.0,
        kd_a_s_per_rad: float = 1.5,
        current_limit_a: float = 30.0,
    ) -> None:
        self.kp, self.ki, self.kd, self.limit = (
            kp_a_per_rad,
            ki_a_per_rad_s,
            kd_a_s_per_rad,
            current_limit_a,
        )
        self._integral = 0.0
        self._prev: float | None = None

    def reset(self, initial_position_rad: float = 0.0) -> None:
        """Clear the integral and the derivative memory."""
        self._integral, self._prev = 0.0, initial_position_rad

    def step(self, ref_rad: float, ref_vel_rad_s: float, y_rad: float, pos_v_rad: float) -> float:
        """Current (A) for one period; ``pos_v_rad`` is the position whose difference gives
        the velocity (as in ``anklegait.control.lowlevel``)."""
        e = ref_rad - y_rad
        prev = pos_v_rad if self._prev is None else self._prev
        self._prev = pos_v_rad
        vel = (pos_v_rad - prev) / 0.001
        u = self.kp * e + self.kd * (ref_vel_rad_s - vel) + self._integral
        if abs(u) < self.limit:
            self._integral += self.ki * e * 0.001
        return max(-self.limit, min(self.limit, u))

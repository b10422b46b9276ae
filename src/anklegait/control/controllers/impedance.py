"""Phase-indexed impedance control, the form the field's powered ankles (and the
Open-Source Leg's controllers) take: stiffness and damping per gait-phase region about an
equilibrium from the estimator's reference, with the model's stance moment as feed-forward
(the equilibrium shift ``τ_ff / K`` that a hand-tuned impedance controller encodes in its
equilibrium angles)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from anklegait.control.controllers.base import ControllerError, LoopContext
from anklegait.control.controllers.plans import References, friction_nm
from anklegait.control.controllers.torque import TorqueController
from anklegait.control.ticktable import TickTable
from anklegait.sim.components import Prosthesis

Array = NDArray[np.float64]

#: Regions: early stance (heel strike to half of stance), late stance (push-off), swing.
REGIONS = ("early stance", "late stance", "swing")
#: Start of each region's stiffness (Nm/rad, ~3.5 Nm/deg: the OSL's published range)
#: and damping ratio on the reflected inertia.
START_STIFFNESS_NM_PER_RAD = 200.0
START_DAMPING_RATIO = 0.7


def region_index(phase_pct: Array, toe_off_pct: Array) -> NDArray[np.intp]:
    """0, 1, 2 for early stance, late stance, swing."""
    ph = np.nan_to_num(phase_pct)
    return np.where(ph >= toe_off_pct, 2, np.where(ph >= 0.5 * toe_off_pct, 1, 0)).astype(np.intp)


class Impedance(TorqueController):
    """``τ = τ_ff + K_r·(θ_ref − θ) + B_r·(ω_ref − ω)``, region ``r`` from the estimated
    phase and the load model's toe-off at the estimated speed. Gains (K_0..2, B_0..2) from
    the stated start, then the seeded optimisation (:mod:`.optimise`)."""

    name = "impedance"

    def start_gains(self, p: Prosthesis) -> Array:
        """Three stiffnesses then three dampings."""
        j = p.reflected_inertia_kg_m2 + p.ankle_side_inertia_kg_m2
        k = START_STIFFNESS_NM_PER_RAD
        b = 2.0 * START_DAMPING_RATIO * math.sqrt(k * j)
        return np.array([k, k, k, b, b, b])

    def per_period_gains(self, refs: References, ctx: LoopContext) -> tuple[Array, Array]:
        """K and B of the region of each period."""
        v = np.maximum(np.nan_to_num(refs.speed_mps, nan=0.3), 0.3)
        r = region_index(refs.phase_pct, ctx.load.toe_off_pct(v))
        return self.gains_[:3][r], self.gains_[3:][r]


@dataclass(frozen=True)
class ImpedanceSetpoint:
    """One tick's impedance at the ankle: equilibrium (deg, deg/s), stiffness (Nm/rad),
    damping (Nm·s/rad), feed-forward torque (Nm, dorsiflexion positive), region."""

    angle_deg: float
    velocity_dps: float
    stiffness_nm_per_rad: float
    damping_nm_s_per_rad: float
    feedforward_nm: float
    region: int


def impedance_setpoint(
    ctrl: Impedance, table: TickTable, body_mass_kg: float,
    estimate: tuple[float, float, float, float], lead_s: float,
) -> ImpedanceSetpoint:  # fmt: skip
    """The fitted ``ctrl``'s law for one estimate (phase %, speed m/s, angle deg, velocity
    deg/s) as a tick-rate loop sends it to a driver that closes it (the hardware loop's
    MIT mode): the estimate previewed by ``lead_s`` along the load model's ``table``, the
    region's gains, and the feed-forward of the field test's plan (the expected stance
    moment, the inertia times the model's acceleration, the drive train's friction at the
    set point's velocity)."""
    if not hasattr(ctrl, "gains_"):
        raise ControllerError("impedance: fit the controller before asking for set points")
    ph, v, ang, vel = table.preview(estimate, lead_s)
    pt = table.at(ph, v)
    r = 2 if ph >= pt.toe_off_pct else (1 if ph >= 0.5 * pt.toe_off_pct else 0)
    p = ctrl.prosthesis_
    j = p.reflected_inertia_kg_m2 + p.ankle_side_inertia_kg_m2
    ext = pt.moment_nm_per_kg * body_mass_kg
    w = math.radians(vel)
    fric = float(friction_nm(p, np.array([w]), np.array([ext]), motor_side=False)[0])
    ff = -ext + j * math.radians(pt.acceleration_dps2) + fric
    return ImpedanceSetpoint(ang, vel, float(ctrl.gains_[r]), float(ctrl.gains_[3 + r]), ff, r)

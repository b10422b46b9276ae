"""The seed's Table 1 derived from the components, and the gait demands it meets.

Derivations (hardware.md §3): continuous / peak ankle torque = the AK10-9's rated / peak
output torque (after its 9:1 planetary) × the belt ratio 83/18; the paper rounds the ratio to
4.6, which gives exactly its 82.8 / 220.8 Nm (both are printed). Peak ankle speed at the bus
voltage: no-load ``V/(k·N)``, and at the rated current ``(V − R·I)/(k·N)``. Demands per speed
come from the biological ankle-load template (moment, angular velocity, power) × body mass.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from anklegait.sim.ankle_load import AnkleLoad
from anklegait.sim.components import Prosthesis

#: Table 1 of the seed paper (prosthesis column) and the biological ankle's column.
PAPER_TABLE1 = {
    "ratio": 4.6,
    "motion_range_deg": 50.0,
    "mass_kg": 2.9,
    "bus_voltage_v": 24.0,
    "battery_mah": 3000.0,
    "continuous_torque_nm": 82.8,
    "peak_torque_nm": 220.8,
    "peak_speed_rad_s": 5.65,
    "torque_constant_nm_per_a": 0.16,
}
BIOLOGICAL_TABLE1 = {
    "motion_range_deg": "-50 (plantarflexion) to 20 (dorsiflexion) [32]",
    "mass_kg": "0.048 × body mass [33]",
    "peak_torque_nm": "200 [34]",
    "peak_speed_rad_s": "3.5 [35]",
}
#: Speeds (m/s) of the demand check: walking and running.
DEMAND_SPEEDS = (0.8, 1.2, 1.5, 1.8, 2.5, 3.2, 3.9, 4.5)


@dataclass(frozen=True)
class SpecSheet:
    """Table 1 as derived from the components (SI units)."""

    ratio: float
    paper_ratio: float
    continuous_torque_nm: float
    peak_torque_nm: float
    continuous_torque_paper_ratio_nm: float
    peak_torque_paper_ratio_nm: float
    continuous_torque_after_belt_loss_nm: float
    torque_constant_nm_per_a: float
    kv_rpm_per_v: float
    peak_speed_rad_s: float
    speed_at_rated_torque_rad_s: float
    peak_power_w: float
    rated_current_a: float
    peak_current_a: float
    motion_range_deg: float
    mass_kg: float
    bus_voltage_v: float
    battery_mah: float
    reflected_inertia_kg_m2: float
    actuator: str
    spring_stiffness_nm_per_deg: float | None

    def as_dict(self) -> dict[str, float | str | None]:
        """JSON-ready dictionary (the four contract keys among them)."""
        return dict(self.__dict__)


def derive_spec(p: Prosthesis) -> SpecSheet:
    """Table 1 from the components of ``p``."""
    m, belt, bat = p.motor, p.belt, p.battery
    k, n = m.torque_constant_nm_per_a, p.ratio
    v = bat.voltage_v
    i_rated, i_peak = p.rated_current_a, p.peak_current_a
    return SpecSheet(
        ratio=belt.ratio,
        paper_ratio=round(belt.ratio, 1),
        continuous_torque_nm=m.rated_output_torque_nm * belt.ratio,
        peak_torque_nm=m.peak_output_torque_nm * belt.ratio,
        continuous_torque_paper_ratio_nm=m.rated_output_torque_nm * round(belt.ratio, 1),
        peak_torque_paper_ratio_nm=m.peak_output_torque_nm * round(belt.ratio, 1),
        continuous_torque_after_belt_loss_nm=m.rated_output_torque_nm
        * belt.ratio
        * belt.efficiency,
        torque_constant_nm_per_a=k,
        kv_rpm_per_v=m.kv_rpm_per_v,
        peak_speed_rad_s=v / k / n,
        speed_at_rated_torque_rad_s=(v - m.resistance_ohm * i_rated) / k / n,
        peak_power_w=_peak_power_w(p),
        rated_current_a=i_rated,
        peak_current_a=i_peak,
        motion_range_deg=p.motion_range_deg,
        mass_kg=p.mass_kg,
        bus_voltage_v=v,
        battery_mah=bat.capacity_mah,
        reflected_inertia_kg_m2=p.reflected_inertia_kg_m2,
        actuator=p.kind,
        spring_stiffness_nm_per_deg=None
        if p.spring.rigid
        else p.spring.stiffness_nm_per_rad * math.pi / 180.0,
    )


def _peak_power_w(p: Prosthesis) -> float:
    """Largest ankle power on the torque-speed line within the current limit (W):
    max over i ≤ I_peak of i·(V − R·i) (electrical → mechanical, before friction)."""
    r, v = p.motor.resistance_ohm, p.battery.voltage_v
    i = min(p.peak_current_a, v / (2.0 * r))
    return i * (v - r * i)


def envelope_ok(p: Prosthesis, torque_nm: np.ndarray, speed_rad_s: np.ndarray) -> np.ndarray:
    """True where (ankle torque, ankle speed) lies inside the motor's torque-speed envelope
    at the bus voltage and current limit (motoring quadrants; friction neglected)."""
    k, n, r, v = (p.motor.torque_constant_nm_per_a, p.ratio, p.motor.resistance_ohm,
                  p.battery.voltage_v)  # fmt: skip
    i = np.abs(torque_nm) / (k * n)
    w_max = (v - r * i) / (k * n)
    return np.asarray((i <= p.peak_current_a) & (np.abs(speed_rad_s) <= w_max))


@dataclass(frozen=True)
class Demand:
    """One speed's demands against the design (SI units) and which are met."""

    speed_mps: float
    regime: str
    peak_torque_nm: float
    peak_speed_rad_s: float
    peak_power_w: float
    rms_torque_nm: float
    envelope_fraction: float
    meets_peak_torque: bool
    meets_peak_speed: bool
    meets_peak_power: bool
    meets_rms_torque: bool


def demands(
    p: Prosthesis,
    load: AnkleLoad,
    body_mass_kg: float,
    speeds_mps: tuple[float, ...] = DEMAND_SPEEDS,
) -> list[Demand]:
    """Per speed: biological peak torque, speed, power and RMS torque vs the design."""
    spec = derive_spec(p)
    out = []
    for s in speeds_mps:
        c = load.cycle(s)
        torque = c.moment_nm_per_kg * body_mass_kg
        speed = np.deg2rad(c.angular_velocity_deg_s)
        power = c.power_w_per_kg * body_mass_kg
        rms = float(np.sqrt(np.mean(torque**2)))
        pk_t = float(np.abs(torque).max())
        pk_w = float(np.abs(speed).max())
        pk_p = float(power.max())
        out.append(
            Demand(
                speed_mps=s,
                regime="run" if load.run_weight(s) >= 0.5 else "walk",
                peak_torque_nm=pk_t,
                peak_speed_rad_s=pk_w,
                peak_power_w=pk_p,
                rms_torque_nm=rms,
                envelope_fraction=float(np.mean(envelope_ok(p, torque, speed))),
                meets_peak_torque=pk_t <= spec.peak_torque_nm,
                meets_peak_speed=pk_w <= spec.peak_speed_rad_s,
                meets_peak_power=pk_p <= spec.peak_power_w,
                meets_rms_torque=rms <= spec.continuous_torque_nm,
            )
        )
    return out


TABLE1_HEADER = ("metric", "derived", "paper", "biological")
DEMAND_HEADER = ("m/s", "gait", "peak Nm", "ok", "peak rad/s", "ok", "peak W", "ok", "RMS Nm",
                 "<= continuous", "in envelope")  # fmt: skip


def table1_rows(s: SpecSheet) -> list[list[object]]:
    """Table 1 rows: metric, derived value, the paper's, the biological ankle's."""
    bio = BIOLOGICAL_TABLE1
    cont = f"{s.continuous_torque_nm:.1f} (x4.6: {s.continuous_torque_paper_ratio_nm:.1f})"
    peak = f"{s.peak_torque_nm:.1f} (x4.6: {s.peak_torque_paper_ratio_nm:.1f})"
    speed = f"{s.peak_speed_rad_s:.2f} no-load, {s.speed_at_rated_torque_rad_s:.2f} at rated"
    return [
        ["inner reduction ratio", f"{s.ratio:.3f}:1 (83:18)", "4.6:1 (83:18)", ""],
        ["motion range (deg)", f"+-{s.motion_range_deg:g}", "+-50", bio["motion_range_deg"]],
        ["mass (kg)", s.mass_kg, 2.9, bio["mass_kg"]],
        ["bus voltage (V)", s.bus_voltage_v, 24.0, ""],
        ["battery (mAh)", s.battery_mah, 3000.0, ""],
        ["continuous torque (Nm)", cont, 82.8, ""],
        ["peak torque (Nm)", peak, 220.8, bio["peak_torque_nm"]],
        ["peak speed at 24 V (rad/s)", speed, 5.65, bio["peak_speed_rad_s"]],
        ["torque constant (Nm/A)", f"{s.torque_constant_nm_per_a:.4f} (KV {s.kv_rpm_per_v:.0f})",
         0.16, ""],
        ["peak power (W)", s.peak_power_w, "", ""],
        ["rated / peak current (A)", f"{s.rated_current_a:.1f} / {s.peak_current_a:.1f}", "", ""],
        ["reflected inertia (kg m2)", s.reflected_inertia_kg_m2, "", ""],
    ]  # fmt: skip


def demand_rows(dem: list[Demand]) -> list[list[object]]:
    """One row per speed: demand and whether the design meets it."""
    return [
        [d.speed_mps, d.regime, d.peak_torque_nm, d.meets_peak_torque, d.peak_speed_rad_s,
         d.meets_peak_speed, d.peak_power_w, d.meets_peak_power, d.rms_torque_nm,
         d.meets_rms_torque, d.envelope_fraction]
        for d in dem
    ]  # fmt: skip

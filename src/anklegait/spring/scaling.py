"""The exact thickness-scaling law of a planar spring, and an evaluated design's row at the
target stiffness and on its built plate.

In linear plane stress the stiffness is proportional to the plate thickness and the stress at
a given rotation does not depend on it; at a fixed torque the stress is ∝ 1/thickness. So one
solve of an in-plane shape (at thickness t: stiffness k, peak stress σ under torque T₀) gives it
at any plate:

* the thickness for the target stiffness: t* = t · k_target / k;
* the peak stress there at the target torque T: σ* = σ · (T / T₀) · k / k_target (the rotation
  T / k_target is fixed);
* the mass: area × t* × density; a t* above the thickest plate is several identical plates
  stacked (same shape and rotation: the same stress and mass).
"""

from __future__ import annotations

import math
from typing import Any

from anklegait.spring.criteria import (
    fatigue_check,
    fatigue_factor,
    ideal_bending_mass_g,
    stack_count,
    stored_energy_nmm,
)
from anklegait.spring.material import MARAGING_300, Material
from anklegait.spring.params import SpringParams
from anklegait.spring.settings import FeasibilityTargets
from anklegait.spring.solve import design_from_dict

#: One evaluated design (an ``evaluate_job`` result with the fields added here).
Row = dict[str, Any]


def thickness_at_target_mm(
    thickness_mm: float, stiffness_nm_per_deg: float, target_k_nm_per_deg: float
) -> float:
    """t* = t · k_target / k: the plate (mm) on which a shape of stiffness k on t has k_target."""
    return thickness_mm * target_k_nm_per_deg / stiffness_nm_per_deg


def stress_at_target_mpa(
    stress_mpa: float, torque_ratio: float, stiffness_nm_per_deg: float, target_k_nm_per_deg: float
) -> float:
    """σ* = σ · (T / T₀) · k / k_target: the peak stress (MPa) on the target-stiffness plate
    under T, from σ under T₀ (``torque_ratio`` = T / T₀) on a plate of stiffness k."""
    return stress_mpa * torque_ratio * stiffness_nm_per_deg / target_k_nm_per_deg


def stress_on_plate_mpa(
    stress_mpa: float, torque_ratio: float, solved_mm: float, plate_mm: float
) -> float:
    """σ · (T / T₀) · t / plate: the peak stress (MPa) on ``plate_mm`` under T, from σ under T₀
    on ``solved_mm`` (∝ torque, ∝ 1/thickness)."""
    return stress_mpa * torque_ratio * solved_mm / plate_mm


def rounded_plate_mm(thickness_mm: float, step_mm: float) -> float:
    """``thickness_mm`` rounded to a multiple of ``step_mm`` (at least one step)."""
    return max(step_mm, round(thickness_mm / step_mm) * step_mm)


def plate_mass_g(area_mm2: float, thickness_mm: float, density_g_cm3: float) -> float:
    """Mass (g) of a plate of in-plane ``area_mm2`` and ``thickness_mm``."""
    return area_mm2 * thickness_mm * density_g_cm3 / 1000.0


def plates_per_spring(thickness_mm: float, max_plate_mm: float) -> int:
    """Identical plates (each at most ``max_plate_mm``) that make a ``thickness_mm`` spring."""
    return max(1, math.ceil(thickness_mm / max_plate_mm))


def energy_fraction(
    torque_nm: float, rotation_deg: float, volume_mm3: float, peak_mpa: float, m: Material
) -> float:
    """Stored energy ½Tθ over what the plate would hold at the peak stress everywhere
    (volume · σ²/2E): how evenly a shape uses its material (1 is a uniform stress)."""
    energy_nmm = 0.5 * 1000.0 * torque_nm * math.radians(rotation_deg)
    return energy_nmm / (volume_mm3 * peak_mpa**2 / (2.0 * m.youngs_mpa))


def torque_ratio(row: Row, targets: FeasibilityTargets) -> float:
    """The target torque over the torque ``row`` was solved at (1 when it does not say)."""
    return float(targets.torque_nm / row.get("torque_nm", targets.torque_nm))


def at_target(row: Row, targets: FeasibilityTargets, m: Material = MARAGING_300) -> Row:
    """An evaluated design scaled to the target stiffness (k ∝ t; σ at fixed rotation ∝ k),
    then on a plate rounded to ``plate_step_mm`` checked against every criterion
    (:func:`built_plate`)."""
    p = design_from_dict(row["params"], row.get("family", SpringParams.family))
    k, t = row["stiffness_nm_per_deg"], p.thickness_mm
    k_target = targets.target_k_nm_per_deg
    t_star = thickness_at_target_mm(t, k, k_target)
    stress_star = stress_at_target_mpa(
        row["max_von_mises_mpa"], torque_ratio(row, targets), k, k_target
    )
    mass_g = plate_mass_g(row["area_mm2"], t_star, m.density_g_cm3)
    stack = stack_count(k_target, targets.total_k_nm_per_deg)
    fatigue = fatigue_check(stress_star, m)
    energy = stored_energy_nmm(targets.torque_nm, k_target)
    ideal_g = ideal_bending_mass_g(energy, stress_star, m)
    outer_diameter_mm = 2.0 * p.outer_radius_mm
    return {
        "params_at_target": p.with_(thickness_mm=t_star).to_dict(),
        "outer_diameter_mm": outer_diameter_mm,
        "k_per_mm_nm_per_deg": k / t,
        "stress_per_deg_mpa": stress_star / targets.target_rotation_deg,
        "thickness_at_target_mm": t_star,
        "max_von_mises_at_target_mpa": stress_star,
        "safety_factor_at_target": m.yield_mpa / stress_star,
        "mass_g": mass_g,
        "ideal_mass_g": ideal_g,
        "utilisation": ideal_g / mass_g,
        "stack_springs": stack["springs"],
        "stack_nm_per_deg": stack["total_nm_per_deg"],
        "stack_mass_g": stack["springs"] * mass_g,
        "goodman_factor": fatigue["goodman_factor_pulsating"],
        "reversed_factor": fatigue["reversed_factor"],
        "energy_fraction": energy_fraction(
            targets.torque_nm,
            targets.target_rotation_deg,
            row["area_mm2"] * t_star,
            stress_star,
            m,
        ),
        "meets_stress": bool(stress_star <= targets.max_stress_fraction * m.yield_mpa),
        "meets_fatigue": bool(fatigue["safe_pulsating"]),
        "plates_per_spring": plates_per_spring(t_star, targets.max_plate_mm),
        "stack_axial_mm": stack["springs"] * t_star,
        "thickness_ok": targets.thickness_in_bounds(t_star),
        "thicker_than_max": bool(
            targets.max_spring_thickness_mm is not None and t_star > targets.max_spring_thickness_mm
        ),
        **built_plate(row, t, outer_diameter_mm, targets, m),
    }


def built_plate(
    row: Row,
    solved_mm: float,
    outer_diameter_mm: float,
    targets: FeasibilityTargets,
    m: Material = MARAGING_300,
) -> Row:
    """The design (solved on ``solved_mm``) on a plate rounded to ``plate_step_mm``: stiffness,
    stress at the torque (∝ 1/plate), safety factor, both fatigue cases, mass and whether every
    criterion holds (the plate within ``min_thickness_mm`` and ``max_spring_thickness_mm``
    among them)."""
    k = row["stiffness_nm_per_deg"]
    k_target = targets.target_k_nm_per_deg
    plate = rounded_plate_mm(thickness_at_target_mm(solved_mm, k, k_target), targets.plate_step_mm)
    k_built = k / solved_mm * plate
    stress = stress_on_plate_mpa(
        row["max_von_mises_mpa"], torque_ratio(row, targets), solved_mm, plate
    )
    f = fatigue_check(stress, m)
    top = targets.max_spring_thickness_mm
    checks = {
        "meets_stiffness": abs(k_built / k_target - 1.0) <= targets.stiffness_tolerance,
        "meets_safety": m.yield_mpa / stress >= targets.min_safety_factor,
        "meets_goodman": fatigue_factor(f, targets.fatigue_cases) >= 1.0,
        "meets_envelope": outer_diameter_mm <= targets.max_outer_diameter_mm + 1e-9,
        "meets_min_plate": plate >= targets.min_thickness_mm,
        "meets_max_thickness": top is None or plate <= top + 1e-9,
    }
    return {
        "plate_mm": plate,
        "built_stiffness_nm_per_deg": k_built,
        "built_max_von_mises_mpa": stress,
        "built_safety_factor": m.yield_mpa / stress,
        "built_goodman_pulsating": f["goodman_factor_pulsating"],
        "built_goodman_reversed": f["reversed_factor"],
        "built_goodman_factor": f["goodman_factor"],
        "built_mass_g": plate_mass_g(row["area_mm2"], plate, m.density_g_cm3),
        **{name: bool(ok) for name, ok in checks.items()},
        "meets_all": bool(all(checks.values())),
    }

"""Design criteria of one spring: stack count, fatigue (Goodman, 10⁷ cycles), stored energy and
the ideal-bending mass limit. Pure functions of the numbers an evaluation gives."""

from __future__ import annotations

import math
from typing import Any

from anklegait.errors import ParameterError
from anklegait.spring.material import MARAGING_300, Material

#: The seed's total SEA stiffness, made by stacking springs (Nm/°).
TARGET_TOTAL_NM_PER_DEG = 20.0
FATIGUE_CYCLES = 1e7
#: Fatigue load cases a design may be required to pass.
FATIGUE_CASES = ("both", "pulsating")
#: Readings of the design torque: every spring carries it, or the stack shares it.
TORQUE_PER = ("spring", "stack")


def stack_count(
    stiffness_nm_per_deg: float, total: float = TARGET_TOTAL_NM_PER_DEG
) -> dict[str, Any]:
    """Springs stacked axially act in parallel: n = round(total / k) (at least 1)."""
    n = max(1, round(total / stiffness_nm_per_deg))
    return {"springs": n, "total_nm_per_deg": n * stiffness_nm_per_deg, "target_nm_per_deg": total}


def fatigue_check(max_stress_mpa: float, material: Material = MARAGING_300) -> dict[str, Any]:
    """Goodman check for 10⁷ cycles of pulsating (0 → peak) torque, plus the fully reversed
    (±peak) endurance check. No surface, size or reliability factors (optimistic).

    ``goodman_factor`` is the worse of the two load cases."""
    se, su = material.endurance_mpa, material.ultimate_mpa
    amp = mean = max_stress_mpa / 2.0
    goodman = 1.0 / (amp / se + mean / su)
    allowable = 2.0 * se * su / (se + su)
    reversed_factor = se / max_stress_mpa
    return {
        "cycles": FATIGUE_CYCLES,
        "endurance_mpa": se,
        "ultimate_mpa": su,
        "max_stress_mpa": max_stress_mpa,
        "goodman_factor_pulsating": goodman,
        "safe_pulsating": bool(goodman >= 1.0),
        "reversed_factor": reversed_factor,
        "safe_reversed": bool(max_stress_mpa <= se),
        "goodman_factor": min(goodman, reversed_factor),
        "allowable_peak_pulsating_mpa": allowable,
    }


def fatigue_factor(f: dict[str, Any], cases: str) -> float:
    """The fatigue factor a design must bring to >= 1: both load cases or 0-to-peak only."""
    if cases not in FATIGUE_CASES:
        raise ParameterError(f"fatigue_cases: must be one of {FATIGUE_CASES}, got {cases!r}")
    return float(f["goodman_factor"] if cases == "both" else f["goodman_factor_pulsating"])


def allowable_stress_mpa(min_safety: float, cases: str, m: Material = MARAGING_300) -> float:
    """Highest peak von Mises (MPa) that meets the safety factor and the fatigue cases."""
    f = fatigue_check(1.0, m)
    fatigue = f["allowable_peak_pulsating_mpa"] if cases == "pulsating" else m.endurance_mpa
    return min(m.yield_mpa / min_safety, fatigue)


def stored_energy_nmm(torque_nm: float, stiffness_nm_per_deg: float) -> float:
    """Strain energy T²/(2k) (N·mm) of a spring of stiffness k under torque T."""
    k_nmm_per_rad = 1000.0 * stiffness_nm_per_deg * 180.0 / math.pi
    return (1000.0 * torque_nm) ** 2 / (2.0 * k_nmm_per_rad)


def ideal_bending_mass_g(energy_nmm: float, peak_mpa: float, m: Material = MARAGING_300) -> float:
    """Lightest spring (g) that stores ``energy_nmm`` with a peak stress ``peak_mpa``: a beam
    in pure bending at that peak holds at most σ²/(6E) per unit volume."""
    return energy_nmm / (peak_mpa**2 / (6.0 * m.youngs_mpa)) * m.density_g_cm3 / 1000.0


def fatigue_verdict(f: dict[str, Any], label: str) -> str:
    """One plain sentence on the 10⁷-cycle verdict."""
    ok_p = "safe" if f["safe_pulsating"] else "NOT safe"
    ok_r = "safe" if f["safe_reversed"] else "NOT safe"
    return (
        f"{label}: a peak von Mises stress of {f['max_stress_mpa']:.0f} MPa is {ok_p} for "
        f"10^7 cycles of 0-to-peak torque (Goodman factor {f['goodman_factor_pulsating']:.2f}; "
        f"allowable peak {f['allowable_peak_pulsating_mpa']:.0f} MPa) and {ok_r} for fully "
        f"reversed torque (endurance limit {f['endurance_mpa']:.0f} MPa, factor "
        f"{f['reversed_factor']:.2f})."
    )

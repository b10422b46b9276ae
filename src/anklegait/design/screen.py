"""The stiffness search's cheap pre-screen (issue 22): the in-plane shapes one FEA search
solved, judged again at any stack stiffness's measured loads without a new solve.

A planar spring's stiffness is ∝ its plate and its stress at a given rotation does not depend
on the plate (:mod:`anklegait.spring.scaling`), so a solved shape is known at every target
stiffness: its plate t = k/(k per mm), its peak stress (σ/°)·T/k. :func:`screen_case` judges
every shape so on a load case (plane stress, search mesh, plate rounded) with the same verdict
as the flow (:func:`~anklegait.design.criteria.judge`); the FEA (a finer mesh, then 3-D) runs
only where a shape passes here. :func:`energy_bound` is the material's limit behind it.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

from anklegait.design.criteria import (
    MIN_SAFETY_FACTOR,
    LoadCase,
    SpringVerdict,
    ideal_mass_limit_g,
    judge,
    max_mpa_per_nm,
)
from anklegait.spring.criteria import stored_energy_nmm
from anklegait.spring.material import MARAGING_300, Material
from anklegait.spring.scaling import Row, at_target
from anklegait.spring.settings import FeasibilityTargets


def rescaled(rows: Sequence[Row], targets: FeasibilityTargets) -> list[Row]:
    """Every solved shape at ``targets`` (the exact thickness scaling, no new solve)."""
    return [{**r, **at_target(r, targets)} for r in rows if "failed" not in r]


def judge_scaled(case: LoadCase, row: Row) -> SpringVerdict:
    """A shape scaled to ``case`` (its built plate), judged in plane stress."""
    mpa_per_nm = row["built_max_von_mises_mpa"] / case.worst_torque_nm
    return judge(case, row["built_stiffness_nm_per_deg"], mpa_per_nm, row["outer_diameter_mm"],
                 row["plate_mm"], "plane stress (screen)")  # fmt: skip


def screen_margin(v: SpringVerdict) -> float:
    """How close a screened shape comes to passing (≥ 1: safety, Goodman and Miner hold)."""
    return min(v.safety_factor_at_peak / MIN_SAFETY_FACTOR, v.goodman_factor,
               1.0 / max(v.miner_damage_1e7, 1e-12))  # fmt: skip


@dataclass(frozen=True)
class Screen:
    """One stack stiffness screened: how many solved shapes pass every criterion on their
    built plate at its loads, the lightest of them, the best margin inside the envelope and
    the least stack axial length (mm) a shape inside the diameter that meets the stress
    criteria would need there (None: no shape meets them at any plate)."""

    stack_nm_per_deg: float
    springs: int
    target_k_nm_per_deg: float
    worst_torque_nm: float
    allowed_peak_mpa: float
    shapes: int
    passing: int
    best_margin_inside: float | None
    lightest: dict[str, Any] | None
    axial_needed_mm: float | None = None
    #: The lightest passing shape of each family (None: none of it passes) and the stack's
    #: ideal-bending mass at these loads (g, :func:`~.criteria.ideal_mass_limit_g` × springs).
    lightest_by_family: dict[str, dict[str, Any] | None] = field(default_factory=dict)
    ideal_stack_mass_g: float | None = None

    @property
    def feasible(self) -> bool:
        """At least one shape passes here (the FEA check is worth running)."""
        return self.passing > 0

    def to_json(self) -> dict[str, Any]:
        """The screen's fields plus ``feasible``."""
        return {**self.__dict__, "feasible": self.feasible}


def screen_case(
    case: LoadCase, rows: Sequence[Row], targets: FeasibilityTargets, stack_nm_per_deg: float
) -> tuple[Screen, list[tuple[Row, SpringVerdict]]]:
    """The screen of ``rows`` on ``case`` and the scaled shapes that pass, lightest first."""
    judged = [(r, judge_scaled(case, r)) for r in rescaled(rows, targets)]
    ok = sorted((x for x in judged if x[1].meets_all), key=lambda x: x[0]["built_mass_g"])
    inside = [screen_margin(v) for _, v in judged if v.meets_envelope]
    light = _lightest_json(ok[0]) if ok else None
    fams = sorted({r["family"] for r, _ in judged})
    by_family = {f: next((_lightest_json(x) for x in ok if x[0]["family"] == f), None)
                 for f in fams}  # fmt: skip
    c, k = max_mpa_per_nm(case), case.target_k_nm_per_deg
    axial = [case.springs * k / r["k_per_mm_nm_per_deg"] for r, _ in judged
             if r["stress_per_deg_mpa"] / c <= k
             and r["outer_diameter_mm"] <= case.max_outer_diameter_mm + 1e-9]  # fmt: skip
    s = Screen(stack_nm_per_deg, case.springs, k, case.worst_torque_nm, c * case.worst_torque_nm,
               len(judged), len(ok), max(inside, default=None), light,
               min(axial, default=None), by_family,
               case.springs * ideal_mass_limit_g(case)["ideal_mass_g"])  # fmt: skip
    return s, ok


def _lightest_json(x: tuple[Row, SpringVerdict]) -> dict[str, Any]:
    """A passing scaled shape as the screen reports it (mass per spring, g)."""
    r, v = x
    return {"family": r["family"], "mass_g": r["built_mass_g"],
            "outer_diameter_mm": r["outer_diameter_mm"], "thickness_mm": r["plate_mm"],
            "safety_factor_at_peak": v.safety_factor_at_peak,
            "goodman_factor": v.goodman_factor,
            "miner_damage_1e7": v.miner_damage_1e7}  # fmt: skip


def criterion_margins(v: SpringVerdict) -> dict[str, float]:
    """Each criterion's margin (≥ 1 holds): safety factor / 1.5, Goodman, 1 / Miner's damage,
    the thickness and the diameter the envelope allows over the spring's."""
    return {
        "safety": v.safety_factor_at_peak / MIN_SAFETY_FACTOR,
        "goodman": v.goodman_factor,
        "miner": 1.0 / max(v.miner_damage_1e7, 1e-300),
        "thickness": v.max_thickness_mm / v.thickness_mm,
        "diameter": v.max_outer_diameter_mm / v.outer_diameter_mm,
    }


def binding_criterion(v: SpringVerdict) -> str:
    """The criterion of least margin (:func:`criterion_margins`)."""
    m = criterion_margins(v)
    return min(m, key=lambda k: m[k])


def lighter_failures(
    case: LoadCase, rows: Sequence[Row], targets: FeasibilityTargets, mass_g: float
) -> dict[str, Any]:
    """Why no lighter spring passes: the scaled shapes of ``rows`` lighter than ``mass_g`` (g,
    built plate) at ``case``, how many fail each criterion and the margin of the best."""
    judged = [(r, judge_scaled(case, r)) for r in rescaled(rows, targets)]
    light = [(r, v) for r, v in judged if r["built_mass_g"] < mass_g]
    fails = {"stiffness": sum(1 for _, v in light if not v.meets_stiffness)}
    for _, v in light:
        for name, m in criterion_margins(v).items():
            fails[name] = fails.get(name, 0) + int(m < 1.0 - 1e-12)
    best = max(light, key=lambda x: screen_margin(x[1]), default=None)
    return {"lighter_shapes": len(light), "failing": fails,
            "best_lighter": None if best is None else {
                **_lightest_json(best), "margin": screen_margin(best[1]),
                "binding": binding_criterion(best[1])}}  # fmt: skip


def refine_boundary(
    ks: Sequence[float], feasible: Callable[[float], bool], steps: int
) -> list[float]:
    """Stiffnesses between the grid's points where the screen's verdict flips (sorted ``ks``
    already screened by ``feasible``): ``steps`` geometric bisections of each flipping pair,
    towards the boundary. Returns the new stiffnesses in the order tried."""
    ks = sorted(ks)
    verdict = {k: feasible(k) for k in ks}
    new: list[float] = []
    for lo, hi in itertools.pairwise(ks):
        if verdict[lo] == verdict[hi]:
            continue
        a, b = lo, hi
        for _ in range(steps):
            mid = math.sqrt(a * b)
            verdict[mid] = feasible(mid)
            new.append(mid)
            a, b = (a, mid) if verdict[mid] != verdict[a] else (mid, b)
    return new


def energy_bound(
    case: LoadCase, stack_nm_per_deg: float, m: Material = MARAGING_300
) -> dict[str, Any]:
    """The material's limit on the stack at ``case``'s loads (issue 22's "the number that
    proves it"): the energy each spring stores at the worst torque, T²/(2k), over the most a
    beam in pure bending holds per volume at the allowed peak stress, σ²/(6E), under yield
    (SF 1.5) and under the fatigue limit (Goodman and Miner at these cycles), against the
    volume of the envelope."""
    n, e = case.springs, case.envelope
    energy_j = stored_energy_nmm(case.worst_torque_nm, case.target_k_nm_per_deg) / 1000.0
    env_cm3 = math.pi * (e.max_outer_diameter_mm / 2.0) ** 2 * e.max_stack_axial_mm / 1000.0
    out: dict[str, Any] = {
        "stack_nm_per_deg": stack_nm_per_deg, "springs": n,
        "worst_torque_per_spring_nm": case.worst_torque_nm,
        "stored_energy_per_spring_j": energy_j, "stored_energy_stack_j": n * energy_j,
        "envelope_volume_cm3": env_cm3,
    }  # fmt: skip
    allowed = {"yield": m.yield_mpa / MIN_SAFETY_FACTOR,
               "fatigue": max_mpa_per_nm(case) * case.worst_torque_nm}  # fmt: skip
    for name, peak in allowed.items():
        density = peak**2 / (6.0 * m.youngs_mpa)  # N·mm/mm³ = J/cm³
        vol = n * energy_j / density
        out[name] = {"allowed_peak_mpa": peak, "energy_density_j_per_cm3": density,
                     "min_stack_volume_cm3": vol, "min_stack_mass_g": vol * m.density_g_cm3,
                     "envelope_over_min_volume": env_cm3 / vol}  # fmt: skip
    return out


def envelope_needed(
    case: LoadCase, rows: Sequence[Row], targets: FeasibilityTargets, stack_nm_per_deg: float
) -> dict[str, Any]:
    """What envelope would let a solved shape pass at ``case``'s stiffness: among the shapes
    whose stress per degree meets every criterion there (σ/° · T/k ≤ c_max · T), the stack's
    axial length n·k/(k per mm) each needs at its own outer diameter; the least at or inside
    the envelope's diameter and the (diameter, length) Pareto front."""
    c = max_mpa_per_nm(case)
    k = case.target_k_nm_per_deg
    need = sorted(
        (r["outer_diameter_mm"], case.springs * k / r["k_per_mm_nm_per_deg"], r["family"])
        for r in rescaled(rows, targets) if r["stress_per_deg_mpa"] / c <= k
    )  # fmt: skip
    front: list[dict[str, Any]] = []
    for d, length, fam in need:
        if not front or length < front[-1]["stack_axial_mm"]:
            front.append({"outer_diameter_mm": d, "stack_axial_mm": length, "family": fam})
    inside = [x for x in front if x["outer_diameter_mm"] <= case.max_outer_diameter_mm + 1e-9]
    return {
        "at_stack_nm_per_deg": stack_nm_per_deg, "shapes_meeting_stress": len(need),
        "least_axial_mm_inside_diameter": inside[-1] if inside else None,
        "pareto": front[:12],
    }  # fmt: skip

"""A seeded search over one spring family (hairpin or spiral): the seed's 972 MPa question,
and the lightest design that meets every criterion (stiffness ± 5 %, safety factor, Goodman at
10⁷ cycles, outer-diameter envelope) on a plate rounded to ``plate_step_mm``.

Physics used (plane stress, linear): the stiffness is proportional to the plate thickness and
the stress at a given rotation does not depend on it. So each in-plane shape is solved once
(at its sampled thickness) and then scaled exactly: the thickness that gives the target
stiffness is ``t* = t · k_target / k``, and the peak stress at the target stiffness and torque
is ``σ* = σ · k / k_target`` (the rotation ``T / k_target`` is fixed). A search therefore
explores the in-plane shape only; the cost of a low ``σ*`` shows up as outer diameter, plate
thickness and mass (``t*`` × area × density). A ``t*`` above ``max_plate_mm`` is made of
several identical plates stacked (same shape, same rotation, so the same stress and mass);
only a ``t*`` below ``min_thickness_mm`` is excluded from the fronts as impractical.

Search: a scrambled Latin hypercube (``scipy.stats.qmc``, seeded) over a unit cube mapped to
the geometry (two coordinates are fractions of the range that the validation allows: R_outer
within its window, L within the arc left free by the neighbouring arms), then a seeded local
refinement around the Pareto front, then a re-evaluation of the best designs on a finer mesh
to measure the search mesh's stress error.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
from scipy.stats import qmc

from anklegait.parallel import parallel_map
from anklegait.spring.criteria import (
    FATIGUE_CASES,
    TARGET_TOTAL_NM_PER_DEG,
    allowable_stress_mpa,
    fatigue_check,
    fatigue_factor,
    ideal_bending_mass_g,
    stack_count,
    stored_energy_nmm,
)
from anklegait.spring.material import MARAGING_300, Material
from anklegait.spring.mesh import spiral_mesh_mm
from anklegait.spring.params import MIN_CLEARANCE_MM, SEED_TABLE3, SpringParams
from anklegait.spring.solve import (
    DEFAULT_MESH_MM,
    DEFAULT_TORQUE_NM,
    FAMILIES,
    Design,
    design_from_dict,
    evaluate_job,
)
from anklegait.spring.spiral import SpiralParams

#: Unit-cube coordinates of the search, in order (fractions are of the valid range).
DIMENSIONS = (
    "d_mm",
    "t_inner_mm",
    "window_mm",
    "bore_radius_mm",
    "n_arms",
    "r_outer_fraction",
    "l_fraction",
    "fillet_mm",
    "root_mm",
)
#: Box bounds (mm, or a count) of the directly sampled coordinates.
DEFAULT_BOUNDS: dict[str, tuple[float, float]] = {
    "d_mm": (0.8, 2.0),
    "t_inner_mm": (0.8, 2.0),
    "window_mm": (10.0, 26.0),
    "bore_radius_mm": (8.0, 14.0),
    "n_arms": (2, 8),
    "fillet_mm": (0.4, 1.0),
    "root_mm": (2.0, 4.0),
}
#: Unit-cube coordinates of the spiral-arm family (widths of the roots are ratios to the middle
#: width; the window is a fraction of what the outer-diameter envelope leaves).
SPIRAL_DIMENSIONS = (
    "mid_width_mm",
    "root_ratio",
    "outer_root_ratio",
    "taper_exponent",
    "sweep_deg",
    "n_arms",
    "window_fraction",
    "bore_radius_mm",
    "t_inner_mm",
    "ring_mm",
    "fillet_mm",
)
#: The compliant, long-armed corner of the family: a search of the wider box (mid width
#: 0.5–2.5 mm, sweep 0–150°, window fraction 0.4–1, root ratios 1–3, q 0.5–2, 2–8 arms, fillet
#: 0.3–0.8 mm; 48 designs, seed 0) found no design under 1000 MPa (docs/spring.md).
SPIRAL_BOUNDS: dict[str, tuple[float, float]] = {
    "mid_width_mm": (0.5, 1.2),
    "root_ratio": (1.5, 3.0),
    "outer_root_ratio": (1.2, 2.5),
    "taper_exponent": (0.5, 1.5),
    "sweep_deg": (60.0, 150.0),
    "n_arms": (2, 4),
    "window_fraction": (0.8, 1.0),
    "bore_radius_mm": (8.0, 12.0),
    "t_inner_mm": (0.8, 2.0),
    "ring_mm": (0.8, 2.4),
    "fillet_mm": (0.3, 0.6),
}
#: Unit-cube point (``SPIRAL_BOUNDS``, with the thickness coordinate) of the lightest spiral
#: design known to meet every criterion per spring at 20 Nm: the search ``anklegait spring
#: feasibility --family spiral --samples 16 --refine 8`` (seed 0) found it. The study's and
#: the demo's spiral searches evaluate it beside their own samples (and verify it afresh),
#: so a search with another budget or seed cannot end on a heavier design than this.
KNOWN_SPIRAL_START: tuple[float, ...] = (
    0.15477,
    1.0,
    0.461898,
    0.549308,
    0.749162,
    0.548838,
    0.766555,
    0.068214,
    0.47505,
    0.334848,
    0.230335,
    0.615438,
)
#: Keys every feasibility JSON has at the top level (the CLI contract).
RESULT_KEYS = (
    "settings",
    "criteria",
    "counts",
    "designs",
    "pareto_diameter",
    "pareto_mass",
    "best",
    "verification",
    "verified_best",
    "verdict",
    "seed_table3",
    "chosen",
    "seconds",
)


@dataclass(frozen=True)
class FeasibilitySettings:
    """Targets, search budget and evaluation settings (mm, Nm, Nm/°)."""

    family: str = "hairpin"
    target_k_nm_per_deg: float = 7.5
    stiffness_tolerance: float = 0.05
    torque_nm: float = DEFAULT_TORQUE_NM
    max_stress_fraction: float = 0.5
    min_safety_factor: float = 1.5
    fatigue_cases: str = "both"
    max_outer_diameter_mm: float = 60.0
    plate_step_mm: float = 0.05
    total_k_nm_per_deg: float = TARGET_TOTAL_NM_PER_DEG
    n_samples: int = 32
    n_refine: int = 16
    n_verify: int = 4
    seed: int = 0
    mesh_mm: float = 1.0
    verify_mesh_mm: float = 0.35
    slot_divisions: float = 3.0
    width_divisions: float = 1.5
    sample_thickness_mm: tuple[float, float] = (1.0, 3.0)
    max_plate_mm: float = 6.0
    min_thickness_mm: float = 0.3
    backend: str = "process"
    workers: int | None = None
    #: Extra unit-cube points (with the thickness coordinate) evaluated beside the LHS ones,
    #: e.g. a design an earlier, larger search found (``designs[i]["unit"]``).
    start_units: tuple[tuple[float, ...], ...] = ()
    bounds: dict[str, tuple[float, float]] = field(default_factory=lambda: dict(DEFAULT_BOUNDS))
    spiral_bounds: dict[str, tuple[float, float]] = field(
        default_factory=lambda: dict(SPIRAL_BOUNDS)
    )

    def __post_init__(self) -> None:
        if self.family not in FAMILIES:
            raise ValueError(
                f"FeasibilitySettings.family must be one of {sorted(FAMILIES)}, got {self.family!r}"
            )
        if self.fatigue_cases not in FATIGUE_CASES:
            raise ValueError(
                f"FeasibilitySettings.fatigue_cases must be one of {FATIGUE_CASES}, "
                f"got {self.fatigue_cases!r}"
            )
        positive = ("target_k_nm_per_deg", "torque_nm", "max_stress_fraction", "mesh_mm")
        for name in (*positive, "verify_mesh_mm", "total_k_nm_per_deg", "max_plate_mm"):
            if not getattr(self, name) > 0:
                raise ValueError(
                    f"FeasibilitySettings.{name} must be > 0, got {getattr(self, name)}"
                )
        for name in ("n_samples", "n_refine", "n_verify"):
            if getattr(self, name) < 0:
                raise ValueError(f"FeasibilitySettings.{name} must be >= 0")
        width = len(self.dimensions) + 1
        if any(len(u) != width for u in self.start_units):
            raise ValueError(f"FeasibilitySettings.start_units must have {width} coordinates each")
        if self.n_samples < 1:
            raise ValueError("FeasibilitySettings.n_samples must be >= 1")
        missing = set(DEFAULT_BOUNDS) - set(self.bounds)
        if missing:
            raise ValueError(f"FeasibilitySettings.bounds lacks {sorted(missing)}")
        missing = set(SPIRAL_BOUNDS) - set(self.spiral_bounds)
        if missing:
            raise ValueError(f"FeasibilitySettings.spiral_bounds lacks {sorted(missing)}")

    @property
    def dimensions(self) -> tuple[str, ...]:
        """The unit-cube coordinates of this family (a last one sets the solve thickness)."""
        return DIMENSIONS if self.family == "hairpin" else SPIRAL_DIMENSIONS

    @property
    def allowable_mpa(self) -> float:
        """Highest peak von Mises that meets the safety factor and the fatigue cases."""
        return allowable_stress_mpa(self.min_safety_factor, self.fatigue_cases)

    @property
    def target_rotation_deg(self) -> float:
        """Rotation of a spring at the target stiffness under the torque."""
        return self.torque_nm / self.target_k_nm_per_deg


def design_mesh_mm(p: Design, nominal_mm: float, divisions: float) -> float:
    """Mesh size for ``p``: ``nominal_mm``, but at most the U-turn slot radius / ``divisions``
    (hairpin) or the narrowest arm width / ``divisions`` (spiral).

    The mesh refines only at the root fillets; a tight U-turn slot (radius R_outer − d) is a
    stress raiser of its own, read up to 20 % low on a 1 mm mesh (see docs/spring.md).
    ``divisions <= 0`` turns this off."""
    if divisions <= 0:
        return nominal_mm
    if isinstance(p, SpiralParams):
        return spiral_mesh_mm(p, nominal_mm, divisions)
    return min(nominal_mm, (p.r_outer_mm - p.d_mm) / divisions)


def _lerp(u: float, lo: float, hi: float) -> float:
    return lo + float(u) * (hi - lo)


def _max_l_mm(p: SpringParams) -> float:
    """Longest L that keeps MIN_CLEARANCE_MM between neighbouring arms (may be negative)."""
    rm = p.mid_radius_mm
    reach = math.asin(min(1.0, p.r_outer_mm / rm))
    return rm * (2.0 * math.pi / p.n_arms - reach) - MIN_CLEARANCE_MM - 1e-6


def design_from_unit(
    u: Sequence[float], thickness_mm: float, bounds: dict[str, tuple[float, float]]
) -> SpringParams:
    """Map one unit-cube point to a (not yet validated) spring; ring width stays the seed's."""
    x = dict(zip(DIMENSIONS, u, strict=True))
    b = bounds
    n_lo, n_hi = int(b["n_arms"][0]), int(b["n_arms"][1])
    p = SpringParams(
        d_mm=_lerp(x["d_mm"], *b["d_mm"]),
        t_inner_mm=_lerp(x["t_inner_mm"], *b["t_inner_mm"]),
        window_mm=_lerp(x["window_mm"], *b["window_mm"]),
        bore_radius_mm=_lerp(x["bore_radius_mm"], *b["bore_radius_mm"]),
        n_arms=min(n_hi, n_lo + int(x["n_arms"] * (n_hi - n_lo + 1))),
        fillet_mm=_lerp(x["fillet_mm"], *b["fillet_mm"]),
        root_mm=_lerp(x["root_mm"], *b["root_mm"]),
        thickness_mm=thickness_mm,
    )
    r_lo, r_hi = p.d_mm + p.fillet_mm, p.window_mm / 2.0 - 2.0 * p.fillet_mm
    p = p.with_(r_outer_mm=_lerp(x["r_outer_fraction"], r_lo, max(r_lo, r_hi)))
    l_lo = p.root_mm + 2.0 * p.fillet_mm
    return p.with_(l_mm=_lerp(x["l_fraction"], l_lo, max(l_lo, _max_l_mm(p))))


def spiral_from_unit(
    u: Sequence[float],
    thickness_mm: float,
    bounds: dict[str, tuple[float, float]],
    max_outer_diameter_mm: float,
) -> SpiralParams:
    """Map one unit-cube point to a (not yet validated) spiral-arm spring inside the envelope."""
    x = dict(zip(SPIRAL_DIMENSIONS, u, strict=True))
    b = bounds
    n_lo, n_hi = int(b["n_arms"][0]), int(b["n_arms"][1])
    mid = _lerp(x["mid_width_mm"], *b["mid_width_mm"])
    bore = _lerp(x["bore_radius_mm"], *b["bore_radius_mm"])
    t_inner = _lerp(x["t_inner_mm"], *b["t_inner_mm"])
    ring = _lerp(x["ring_mm"], *b["ring_mm"])
    room = max_outer_diameter_mm / 2.0 - bore - t_inner - ring
    return SpiralParams(
        bore_radius_mm=bore,
        t_inner_mm=t_inner,
        window_mm=room * _lerp(x["window_fraction"], *b["window_fraction"]),
        ring_mm=ring,
        n_arms=min(n_hi, n_lo + int(x["n_arms"] * (n_hi - n_lo + 1))),
        sweep_deg=_lerp(x["sweep_deg"], *b["sweep_deg"]),
        root_width_mm=mid * _lerp(x["root_ratio"], *b["root_ratio"]),
        outer_root_width_mm=mid * _lerp(x["outer_root_ratio"], *b["outer_root_ratio"]),
        mid_width_mm=mid,
        taper_exponent=_lerp(x["taper_exponent"], *b["taper_exponent"]),
        fillet_mm=_lerp(x["fillet_mm"], *b["fillet_mm"]),
        thickness_mm=thickness_mm,
    )


def unit_to_design(u: Sequence[float], s: FeasibilitySettings) -> Design:
    """The design of ``s.family`` at unit-cube point ``u`` (last coordinate: solve thickness)."""
    t = _thickness(u[-1], s)
    if s.family == "spiral":
        return spiral_from_unit(u[:-1], t, s.spiral_bounds, s.max_outer_diameter_mm)
    return design_from_unit(u[:-1], t, s.bounds)


def _thickness(u_extra: float, s: FeasibilitySettings) -> float:
    return _lerp(u_extra, *s.sample_thickness_mm)


def latin_hypercube(s: FeasibilitySettings) -> np.ndarray:
    """``n_samples`` seeded LHS points in the unit cube (last column: the solve thickness)."""
    d = len(s.dimensions) + 1
    return np.asarray(qmc.LatinHypercube(d=d, seed=s.seed).random(s.n_samples))


def reason_key(problem: str) -> str:
    """The number-free head of a validation message, after its parameter (what is counted)."""
    head, _, rest = problem.partition(": ")
    return (rest or head).split(":")[0].split(" (")[0].strip()


def at_target(row: dict[str, Any], s: FeasibilitySettings, m: Material = MARAGING_300) -> dict:
    """Scale an evaluated design to the target stiffness (k ∝ t; σ at fixed rotation ∝ k), then
    round the plate to ``plate_step_mm`` and check every criterion at that built plate."""
    p = design_from_dict(row["params"], row.get("family", "hairpin"))
    k, t = row["stiffness_nm_per_deg"], p.thickness_mm
    t_star = t * s.target_k_nm_per_deg / k
    # linear: σ ∝ torque, and at fixed torque σ ∝ 1/t ∝ k (the row may be solved at another torque)
    torque_scale = s.torque_nm / row.get("torque_nm", s.torque_nm)
    stress_star = row["max_von_mises_mpa"] * torque_scale * k / s.target_k_nm_per_deg
    mass_g = row["area_mm2"] * t_star * m.density_g_cm3 / 1000.0
    stack = stack_count(s.target_k_nm_per_deg, s.total_k_nm_per_deg)
    fatigue = fatigue_check(stress_star, m)
    energy = stored_energy_nmm(s.torque_nm, s.target_k_nm_per_deg)
    ideal_g = ideal_bending_mass_g(energy, stress_star, m)
    built = _built(row, t, s, m)
    return {
        "params_at_target": p.with_(thickness_mm=t_star).to_dict(),
        "outer_diameter_mm": 2.0 * p.outer_radius_mm,
        "k_per_mm_nm_per_deg": k / t,
        "stress_per_deg_mpa": stress_star / s.target_rotation_deg,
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
            s.torque_nm, s.target_rotation_deg, row["area_mm2"] * t_star, stress_star, m
        ),
        "meets_stress": bool(stress_star <= s.max_stress_fraction * m.yield_mpa),
        "meets_fatigue": bool(fatigue["safe_pulsating"]),
        "plates_per_spring": max(1, math.ceil(t_star / s.max_plate_mm)),
        "stack_axial_mm": stack["springs"] * t_star,
        "thickness_ok": bool(t_star >= s.min_thickness_mm),
        **built,
    }


def _built(row: dict[str, Any], t: float, s: FeasibilitySettings, m: Material) -> dict[str, Any]:
    """The design on a plate rounded to ``plate_step_mm``: stiffness, stress at the torque
    (∝ 1/plate), safety factor, both fatigue cases, mass and whether every criterion holds."""
    k_per_mm = row["stiffness_nm_per_deg"] / t
    plate = max(
        s.plate_step_mm,
        round(t * s.target_k_nm_per_deg / row["stiffness_nm_per_deg"] / s.plate_step_mm)
        * s.plate_step_mm,
    )
    k_built = k_per_mm * plate
    stress = row["max_von_mises_mpa"] * (s.torque_nm / row["torque_nm"]) * t / plate
    f = fatigue_check(stress, m)
    fat = fatigue_factor(f, s.fatigue_cases)
    checks = {
        "meets_stiffness": abs(k_built / s.target_k_nm_per_deg - 1.0) <= s.stiffness_tolerance,
        "meets_safety": m.yield_mpa / stress >= s.min_safety_factor,
        "meets_goodman": fat >= 1.0,
        "meets_envelope": 2.0 * row_outer_radius(row) <= s.max_outer_diameter_mm + 1e-9,
        "meets_min_plate": plate >= s.min_thickness_mm,
    }
    return {
        "plate_mm": plate,
        "built_stiffness_nm_per_deg": k_built,
        "built_max_von_mises_mpa": stress,
        "built_safety_factor": m.yield_mpa / stress,
        "built_goodman_pulsating": f["goodman_factor_pulsating"],
        "built_goodman_reversed": f["reversed_factor"],
        "built_goodman_factor": f["goodman_factor"],
        "built_mass_g": row["area_mm2"] * plate * m.density_g_cm3 / 1000.0,
        **{k: bool(v) for k, v in checks.items()},
        "meets_all": bool(all(checks.values())),
    }


def row_outer_radius(row: dict[str, Any]) -> float:
    """Outer radius (mm) of an evaluated row's design."""
    return float(design_from_dict(row["params"], row.get("family", "hairpin")).outer_radius_mm)


def energy_fraction(
    torque_nm: float, rotation_deg: float, volume_mm3: float, peak_mpa: float, m: Material
) -> float:
    """Stored energy ½Tθ over what the plate would hold at the peak stress everywhere
    (volume · σ²/2E): how evenly a shape uses its material (1 is a uniform stress)."""
    energy_nmm = 0.5 * 1000.0 * torque_nm * math.radians(rotation_deg)
    return energy_nmm / (volume_mm3 * peak_mpa**2 / (2.0 * m.youngs_mpa))


def pareto_front(rows: Sequence[dict[str, Any]], cost: str) -> list[int]:
    """Indices (into ``rows``) not dominated in (max_von_mises_at_target_mpa, ``cost``)."""
    pts = [(r["max_von_mises_at_target_mpa"], r[cost]) for r in rows]
    keep = [
        i
        for i, (a, b) in enumerate(pts)
        if not any((c <= a and e <= b) and (c < a or e < b) for c, e in pts)
    ]
    return sorted(keep, key=lambda i: pts[i][1])


class _Search:
    """Bookkeeping of one run: candidates, rejections, failures and evaluated rows."""

    def __init__(self, s: FeasibilitySettings, say: Callable[[str], None]) -> None:
        self.s, self.say = s, say
        self.rows: list[dict[str, Any]] = []
        self.units: list[np.ndarray] = []
        self.rejected: dict[str, int] = {}
        self.failed: list[dict[str, Any]] = []
        self.n_candidates = 0

    def job(self, p: Design, nominal_mm: float, divisions: float) -> dict[str, Any]:
        """A worker job on ``design_mesh_mm`` (the U-turn slot / arm width gets resolved)."""
        return design_job(p, nominal_mm, divisions, self.s.torque_nm)

    def run(self, units: np.ndarray, stage: str) -> None:
        """Validate, evaluate (parallel) and scale a batch of unit-cube points."""
        valid: list[tuple[np.ndarray, Design]] = []
        for u in units:
            self.n_candidates += 1
            p = unit_to_design(u, self.s)
            problems = p.problems()
            for key in {reason_key(q) for q in problems}:
                self.rejected[key] = self.rejected.get(key, 0) + 1
            if not problems:
                valid.append((u, p))
        self.say(f"{stage}: evaluating {len(valid)} of {len(units)} designs")
        jobs = [self.job(p, self.s.mesh_mm, self._divisions(1.0)) for _, p in valid]
        out = parallel_map(evaluate_job, jobs, backend=self.s.backend, workers=self.s.workers)
        for (u, _), row in zip(valid, out, strict=True):
            if "failed" in row:
                self.failed.append(row)
                continue
            self.units.append(u)
            unit = [float(x) for x in u]
            self.rows.append({"stage": stage, "unit": unit, **row, **at_target(row, self.s)})

    def _divisions(self, factor: float) -> float:
        base = self.s.slot_divisions if self.s.family == "hairpin" else self.s.width_divisions
        return factor * base

    def usable(self) -> list[int]:
        return [i for i, r in enumerate(self.rows) if r["thickness_ok"]]

    def refine(self) -> np.ndarray:
        """Seeded Gaussian steps (σ 0.08 in the unit cube) around the Pareto designs."""
        rng = np.random.default_rng(self.s.seed + 1)
        ok = self.usable()
        fronts = pareto_front([self.rows[i] for i in ok], "mass_g")
        fronts += pareto_front([self.rows[i] for i in ok], "outer_diameter_mm")
        parents = [self.units[ok[i]] for i in dict.fromkeys(fronts)] or self.units[:1]
        picks = [parents[i % len(parents)] for i in range(self.s.n_refine)]
        width = len(self.s.dimensions) + 1
        if not picks:
            return np.empty((0, width))
        steps = rng.normal(0.0, 0.08, size=(len(picks), width))
        return np.clip(np.asarray(picks) + steps, 0.0, 1.0)


def design_job(p: Design, nominal_mm: float, divisions: float, torque_nm: float) -> dict:
    """An :func:`~anklegait.spring.solve.evaluate_job` job on ``design_mesh_mm``."""
    mesh = design_mesh_mm(p, nominal_mm, divisions)
    return {"params": p.to_dict(), "family": p.family, "mesh_mm": mesh, "torque_nm": torque_nm}


def _best(rows: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Lowest stress; smallest and lightest designs that meet the stress / fatigue criteria;
    the lightest (built plate) that meets every criterion."""
    out: dict[str, Any] = {}
    if rows:
        out["lowest_stress"] = min(rows, key=lambda r: r["max_von_mises_at_target_mpa"])
    ok_all = [r for r in rows if r["meets_all"]]
    out["lightest_meets_all"] = min(ok_all, key=lambda r: r["built_mass_g"]) if ok_all else None
    for crit in ("meets_stress", "meets_fatigue"):
        ok = [r for r in rows if r[crit]]
        out[f"smallest_{crit}"] = min(ok, key=lambda r: r["outer_diameter_mm"]) if ok else None
        out[f"lightest_{crit}"] = min(ok, key=lambda r: r["mass_g"]) if ok else None
    return out


def _verify_picks(
    best: dict[str, Any], rows: Sequence[dict[str, Any]], n: int, s: FeasibilitySettings
) -> list[dict]:
    """The lightest design that meets every criterion on the search mesh, then the lightest
    that come within 10 % of the allowable stress, up to half of ``n``; then the lowest stress,
    then alternately the lightest and the smallest designs that meet the stress criterion
    (deduplicated, at most ``n``)."""
    near = [
        r
        for r in rows
        if r["meets_all"]
        or (
            r["built_max_von_mises_mpa"] <= 1.1 * s.allowable_mpa
            and r["meets_envelope"]
            and r["meets_min_plate"]
        )
    ]
    ok_all = sorted((r for r in rows if r["meets_all"]), key=lambda r: r["built_mass_g"])
    first = [*ok_all[:1], *sorted(near, key=lambda r: r["built_mass_g"])][: max(1, n // 2)]
    ok = [r for r in rows if r["meets_stress"]]
    light = sorted(ok, key=lambda r: r["mass_g"])
    small = sorted(ok, key=lambda r: r["outer_diameter_mm"])
    pairs = [r for pair in zip(light, small, strict=True) for r in pair]
    picks = [*first, best.get("lowest_stress"), *pairs]
    unique = {id(r): r for r in picks if r is not None}
    return list(unique.values())[:n]


def _verify(search: _Search, picks: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """Re-evaluate ``picks`` on the verification mesh; both stresses and the fine verdict."""
    s = search.s
    jobs = [
        search.job(
            design_from_dict(r["params"], r["family"]), s.verify_mesh_mm, search._divisions(2)
        )
        for r in picks
    ]
    fine = parallel_map(evaluate_job, jobs, backend=s.backend, workers=s.workers)
    out = []
    for r, f in zip(picks, fine, strict=True):
        if "failed" in f:
            out.append({"params": r["params"], "failed": f["failed"]})
            continue
        ft = {**f, **at_target(f, s)}
        c, v = r["max_von_mises_at_target_mpa"], ft["max_von_mises_at_target_mpa"]
        out.append(
            {
                **ft,
                "search_mesh_mm": r["mesh_mm"],
                "stress_search_mpa": c,
                "stress_error_pct": 100.0 * (c - v) / v,
                "stiffness_error_pct": 100.0
                * (r["stiffness_nm_per_deg"] / f["stiffness_nm_per_deg"] - 1.0),
            }
        )
    return out


def evaluate_at_target(
    p: Design, s: FeasibilitySettings, mesh_mm: float = DEFAULT_MESH_MM, factor: float = 2.0
) -> dict[str, Any]:
    """Evaluate one design on ``mesh_mm`` (capped for its slot / arm width, ``factor`` × the
    search divisions) and scale it to the target (``{"failed": ...}`` on a mesh failure)."""
    base = s.slot_divisions if p.family == "hairpin" else s.width_divisions
    row = evaluate_job(design_job(p, mesh_mm, factor * base, s.torque_nm))
    return row if "failed" in row else {**row, **at_target(row, s)}


def _seed_reference(s: FeasibilitySettings) -> dict[str, Any]:
    return evaluate_at_target(SEED_TABLE3, s, DEFAULT_MESH_MM)


def _criteria(s: FeasibilitySettings, m: Material = MARAGING_300) -> dict[str, Any]:
    allow = fatigue_check(1.0, m)["allowable_peak_pulsating_mpa"]
    energy = stored_energy_nmm(s.torque_nm, s.target_k_nm_per_deg)
    return {
        "family": s.family,
        "target_k_nm_per_deg": s.target_k_nm_per_deg,
        "stiffness_tolerance": s.stiffness_tolerance,
        "stiffness_per": "spring",
        "torque_nm": s.torque_nm,
        "torque_per": "spring",
        "target_rotation_deg": s.target_rotation_deg,
        "allowable_stress_mpa": s.max_stress_fraction * m.yield_mpa,
        "fatigue_allowable_peak_mpa": allow,
        "min_safety_factor": s.min_safety_factor,
        "fatigue_cases": s.fatigue_cases,
        "max_outer_diameter_mm": s.max_outer_diameter_mm,
        "plate_step_mm": s.plate_step_mm,
        "design_allowable_mpa": s.allowable_mpa,
        "stored_energy_mj": energy,
        "ideal_mass_at_allowable_g": ideal_bending_mass_g(energy, s.allowable_mpa, m),
        "min_thickness_mm": s.min_thickness_mm,
        "max_plate_mm": s.max_plate_mm,
        "material": m.name,
        "density_g_cm3": m.density_g_cm3,
    }


def rescreen(result: dict[str, Any], s: FeasibilitySettings) -> dict[str, Any]:
    """A finished search's evaluated designs judged again under other criteria ``s`` (e.g. a
    torque shared by a stack, or one fatigue case) by the exact linear scaling, without solving
    again: counts and the lightest design meeting every criterion (on the search mesh, not
    verified)."""
    rows = [{**r, **at_target(r, s)} for r in result["designs"]]
    ok = sorted((r for r in rows if r["meets_all"]), key=lambda r: r["built_mass_g"])
    return {
        "criteria": _criteria(s),
        "designs": len(rows),
        "meet_all": len(ok),
        "lightest_meets_all": ok[0] if ok else None,
        "verified": False,
    }


def run_feasibility(
    s: FeasibilitySettings | None = None, progress: Callable[[str], None] | None = None
) -> dict[str, Any]:
    """The whole search as a JSON-ready dict (keys: :data:`RESULT_KEYS`)."""
    s = s or FeasibilitySettings()
    say = progress or (lambda _msg: None)
    t0 = time.perf_counter()
    search = _Search(s, say)
    units = latin_hypercube(s)
    if s.start_units:
        units = np.vstack([np.asarray(s.start_units, dtype=float), units])
    search.run(units, "lhs")
    t_lhs = time.perf_counter() - t0
    if s.n_refine and search.rows:
        search.run(search.refine(), "refine")
    t_refine = time.perf_counter() - t0 - t_lhs
    rows = [search.rows[i] for i in search.usable()]
    best = _best(rows)
    say(f"verifying up to {s.n_verify} designs on a {s.verify_mesh_mm} mm mesh")
    picks = _verify_picks(best, rows, s.n_verify, s)
    verification = _verify(search, picks) if picks else []
    verified = [v for v in verification if "failed" not in v]
    chosen = _best(verified)["lightest_meets_all"]
    return {
        "settings": {**asdict(s), "dimensions": list(s.dimensions)},
        "criteria": _criteria(s),
        "counts": {
            "candidates": search.n_candidates,
            "evaluated": len(search.rows),
            "rejected": search.n_candidates - len(search.rows) - len(search.failed),
            "rejected_reasons": dict(sorted(search.rejected.items())),
            "failed": len(search.failed),
            "failed_reasons": [f["failed"] for f in search.failed],
            "thinner_than_min": len(search.rows) - len(rows),
        },
        "designs": search.rows,
        "pareto_diameter": [rows[i] for i in pareto_front(rows, "outer_diameter_mm")],
        "pareto_mass": [rows[i] for i in pareto_front(rows, "mass_g")],
        "best": best,
        "verification": verification,
        "verified_best": _best(verified),
        "verdict": {
            "any_meets_stress": any(r["meets_stress"] for r in rows),
            "any_meets_fatigue": any(r["meets_fatigue"] for r in rows),
            "verified_meets_stress": any(v["meets_stress"] for v in verified),
            "verified_meets_fatigue": any(v["meets_fatigue"] for v in verified),
            "any_meets_all": any(r["meets_all"] for r in rows),
            "verified_meets_all": chosen is not None,
        },
        "chosen": chosen,
        "seed_table3": _seed_reference(s),
        "seconds": time.perf_counter() - t0,
        "stage_seconds": {
            "lhs": t_lhs,
            "refine": t_refine,
            "verify_and_seed": time.perf_counter() - t0 - t_lhs - t_refine,
        },
    }

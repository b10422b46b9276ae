"""Is the seed's 972 MPa reachable? A seeded search over an extended spring family.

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

from anklegait._extras import require
from anklegait.parallel import parallel_map
from anklegait.spring.material import MARAGING_300, Material
from anklegait.spring.params import MIN_CLEARANCE_MM, SEED_TABLE3, SpringParams
from anklegait.spring.solve import DEFAULT_MESH_MM, DEFAULT_TORQUE_NM
from anklegait.spring.study import TARGET_TOTAL_NM_PER_DEG, fatigue_check, stack_count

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
    "seconds",
)


@dataclass(frozen=True)
class FeasibilitySettings:
    """Targets, search budget and evaluation settings (mm, Nm, Nm/°)."""

    target_k_nm_per_deg: float = 7.5
    torque_nm: float = DEFAULT_TORQUE_NM
    max_stress_fraction: float = 0.5
    total_k_nm_per_deg: float = TARGET_TOTAL_NM_PER_DEG
    n_samples: int = 32
    n_refine: int = 16
    n_verify: int = 4
    seed: int = 0
    mesh_mm: float = 1.0
    verify_mesh_mm: float = 0.35
    slot_divisions: float = 3.0
    sample_thickness_mm: tuple[float, float] = (1.0, 3.0)
    max_plate_mm: float = 6.0
    min_thickness_mm: float = 0.3
    backend: str = "process"
    workers: int | None = None
    bounds: dict[str, tuple[float, float]] = field(default_factory=lambda: dict(DEFAULT_BOUNDS))

    def __post_init__(self) -> None:
        positive = ("target_k_nm_per_deg", "torque_nm", "max_stress_fraction", "mesh_mm")
        for name in (*positive, "verify_mesh_mm", "total_k_nm_per_deg", "max_plate_mm"):
            if not getattr(self, name) > 0:
                raise ValueError(
                    f"FeasibilitySettings.{name} must be > 0, got {getattr(self, name)}"
                )
        for name in ("n_samples", "n_refine", "n_verify"):
            if getattr(self, name) < 0:
                raise ValueError(f"FeasibilitySettings.{name} must be >= 0")
        if self.n_samples < 1:
            raise ValueError("FeasibilitySettings.n_samples must be >= 1")
        missing = set(DEFAULT_BOUNDS) - set(self.bounds)
        if missing:
            raise ValueError(f"FeasibilitySettings.bounds lacks {sorted(missing)}")

    @property
    def target_rotation_deg(self) -> float:
        """Rotation of a spring at the target stiffness under the torque."""
        return self.torque_nm / self.target_k_nm_per_deg


def design_mesh_mm(p: SpringParams, nominal_mm: float, divisions: float) -> float:
    """Mesh size for ``p``: ``nominal_mm``, but at most the U-turn slot radius / ``divisions``.

    The mesh refines only at the root fillets; a tight U-turn slot (radius R_outer − d) is a
    stress raiser of its own, read up to 20 % low on a 1 mm mesh (see docs/spring.md).
    ``divisions <= 0`` turns this off."""
    if divisions <= 0:
        return nominal_mm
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


def _thickness(u_extra: float, s: FeasibilitySettings) -> float:
    return _lerp(u_extra, *s.sample_thickness_mm)


def latin_hypercube(s: FeasibilitySettings) -> np.ndarray:
    """``n_samples`` seeded LHS points in the unit cube (last column: the solve thickness)."""
    return np.asarray(qmc.LatinHypercube(d=len(DIMENSIONS) + 1, seed=s.seed).random(s.n_samples))


def reason_key(problem: str) -> str:
    """The number-free head of a validation message (what is counted)."""
    return problem.split(":")[0].split(" (")[0].strip()


def evaluate_design(job: dict[str, Any]) -> dict[str, Any]:
    """Picklable worker: mesh, solve and measure the area of one design; failures are caught."""
    from anklegait.spring.mesh import mesh_spring
    from anklegait.spring.solve import solve_mesh

    p = SpringParams(**job["params"])
    try:
        sm = mesh_spring(p, job["mesh_mm"])
        res = solve_mesh(sm, p.thickness_mm, job["torque_nm"]).result
    except Exception as exc:  # a failed mesh/solve is counted, not fatal
        return {"params": p.to_dict(), "failed": f"{type(exc).__name__}: {exc}"}
    return {
        "params": p.to_dict(),
        "stiffness_nm_per_deg": res.stiffness_nm_per_deg,
        "max_von_mises_mpa": res.max_von_mises_mpa,
        "max_von_mises_radius_mm": res.max_von_mises_radius_mm,
        "area_mm2": _area_mm2(sm.mesh),
        "dofs": res.dofs,
        "mesh_mm": job["mesh_mm"],
        "seconds": res.seconds,
    }


def _area_mm2(mesh: Any) -> float:
    """Plate area (mm²) integrated on the curved P2 mesh."""
    skfem = require("skfem", "spring")
    basis = skfem.CellBasis(mesh, skfem.ElementTriP2(), intorder=2)
    one = skfem.Functional(lambda w: 1.0 + 0.0 * w.x[0])
    return float(one.assemble(basis))


def at_target(row: dict[str, Any], s: FeasibilitySettings, m: Material = MARAGING_300) -> dict:
    """Scale an evaluated design to the target stiffness (k ∝ t; σ at fixed rotation ∝ k)."""
    p = SpringParams(**row["params"])
    k, t = row["stiffness_nm_per_deg"], p.thickness_mm
    t_star = t * s.target_k_nm_per_deg / k
    stress_star = row["max_von_mises_mpa"] * k / s.target_k_nm_per_deg
    mass_g = row["area_mm2"] * t_star * m.density_g_cm3 / 1000.0
    stack = stack_count(s.target_k_nm_per_deg, s.total_k_nm_per_deg)
    fatigue = fatigue_check(stress_star, m)
    return {
        "params_at_target": p.with_(thickness_mm=t_star).to_dict(),
        "outer_diameter_mm": 2.0 * p.outer_radius_mm,
        "k_per_mm_nm_per_deg": k / t,
        "stress_per_deg_mpa": stress_star / s.target_rotation_deg,
        "thickness_at_target_mm": t_star,
        "max_von_mises_at_target_mpa": stress_star,
        "safety_factor_at_target": m.yield_mpa / stress_star,
        "mass_g": mass_g,
        "stack_springs": stack["springs"],
        "stack_nm_per_deg": stack["total_nm_per_deg"],
        "stack_mass_g": stack["springs"] * mass_g,
        "goodman_factor": fatigue["goodman_factor_pulsating"],
        "energy_fraction": energy_fraction(
            s.torque_nm, s.target_rotation_deg, row["area_mm2"] * t_star, stress_star, m
        ),
        "meets_stress": bool(stress_star <= s.max_stress_fraction * m.yield_mpa),
        "meets_fatigue": bool(fatigue["safe_pulsating"]),
        "plates_per_spring": max(1, math.ceil(t_star / s.max_plate_mm)),
        "stack_axial_mm": stack["springs"] * t_star,
        "thickness_ok": bool(t_star >= s.min_thickness_mm),
    }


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

    def job(self, p: SpringParams, nominal_mm: float, divisions: float) -> dict[str, Any]:
        """A worker job on ``design_mesh_mm`` (the U-turn slot gets resolved)."""
        mesh = design_mesh_mm(p, nominal_mm, divisions)
        return {"params": p.to_dict(), "mesh_mm": mesh, "torque_nm": self.s.torque_nm}

    def run(self, units: np.ndarray, stage: str) -> None:
        """Validate, evaluate (parallel) and scale a batch of unit-cube points."""
        valid: list[tuple[np.ndarray, SpringParams]] = []
        for u in units:
            self.n_candidates += 1
            p = design_from_unit(u[:-1], _thickness(u[-1], self.s), self.s.bounds)
            problems = p.problems()
            for key in {reason_key(q) for q in problems}:
                self.rejected[key] = self.rejected.get(key, 0) + 1
            if not problems:
                valid.append((u, p))
        self.say(f"{stage}: evaluating {len(valid)} of {len(units)} designs")
        jobs = [self.job(p, self.s.mesh_mm, self.s.slot_divisions) for _, p in valid]
        out = parallel_map(evaluate_design, jobs, backend=self.s.backend, workers=self.s.workers)
        for (u, _), row in zip(valid, out, strict=True):
            if "failed" in row:
                self.failed.append(row)
                continue
            self.units.append(u)
            self.rows.append({"stage": stage, **row, **at_target(row, self.s)})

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
        width = len(DIMENSIONS) + 1
        if not picks:
            return np.empty((0, width))
        steps = rng.normal(0.0, 0.08, size=(len(picks), width))
        return np.clip(np.asarray(picks) + steps, 0.0, 1.0)


def _best(rows: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Lowest stress; smallest and lightest designs that meet the stress / fatigue criteria."""
    out: dict[str, Any] = {}
    if rows:
        out["lowest_stress"] = min(rows, key=lambda r: r["max_von_mises_at_target_mpa"])
    for crit in ("meets_stress", "meets_fatigue"):
        ok = [r for r in rows if r[crit]]
        out[f"smallest_{crit}"] = min(ok, key=lambda r: r["outer_diameter_mm"]) if ok else None
        out[f"lightest_{crit}"] = min(ok, key=lambda r: r["mass_g"]) if ok else None
    return out


def _verify_picks(best: dict[str, Any], rows: Sequence[dict[str, Any]], n: int) -> list[dict]:
    """The lowest stress, then alternately the lightest and the smallest designs that meet
    the stress criterion on the search mesh (deduplicated, at most ``n``)."""
    ok = [r for r in rows if r["meets_stress"]]
    light = sorted(ok, key=lambda r: r["mass_g"])
    small = sorted(ok, key=lambda r: r["outer_diameter_mm"])
    pairs = [r for pair in zip(light, small, strict=True) for r in pair]
    picks = [best.get("lowest_stress"), *pairs]
    unique = {id(r): r for r in picks if r is not None}
    return list(unique.values())[:n]


def _verify(search: _Search, picks: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """Re-evaluate ``picks`` on the verification mesh; both stresses and the fine verdict."""
    s = search.s
    jobs = [
        search.job(SpringParams(**r["params"]), s.verify_mesh_mm, 2 * s.slot_divisions)
        for r in picks
    ]
    fine = parallel_map(evaluate_design, jobs, backend=s.backend, workers=s.workers)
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


def _seed_reference(s: FeasibilitySettings) -> dict[str, Any]:
    p = SEED_TABLE3
    row = evaluate_design(
        {"params": p.to_dict(), "mesh_mm": DEFAULT_MESH_MM, "torque_nm": s.torque_nm}
    )
    return row if "failed" in row else {**row, **at_target(row, s)}


def _criteria(s: FeasibilitySettings, m: Material = MARAGING_300) -> dict[str, Any]:
    allow = fatigue_check(1.0, m)["allowable_peak_pulsating_mpa"]
    return {
        "target_k_nm_per_deg": s.target_k_nm_per_deg,
        "torque_nm": s.torque_nm,
        "target_rotation_deg": s.target_rotation_deg,
        "allowable_stress_mpa": s.max_stress_fraction * m.yield_mpa,
        "fatigue_allowable_peak_mpa": allow,
        "min_thickness_mm": s.min_thickness_mm,
        "max_plate_mm": s.max_plate_mm,
        "material": m.name,
        "density_g_cm3": m.density_g_cm3,
    }


def run_feasibility(
    s: FeasibilitySettings | None = None, progress: Callable[[str], None] | None = None
) -> dict[str, Any]:
    """The whole search as a JSON-ready dict (keys: :data:`RESULT_KEYS`)."""
    s = s or FeasibilitySettings()
    say = progress or (lambda _msg: None)
    t0 = time.perf_counter()
    search = _Search(s, say)
    search.run(latin_hypercube(s), "lhs")
    t_lhs = time.perf_counter() - t0
    if s.n_refine and search.rows:
        search.run(search.refine(), "refine")
    t_refine = time.perf_counter() - t0 - t_lhs
    rows = [search.rows[i] for i in search.usable()]
    best = _best(rows)
    say(f"verifying up to {s.n_verify} designs on a {s.verify_mesh_mm} mm mesh")
    picks = _verify_picks(best, rows, s.n_verify)
    verification = _verify(search, picks) if picks else []
    verified = [v for v in verification if "failed" not in v]
    return {
        "settings": {**asdict(s), "dimensions": list(DIMENSIONS)},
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
        },
        "seed_table3": _seed_reference(s),
        "seconds": time.perf_counter() - t0,
        "stage_seconds": {
            "lhs": t_lhs,
            "refine": t_refine,
            "verify_and_seed": time.perf_counter() - t0 - t_lhs - t_refine,
        },
    }


FRONT_HEADER = [
    "N",
    "d",
    "L",
    "R_outer",
    "H",
    "h",
    "fillet",
    "root",
    "⌀ (mm)",
    "t* (mm)",
    "mass (g)",
    "VM* (MPa)",
    "SF",
    "Goodman",
]


def front_row(r: dict[str, Any]) -> list[Any]:
    """One design as a table row (geometry in mm, values at the target stiffness)."""
    p = r["params"]
    keys = ("d_mm", "l_mm", "r_outer_mm", "window_mm", "bore_radius_mm", "fillet_mm", "root_mm")
    return [
        p["n_arms"],
        *[round(p[k], 2) for k in keys],
        round(r["outer_diameter_mm"], 1),
        round(r["thickness_at_target_mm"], 2),
        round(r["mass_g"], 1),
        round(r["max_von_mises_at_target_mpa"]),
        round(r["safety_factor_at_target"], 2),
        round(r["goodman_factor"], 2),
    ]


def summary_rows(res: dict[str, Any]) -> list[tuple[str, list[str], list[list[Any]]]]:
    """Printable tables: counts, both Pareto fronts, the mesh verification and the verdict."""
    c, crit = res["counts"], res["criteria"]
    counts = [[k, v] for k, v in c.items() if k not in ("rejected_reasons", "failed_reasons")]
    counts += [[f"rejected: {k}", v] for k, v in c["rejected_reasons"].items()]
    ver = [
        [
            round(v["outer_diameter_mm"], 1),
            round(v["thickness_at_target_mm"], 2),
            round(v["mass_g"], 1),
            round(v["search_mesh_mm"], 3),
            round(v["mesh_mm"], 3),
            round(v["stress_search_mpa"]),
            round(v["max_von_mises_at_target_mpa"]),
            round(v["stress_error_pct"], 2),
            round(v["stiffness_error_pct"], 2),
            v["meets_stress"],
            v["meets_fatigue"],
        ]
        for v in res["verification"]
        if "failed" not in v
    ]
    target = (
        f"at {crit['target_k_nm_per_deg']} Nm/° and {crit['torque_nm']} Nm "
        f"(allowed {crit['allowable_stress_mpa']:.0f} MPa, Goodman "
        f"{crit['fatigue_allowable_peak_mpa']:.0f} MPa)"
    )
    return [
        ("search counts", ["what", "n"], counts),
        (f"Pareto front, stress vs mass {target}", FRONT_HEADER, _rows(res["pareto_mass"])),
        (f"Pareto front, stress vs ⌀ {target}", FRONT_HEADER, _rows(res["pareto_diameter"])),
        (
            "search mesh vs verification mesh (best designs)",
            [
                "⌀ (mm)",
                "t* (mm)",
                "mass (g)",
                "mesh search",
                "mesh verify",
                "VM* search",
                "VM* verify",
                "ΔVM (%)",
                "Δk (%)",
                "stress ok",
                "fatigue ok",
            ],
            ver,
        ),
        ("verdict", ["question", "answer"], [[k, v] for k, v in res["verdict"].items()]),
    ]


def _rows(rows: Sequence[dict[str, Any]]) -> list[list[Any]]:
    return [front_row(r) for r in rows]


#: A design found by the default search (``anklegait spring feasibility --json f.json``,
#: seed 0: the lightest one that meets the stress target on the verification mesh). Only its
#: parameters are kept here; the demo evaluates it afresh.
FEASIBLE_EXAMPLE = SpringParams(
    r_outer_mm=7.49,
    t_inner_mm=1.31,
    l_mm=19.29,
    d_mm=1.05,
    window_mm=19.52,
    bore_radius_mm=12.77,
    n_arms=5,
    thickness_mm=1.5,
    fillet_mm=0.7,
    root_mm=3.8,
)


def add_demo_section(sec: Any, mesh_mm: float = DEFAULT_MESH_MM) -> list[dict[str, Any]]:
    """Add the feasibility answer to a report section: the seed's Table 3 design beside
    :data:`FEASIBLE_EXAMPLE`, both evaluated now and scaled to 7.5 Nm/° at 20 Nm."""
    s = FeasibilitySettings()
    rows = []
    for p in (SEED_TABLE3, FEASIBLE_EXAMPLE):
        mesh = design_mesh_mm(p, mesh_mm, s.slot_divisions)
        row = evaluate_design({"params": p.to_dict(), "mesh_mm": mesh, "torque_nm": s.torque_nm})
        rows.append({**row, **at_target(row, s)})
    sec.table(
        ["design", "N", "⌀ (mm)", "t* (mm)", "mass (g)", "VM* (MPa)", "SF", "Goodman", "mesh"],
        [
            [
                name,
                r["params"]["n_arms"],
                round(r["outer_diameter_mm"], 1),
                round(r["thickness_at_target_mm"], 2),
                round(r["mass_g"], 1),
                round(r["max_von_mises_at_target_mpa"]),
                round(r["safety_factor_at_target"], 2),
                round(r["goodman_factor"], 2),
                round(r["mesh_mm"], 3),
            ]
            for name, r in zip(("seed Table 3 (our model)", "search result"), rows, strict=True)
        ],
        caption=(
            f"Is the seed's 972 MPa reachable? Both scaled to {s.target_k_nm_per_deg} Nm/° "
            f"(plate thickness t*) at {s.torque_nm} Nm; allowed "
            f"{s.max_stress_fraction * MARAGING_300.yield_mpa:.0f} MPa."
        ),
    )
    sec.text(
        "Stress at a fixed stiffness and torque depends only on the in-plane shape, so a lower "
        "stress costs size and mass: `anklegait spring feasibility` searches the extended "
        "family (docs/spring.md, 'Is the seed's 972 MPa reachable?')."
    )
    return rows

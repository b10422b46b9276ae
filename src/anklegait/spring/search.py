"""A seeded search over one spring family (:mod:`.families`): the seed's 972 MPa question, and
the lightest design that meets every criterion (stiffness ± 5 %, safety factor, Goodman at
10⁷ cycles, outer-diameter envelope) on a plate rounded to ``plate_step_mm``.

Each in-plane shape is solved once (at its sampled thickness) and scaled exactly to the target
stiffness and the built plate (:mod:`.scaling`), so a search explores the in-plane shape only;
the cost of a low stress shows up as outer diameter, plate thickness and mass. A thickness at
the target below ``min_thickness_mm`` (impractical) or above ``max_spring_thickness_mm`` (when
set: more than the housing takes) is excluded from the fronts, the refinement and the
verification, and a built plate outside them fails ``meets_all``.

Search: a scrambled Latin hypercube (``scipy.stats.qmc``, seeded) over the family's unit cube,
then a seeded local refinement around the Pareto fronts, then a re-evaluation of the best
designs on a finer mesh to measure the search mesh's stress error. Settings:
:class:`~anklegait.spring.settings.FeasibilitySettings`; result: :class:`FeasibilityResult`.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from scipy.stats import qmc

from anklegait.parallel import parallel_map
from anklegait.spring.criteria import fatigue_check, ideal_bending_mass_g, stored_energy_nmm
from anklegait.spring.families import SpringFamily, lerp
from anklegait.spring.material import MARAGING_300, Material
from anklegait.spring.params import SEED_TABLE3, InvalidSpringError
from anklegait.spring.scaling import Row, at_target
from anklegait.spring.settings import FeasibilitySettings, FeasibilityTargets
from anklegait.spring.solve import DEFAULT_MESH_MM, Design, design_from_dict, evaluate_job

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


#: The refinement's first step (unit cube) and how many of the lightest passing designs it
#: steps from with ``refine_parents="lightest"``.
REFINE_SIGMA = 0.08
LIGHTEST_PARENTS = 3


# ------------------------------------------------------------------------------ results
@dataclass(frozen=True)
class SearchCriteria:
    """What every design of a search was judged by (MPa, Nm, Nm/°, mm, g, mJ)."""

    family: str
    target_k_nm_per_deg: float
    stiffness_tolerance: float
    stiffness_per: str
    torque_nm: float
    torque_per: str
    target_rotation_deg: float
    allowable_stress_mpa: float
    fatigue_allowable_peak_mpa: float
    min_safety_factor: float
    fatigue_cases: str
    max_outer_diameter_mm: float
    plate_step_mm: float
    design_allowable_mpa: float
    stored_energy_mj: float
    ideal_mass_at_allowable_g: float
    min_thickness_mm: float
    max_plate_mm: float
    material: str
    density_g_cm3: float


def search_criteria(
    family: str, t: FeasibilityTargets, m: Material = MARAGING_300
) -> SearchCriteria:
    """The criteria of a search of ``family`` under targets ``t`` (per spring)."""
    energy_mj = stored_energy_nmm(t.torque_nm, t.target_k_nm_per_deg)
    return SearchCriteria(
        family=family,
        target_k_nm_per_deg=t.target_k_nm_per_deg,
        stiffness_tolerance=t.stiffness_tolerance,
        stiffness_per="spring",
        torque_nm=t.torque_nm,
        torque_per="spring",
        target_rotation_deg=t.target_rotation_deg,
        allowable_stress_mpa=t.max_stress_fraction * m.yield_mpa,
        fatigue_allowable_peak_mpa=fatigue_check(1.0, m)["allowable_peak_pulsating_mpa"],
        min_safety_factor=t.min_safety_factor,
        fatigue_cases=t.fatigue_cases,
        max_outer_diameter_mm=t.max_outer_diameter_mm,
        plate_step_mm=t.plate_step_mm,
        design_allowable_mpa=t.allowable_mpa,
        stored_energy_mj=energy_mj,
        ideal_mass_at_allowable_g=ideal_bending_mass_g(energy_mj, t.allowable_mpa, m),
        min_thickness_mm=t.min_thickness_mm,
        max_plate_mm=t.max_plate_mm,
        material=m.name,
        density_g_cm3=m.density_g_cm3,
    )


@dataclass(frozen=True)
class SearchCounts:
    """Candidates of a search and what became of them (rejected by validation, failed to mesh
    or solve, evaluated; evaluated but thinner than ``min_thickness_mm`` or thicker than
    ``max_spring_thickness_mm`` at the target)."""

    candidates: int
    evaluated: int
    rejected: int
    rejected_reasons: dict[str, int]
    failed: int
    failed_reasons: list[str]
    thinner_than_min: int
    thicker_than_max: int


@dataclass(frozen=True)
class Verdict:
    """Whether any design meets the stress / fatigue / every criterion, on the search mesh and
    after verification on the fine mesh."""

    any_meets_stress: bool
    any_meets_fatigue: bool
    verified_meets_stress: bool
    verified_meets_fatigue: bool
    any_meets_all: bool
    verified_meets_all: bool


@dataclass(frozen=True)
class StageSeconds:
    """Wall time (s) of the search's stages."""

    lhs: float
    refine: float
    verify_and_seed: float


@dataclass(frozen=True)
class FeasibilityResult:
    """A finished search (JSON through :meth:`to_json`, keys :data:`RESULT_KEYS`).

    Rows (``designs``, the fronts, ``verification``, ``chosen``, ``seed_table3``) are
    evaluation rows: an ``evaluate_job`` result plus the :func:`~.scaling.at_target` fields.
    ``best`` and ``verified_best`` name rows (``lowest_stress``, ``lightest_meets_all``,
    ``smallest_/lightest_meets_stress``, ``smallest_/lightest_meets_fatigue``; ``lowest_stress``
    only when there are rows)."""

    settings: FeasibilitySettings
    criteria: SearchCriteria
    counts: SearchCounts
    designs: list[Row]
    pareto_diameter: list[Row]
    pareto_mass: list[Row]
    best: dict[str, Row | None]
    verification: list[Row]
    verified_best: dict[str, Row | None]
    verdict: Verdict
    seed_table3: Row
    chosen: Row | None
    seconds: float
    stage_seconds: StageSeconds

    @property
    def family(self) -> str:
        """Name of the searched family."""
        return self.settings.family.name

    def to_json(self) -> dict[str, Any]:
        """The JSON object ``anklegait spring feasibility --json`` writes."""
        return {
            "settings": self.settings.to_json(),
            "criteria": asdict(self.criteria),
            "counts": asdict(self.counts),
            "designs": self.designs,
            "pareto_diameter": self.pareto_diameter,
            "pareto_mass": self.pareto_mass,
            "best": self.best,
            "verification": self.verification,
            "verified_best": self.verified_best,
            "verdict": asdict(self.verdict),
            "chosen": self.chosen,
            "seed_table3": self.seed_table3,
            "seconds": self.seconds,
            "stage_seconds": asdict(self.stage_seconds),
        }


@dataclass(frozen=True)
class RescreenResult:
    """A finished search's rows judged again under other targets (search mesh, not verified)."""

    criteria: SearchCriteria
    designs: int
    meet_all: int
    lightest_meets_all: Row | None
    verified: bool = False

    def to_json(self) -> dict[str, Any]:
        """The JSON object ``anklegait spring rescreen --json`` writes."""
        return asdict(self)


# ----------------------------------------------------------------------------- sampling
def unit_to_design(u: Sequence[float], s: FeasibilitySettings) -> Design:
    """The design of ``s.family`` at unit-cube point ``u`` (last coordinate: solve thickness)."""
    t = lerp(u[-1], *s.budget.sample_thickness_mm)
    return s.family.from_unit(u[:-1], t, s.targets.max_outer_diameter_mm)


def latin_hypercube(s: FeasibilitySettings) -> np.ndarray:
    """``n_samples`` seeded LHS points in the unit cube (last column: the solve thickness)."""
    d = len(s.dimensions) + 1
    return np.asarray(qmc.LatinHypercube(d=d, seed=s.budget.seed).random(s.budget.n_samples))


def reason_key(problem: str) -> str:
    """The number-free head of a validation message, after its parameter (what is counted)."""
    head, _, rest = problem.partition(": ")
    return (rest or head).split(":")[0].split(" (")[0].strip()


def pareto_front(rows: Sequence[Row], cost: str) -> list[int]:
    """Indices (into ``rows``) not dominated in (max_von_mises_at_target_mpa, ``cost``)."""
    pts = [(r["max_von_mises_at_target_mpa"], r[cost]) for r in rows]
    keep = [
        i
        for i, (a, b) in enumerate(pts)
        if not any((c <= a and e <= b) and (c < a or e < b) for c, e in pts)
    ]
    return sorted(keep, key=lambda i: pts[i][1])


def design_job(p: Design, mesh_mm: float, torque_nm: float) -> dict[str, Any]:
    """An :func:`~anklegait.spring.solve.evaluate_job` job for ``p`` on ``mesh_mm``."""
    return {"params": p.to_dict(), "family": p.family, "mesh_mm": mesh_mm, "torque_nm": torque_nm}


def evaluate_at_target(
    p: Design,
    family: SpringFamily,
    targets: FeasibilityTargets,
    mesh_mm: float = DEFAULT_MESH_MM,
    factor: float = 2.0,
) -> Row:
    """Evaluate one design of ``family`` on ``mesh_mm`` (capped for its narrowest feature at
    ``factor`` × the family's divisions) and scale it to the targets (``{"failed": ...}`` on a
    mesh failure)."""
    row = evaluate_job(design_job(p, family.mesh_mm(p, mesh_mm, factor), targets.torque_nm))
    return row if "failed" in row else {**row, **at_target(row, targets)}


# ------------------------------------------------------------------------------- search
class _Search:
    """Bookkeeping of one run: candidates, rejections, failures and evaluated rows."""

    def __init__(self, s: FeasibilitySettings, say: Callable[[str], None]) -> None:
        self.s, self.say = s, say
        self.rows: list[Row] = []
        self.units: list[np.ndarray] = []
        self.rejected: dict[str, int] = {}
        self.failed: list[Row] = []
        self.n_candidates = 0

    def evaluate(self, designs: Sequence[Design], nominal_mm: float, factor: float) -> list[Row]:
        """Evaluate ``designs`` (in parallel) on the family's capped ``nominal_mm`` mesh."""
        s = self.s
        jobs = [
            design_job(p, s.family.mesh_mm(p, nominal_mm, factor), s.targets.torque_nm)
            for p in designs
        ]
        return parallel_map(evaluate_job, jobs, backend=s.budget.backend, workers=s.budget.workers)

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
        out = self.evaluate([p for _, p in valid], self.s.budget.mesh_mm, 1.0)
        for (u, _), row in zip(valid, out, strict=True):
            if "failed" in row:
                self.failed.append(row)
                continue
            self.units.append(u)
            unit = [float(x) for x in u]
            self.rows.append(
                {"stage": stage, "unit": unit, **row, **at_target(row, self.s.targets)}
            )

    def usable(self) -> list[int]:
        """Indices of the rows whose thickness at the target is within the targets' bounds
        (not thinner than ``min_thickness_mm``, not thicker than ``max_spring_thickness_mm``)."""
        return [i for i, r in enumerate(self.rows) if r["thickness_ok"]]

    def parents(self) -> list[np.ndarray]:
        """The units the refinement steps from (:attr:`SearchBudget.refine_parents`)."""
        ok = self.usable()
        if self.s.budget.refine_parents == "lightest":
            passing = sorted((i for i in ok if self.rows[i]["meets_all"]),
                             key=lambda i: self.rows[i]["built_mass_g"])  # fmt: skip
            if passing:
                return [self.units[i] for i in passing[:LIGHTEST_PARENTS]]
        fronts = pareto_front([self.rows[i] for i in ok], "mass_g")
        fronts += pareto_front([self.rows[i] for i in ok], "outer_diameter_mm")
        return [self.units[ok[i]] for i in dict.fromkeys(fronts)] or self.units[:1]

    def refine(self, n: int | None = None, round_index: int = 0) -> np.ndarray:
        """``n`` (default ``n_refine``) seeded Gaussian steps (σ 0.08 / 2^round in the unit
        cube) around :meth:`parents`."""
        rng = np.random.default_rng(self.s.budget.seed + 1 + round_index)
        parents = self.parents()
        n = self.s.budget.n_refine if n is None else n
        picks = [parents[i % len(parents)] for i in range(n)] if parents else []
        width = len(self.s.dimensions) + 1
        if not picks:
            return np.empty((0, width))
        steps = rng.normal(0.0, REFINE_SIGMA / 2.0**round_index, size=(len(picks), width))
        return np.clip(np.asarray(picks) + steps, 0.0, 1.0)

    def counts(self, usable: int) -> SearchCounts:
        """What became of the candidates (``usable``: rows kept for the fronts)."""
        return SearchCounts(
            candidates=self.n_candidates,
            evaluated=len(self.rows),
            rejected=self.n_candidates - len(self.rows) - len(self.failed),
            rejected_reasons=dict(sorted(self.rejected.items())),
            failed=len(self.failed),
            failed_reasons=[f["failed"] for f in self.failed],
            thinner_than_min=sum(
                1 for r in self.rows if not r["thickness_ok"] and not r["thicker_than_max"]
            ),
            thicker_than_max=sum(1 for r in self.rows if r["thicker_than_max"]),
        )


def best_designs(rows: Sequence[Row]) -> dict[str, Row | None]:
    """Lowest stress; smallest and lightest designs that meet the stress / fatigue criteria;
    the lightest (built plate) that meets every criterion."""
    out: dict[str, Row | None] = {}
    if rows:
        out["lowest_stress"] = min(rows, key=lambda r: r["max_von_mises_at_target_mpa"])
    ok_all = [r for r in rows if r["meets_all"]]
    out["lightest_meets_all"] = min(ok_all, key=lambda r: r["built_mass_g"]) if ok_all else None
    for crit in ("meets_stress", "meets_fatigue"):
        ok = [r for r in rows if r[crit]]
        out[f"smallest_{crit}"] = min(ok, key=lambda r: r["outer_diameter_mm"]) if ok else None
        out[f"lightest_{crit}"] = min(ok, key=lambda r: r["mass_g"]) if ok else None
    return out


def verify_picks(
    best: dict[str, Row | None], rows: Sequence[Row], n: int, t: FeasibilityTargets
) -> list[Row]:
    """The lightest design that meets every criterion on the search mesh, then the lightest
    that come within 10 % of the allowable stress, up to half of ``n``; then the lowest stress,
    then alternately the lightest and the smallest designs that meet the stress criterion
    (deduplicated, at most ``n``)."""
    near = [
        r
        for r in rows
        if r["meets_all"]
        or (
            r["built_max_von_mises_mpa"] <= 1.1 * t.allowable_mpa
            and r["meets_envelope"]
            and r["meets_min_plate"]
            and r["meets_max_thickness"]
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


def verify(search: _Search, picks: Sequence[Row]) -> list[Row]:
    """Re-evaluate ``picks`` on the verification mesh; both stresses and the fine verdict."""
    s = search.s
    designs = [design_from_dict(r["params"], r["family"]) for r in picks]
    fine = search.evaluate(designs, s.budget.verify_mesh_mm, 2)
    out = []
    for r, f in zip(picks, fine, strict=True):
        if "failed" in f:
            out.append({"params": r["params"], "failed": f["failed"]})
            continue
        ft = {**f, **at_target(f, s.targets)}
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


def verdict(rows: Sequence[Row], verified: Sequence[Row], chosen: Row | None) -> Verdict:
    """Whether any row (and any verified row) meets the stress, fatigue and every criterion."""
    return Verdict(
        any_meets_stress=any(r["meets_stress"] for r in rows),
        any_meets_fatigue=any(r["meets_fatigue"] for r in rows),
        verified_meets_stress=any(v["meets_stress"] for v in verified),
        verified_meets_fatigue=any(v["meets_fatigue"] for v in verified),
        any_meets_all=any(r["meets_all"] for r in rows),
        verified_meets_all=chosen is not None,
    )


def rescreen(rows: Sequence[Row], family: str, targets: FeasibilityTargets) -> RescreenResult:
    """A finished search's evaluated designs (``rows``, of ``family``) judged again under other
    ``targets`` (e.g. a torque shared by a stack, or one fatigue case) by the exact linear
    scaling, without solving again: counts and the lightest design meeting every criterion (on
    the search mesh, not verified)."""
    judged = [{**r, **at_target(r, targets)} for r in rows]
    ok = sorted((r for r in judged if r["meets_all"]), key=lambda r: r["built_mass_g"])
    return RescreenResult(
        criteria=search_criteria(family, targets),
        designs=len(judged),
        meet_all=len(ok),
        lightest_meets_all=ok[0] if ok else None,
    )


def refine_sizes(n_refine: int, rounds: int) -> list[int]:
    """``n_refine`` designs shared by ``rounds`` refinement rounds (the first take the rest)."""
    if rounds < 1:
        raise InvalidSpringError(f"SearchBudget.refine_rounds: must be >= 1, got {rounds}")
    q, r = divmod(n_refine, rounds)
    return [q + (1 if i < r else 0) for i in range(rounds)]


def run_feasibility(
    s: FeasibilitySettings | None = None, progress: Callable[[str], None] | None = None
) -> FeasibilityResult:
    """The whole search: sampling, refinement, verification, fronts and the seed's design."""
    s = s or FeasibilitySettings()
    say = progress or (lambda _msg: None)
    t0 = time.perf_counter()
    search = _Search(s, say)
    units = latin_hypercube(s)
    if s.budget.start_units:
        units = np.vstack([np.asarray(s.budget.start_units, dtype=float), units])
    search.run(units, "lhs")
    t_lhs = time.perf_counter() - t0
    for i, n in enumerate(refine_sizes(s.budget.n_refine, s.budget.refine_rounds)):
        if n and search.rows:
            search.run(search.refine(n, i), "refine")
    t_refine = time.perf_counter() - t0 - t_lhs
    rows = [search.rows[i] for i in search.usable()]
    best = best_designs(rows)
    say(f"verifying up to {s.budget.n_verify} designs on a {s.budget.verify_mesh_mm} mm mesh")
    picks = verify_picks(best, rows, s.budget.n_verify, s.targets)
    verification = verify(search, picks) if picks else []
    verified = [v for v in verification if "failed" not in v]
    verified_best = best_designs(verified)
    chosen = verified_best["lightest_meets_all"]
    seed = evaluate_at_target(
        SEED_TABLE3, s.family_for(SEED_TABLE3.family), s.targets, DEFAULT_MESH_MM
    )
    return FeasibilityResult(
        settings=s,
        criteria=search_criteria(s.family.name, s.targets),
        counts=search.counts(len(rows)),
        designs=search.rows,
        pareto_diameter=[rows[i] for i in pareto_front(rows, "outer_diameter_mm")],
        pareto_mass=[rows[i] for i in pareto_front(rows, "mass_g")],
        best=best,
        verification=verification,
        verified_best=verified_best,
        verdict=verdict(rows, verified, chosen),
        chosen=chosen,
        seed_table3=seed,
        seconds=time.perf_counter() - t0,
        stage_seconds=StageSeconds(
            lhs=t_lhs,
            refine=t_refine,
            verify_and_seed=time.perf_counter() - t0 - t_lhs - t_refine,
        ),
    )

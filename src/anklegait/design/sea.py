"""The SEA as one design (issue 22): for a prosthesis and a person, which spring stack to
machine and how long it lasts, in one flow.

1. Stiffness: the stack stiffness of least objective (:mod:`.stiffness`) on seeded field tests.
2. Load spectrum at that stiffness, per spring at the placement (:mod:`.loads`).
3. Spring: the search of both families for the stiffness per spring, judged on the spectrum and
   the worst torque the motor can put through it, inside the envelope
   (:class:`~.criteria.SpringEnvelope`), checked in 3-D (:mod:`.spring_choice`); beside it one
   hollow torsion bar for the whole stack, sized by its exact axisymmetric FEA
   (:mod:`.torsion_choice`): the lighter passing stack of the two is kept.
4. Back into the loop: the stack's 3-D stiffness in the field test again; its loads re-judge
   the spring, so what ``design.json`` reports is the spring in the loop it will run in.
   When no spring passes 3 and 4 at the energy optimum (or its stack is over the mass aim),
   the shapes that search solved are
   screened at every other stiffness of the sweep at its own measured loads (:mod:`.screen`:
   the exact thickness scaling, no new solve), the sweep is refined between the points where
   the screen's verdict flips, and only the stiffnesses where a shape passes the screen get
   the FEA (finer mesh, 3-D) and the loop, cheapest in objective first
   (:func:`stiffness_order`); the first that passes and meets the mass aim (2 × the seed's
   stack; ``mass_aim``) is chosen, else the first that passes. If none does, no spring is
   chosen and ``design.json`` says so (``spring`` null, ``stiffness_search.passed`` false)
   with the material's bound (:func:`~.screen.energy_bound`) and the envelope that would let a
   shape pass (:func:`~.screen.envelope_needed`).
5. The seed's choice (3 × Table 3 at the ankle) on its own loop's loads beside ours.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field, replace
from typing import Any, Protocol, TypeVar

from anklegait.control.fieldtest import DEFAULT_BODY_MASS_KG, PAPER_SPEEDS, FieldTestConfig
from anklegait.design.criteria import (
    LoadCase,
    SpringEnvelope,
    SpringVerdict,
    ideal_mass_limit_g,
    judge,
    max_mpa_per_nm,
    stride_shares,
)
from anklegait.design.fatigue import LIFE_STRIDES, MARAGING_300_SN
from anklegait.design.loads import (
    PLACEMENTS,
    LoadSpectrum,
    check_placement,
    measure_loads,
    motor_peak_per_spring_nm,
    stiffness_factor,
)
from anklegait.design.screen import (
    Screen,
    binding_criterion,
    criterion_margins,
    energy_bound,
    envelope_needed,
    lighter_failures,
    refine_boundary,
    screen_case,
)
from anklegait.design.spring_choice import (
    SpringBudget,
    SpringChoice,
    choose_dedicated,
    choose_from_shapes,
    choose_spring,
    margin,
    search_targets,
)
from anklegait.design.stiffness import (
    STIFFNESS_GRID,
    CurvePoint,
    TrackingTargets,
    best_point,
    curve_point,
    seed_standing,
    stiffness_curve,
    time_shares,
)
from anklegait.design.torsion_choice import FAMILY as TORSION
from anklegait.design.torsion_choice import choose_torsion, one_bar_case, size_for
from anklegait.errors import AnkleGaitError
from anklegait.sim.components import SEED_SPRING_NM_PER_DEG, default_prosthesis
from anklegait.spring.families import HAIRPIN
from anklegait.spring.material import MARAGING_300
from anklegait.spring.params import SEED_TABLE3
from anklegait.spring.scaling import plates_per_spring
from anklegait.spring.search import design_job
from anklegait.spring.solve import evaluate_job

#: The seed's stack: three Table 3 springs after the belt.
SEED_SPRINGS = 3
#: Spring counts the levers' screen compares at the reported stiffness.
LEVER_SPRINGS = (1, 2, 3, 4, 6)


class SeaDesignError(AnkleGaitError):
    """A design-flow option out of range."""


@dataclass(frozen=True)
class SeaDesignSettings:
    """One design: speeds (m/s), body mass (kg), stack count and placement, the field test's
    cycles, seed and controller (default the SEA cascade of :mod:`anklegait.control.controllers`;
    "pid" = the seed's), the objective's time
    shares and stiffness grid (Nm/°), the tracking targets, the spring budget, the envelope
    every spring must fit, how many stiffnesses the search may try (None: all), how many
    geometric bisections refine the sweep where the screen's verdict flips, whether the
    levers get the FEA and the loop (:func:`fea_levers`; off by default: minutes), whether one
    torsion bar is sized beside the planar stack at each stiffness (:mod:`.torsion_choice`)
    and whether the search goes on past the first passing stiffness to the first whose stack
    also meets the mass aim, ≤ 2 × the seed's stack (:data:`STIFFNESS_RULE`)."""

    speeds_mps: tuple[float, ...] = PAPER_SPEEDS
    body_mass_kg: float = DEFAULT_BODY_MASS_KG
    springs: int = 3
    placement: str = "ankle"
    cycles: int = 30
    seed: int = 1
    controller: str = "cascade"
    time_share: tuple[float, ...] | None = None
    grid_nm_per_deg: tuple[float, ...] = STIFFNESS_GRID
    targets: TrackingTargets = field(default_factory=TrackingTargets)
    budget: SpringBudget = field(default_factory=SpringBudget)
    envelope: SpringEnvelope = field(default_factory=SpringEnvelope)
    max_tries: int | None = None
    refine_steps: int = 3
    levers_fea: bool = False
    torsion: bool = True
    mass_aim: bool = True

    def __post_init__(self) -> None:
        check_placement(self.placement)
        if not 0 <= self.refine_steps <= 8:
            raise SeaDesignError(f"refine-steps: must be 0-8, got {self.refine_steps}")
        if self.max_tries is not None and self.max_tries < 1:
            raise SeaDesignError(f"max-tries: must be >= 1, got {self.max_tries}")
        if not 1 <= self.springs <= 12:
            raise SeaDesignError(f"springs: must be 1-12, got {self.springs}")
        if not self.speeds_mps or not self.grid_nm_per_deg:
            raise SeaDesignError("speeds: need at least one speed and one stiffness")
        if any(not k > 0 for k in self.grid_nm_per_deg):
            raise SeaDesignError(f"grid: stiffnesses must be > 0, got {self.grid_nm_per_deg}")

    def base(self) -> FieldTestConfig:
        """The field test every run starts from (SEA, seeded)."""
        return FieldTestConfig(
            speed_mps=self.speeds_mps[0], actuator="sea", cycles=self.cycles, seed=self.seed,
            body_mass_kg=self.body_mass_kg, controller=self.controller,
        )  # fmt: skip


@dataclass
class StiffnessTry:
    """One stack stiffness of the search (:func:`search_stiffness`): the loads there, the
    spring search's outcome and, when a spring passed, the loop closed on its built stack and
    the spring judged again on that loop's loads (``rejudged``)."""

    point: CurvePoint
    loads: list[LoadSpectrum]
    metrics: dict[str, dict[str, float]]
    case: LoadCase
    choice: SpringChoice
    built_k_nm_per_deg: float | None = None
    final_loads: list[LoadSpectrum] | None = None
    field_test: dict[str, dict[str, float]] | None = None
    final_case: LoadCase | None = None
    rejudged: SpringVerdict | None = None
    screen: Screen | None = None
    #: Where its spring came from (:data:`SOURCES`).
    source: str = "full search"
    #: The other family's outcome at this stiffness when it was not kept (summaries).
    alternatives: list[dict[str, Any]] = field(default_factory=list)
    #: The in-plane shapes the planar search solved here (kept when the torsion bar won).
    planar_shapes: tuple[dict[str, Any], ...] = ()

    @property
    def springs(self) -> int:
        """How many springs its stack has (1 for a torsion bar)."""
        return self.case.springs

    @property
    def stiffness_nm_per_deg(self) -> float:
        """The tried stack stiffness (Nm/°, ankle side)."""
        return self.point.stiffness_nm_per_deg

    @property
    def passed(self) -> bool:
        """A spring meets every criterion here, and again in the loop with its built stack."""
        return self.choice.passed and self.rejudged is not None and self.rejudged.meets_all


@dataclass
class SeaDesign:
    """The flow's result; :meth:`to_json` is ``design.json``. ``chosen`` indexes ``tries``
    (the first that passed) or is None when no stiffness of the sweep gives a passing spring;
    the loop's ``field_test`` and ``final_loads`` are then the energy-optimal stiffness's."""

    settings: SeaDesignSettings
    curve: list[CurvePoint]
    optimum_k_nm_per_deg: float
    meets_tracking: bool
    tries: list[StiffnessTry]
    chosen: int | None
    field_test: dict[str, dict[str, float]]
    final_loads: list[LoadSpectrum]
    seed: dict[str, Any]
    mass: dict[str, Any]
    seconds: float
    screens: dict[float, Screen] = field(default_factory=dict)
    refined_nm_per_deg: list[float] = field(default_factory=list)
    #: The torsion bar's sizing at each screened stiffness (:func:`size_for` JSON).
    torsion_screens: dict[float, dict[str, Any]] = field(default_factory=dict)
    bounds: dict[str, Any] = field(default_factory=dict)
    levers_fea: dict[str, Any] | None = None

    @property
    def chosen_try(self) -> StiffnessTry | None:
        """The try whose spring is built (None: nothing passes)."""
        return None if self.chosen is None else self.tries[self.chosen]

    @property
    def reported_try(self) -> StiffnessTry:
        """The chosen try, else the energy-optimal one (the first)."""
        return self.chosen_try or self.tries[0]

    def to_json(self) -> dict[str, Any]:
        """``design.json`` (the issue's keys first)."""
        return design_json(self)


def optimum_point(d: SeaDesign) -> CurvePoint:
    """The sweep's energy-optimal point, the first tried (a bisection point added later is
    not it, even when its objective is lower)."""
    return next(c for c in d.curve if c.stiffness_nm_per_deg == d.optimum_k_nm_per_deg)


def _spectra(
    s: SeaDesignSettings, k: float | None, n: int, placement: str
) -> tuple[list[LoadSpectrum], dict[str, dict[str, float]]]:
    """Loads and field-test metrics at every speed with stack stiffness ``k`` (None: seed)."""
    loads, metrics = [], {}
    for v in s.speeds_mps:
        cfg = replace(s.base(), speed_mps=v, stiffness_nm_per_deg=k)
        spec, res = measure_loads(cfg, n, placement)
        loads.append(spec)
        metrics[f"{v:g}"] = res.metrics
    return loads, metrics


def load_case(
    s: SeaDesignSettings, loads: list[LoadSpectrum], metrics: dict[str, dict[str, float]],
    k_spring: float, n: int, placement: str,
) -> LoadCase:  # fmt: skip
    """The load case of one spring: spectra, stride shares, worst torque, target stiffness and
    the envelope it shares with the stack's other springs."""
    p = default_prosthesis("sea")
    worst = max(max(x.peak_torque_per_spring_nm for x in loads),
                motor_peak_per_spring_nm(p, n, placement))  # fmt: skip
    shares = time_shares(s.speeds_mps, s.time_share)
    strides = stride_shares(s.speeds_mps, shares,
                            [metrics[f"{v:g}"]["stride_time_s"] for v in s.speeds_mps])  # fmt: skip
    return LoadCase(tuple(loads), strides, worst, k_spring, envelope=s.envelope, springs=n)


def case_at(
    s: SeaDesignSettings, k: float
) -> tuple[list[LoadSpectrum], dict[str, dict[str, float]], LoadCase]:
    """Loads, field-test metrics and one spring's load case at stack stiffness ``k`` (Nm/°,
    ankle side), with the settings' springs and placement."""
    n, placement = s.springs, s.placement
    fac = stiffness_factor(placement, default_prosthesis("sea"))
    loads, metrics = _spectra(s, k, n, placement)
    return loads, metrics, load_case(s, loads, metrics, k * fac / n, n, placement)


def seed_choice(s: SeaDesignSettings) -> dict[str, Any]:
    """The seed's stack (3 × Table 3, after the belt) on its own loop's loads: what it fails."""
    loads, metrics = _spectra(s, None, SEED_SPRINGS, "ankle")
    case = load_case(s, loads, metrics, SEED_SPRING_NM_PER_DEG, SEED_SPRINGS, "ankle")
    mesh = HAIRPIN.mesh_mm(SEED_TABLE3, s.budget.verify_mesh_mm, 2.0)
    row = evaluate_job(design_job(SEED_TABLE3, mesh, 20.0))
    if "failed" in row:
        raise SeaDesignError(f"seed spring: its FEA failed: {row['failed']}")
    v = judge(case, row["stiffness_nm_per_deg"], row["max_von_mises_mpa"] / 20.0,
              2.0 * SEED_TABLE3.outer_radius_mm, SEED_TABLE3.thickness_mm,
              "plane stress")  # fmt: skip
    mass = row["area_mm2"] * SEED_TABLE3.thickness_mm * MARAGING_300.density_g_cm3 / 1000.0
    return {
        "springs": SEED_SPRINGS, "placement": "ankle",
        "stack_stiffness_nm_per_deg": SEED_SPRINGS * SEED_SPRING_NM_PER_DEG,
        "spring": {"stiffness_nm_per_deg": row["stiffness_nm_per_deg"], "mass_g": mass,
                   "outer_diameter_mm": 2.0 * SEED_TABLE3.outer_radius_mm,
                   "thickness_mm": SEED_TABLE3.thickness_mm, **v.to_json()},
        "worst_torque_per_spring_nm": case.worst_torque_nm,
        "load": {f"{x.speed_mps:g}": x.to_json() for x in loads},
        "fails": v.failures(),
    }  # fmt: skip


def mass_report(d: SeaDesign) -> dict[str, Any]:
    """Stack mass against the ideal-bending limit and the aim of ≤ 2 × the seed's stack, at
    the chosen try's loads in its built loop (the energy-optimal try's when nothing passes)."""
    tr = d.reported_try
    case = tr.final_case or tr.case
    n = tr.springs
    seed_stack = d.seed["springs"] * d.seed["spring"]["mass_g"]
    lim = ideal_mass_limit_g(case)
    ideal_stack = n * lim["ideal_mass_g"]
    row = tr.choice.row if d.chosen is not None else None
    stack = n * row["built_mass_g"] if row is not None else None
    aim = 2.0 * seed_stack
    return {
        "at_stack_nm_per_deg": tr.stiffness_nm_per_deg,
        "seed_spring_mass_g": d.seed["spring"]["mass_g"], "seed_stack_mass_g": seed_stack,
        "aim_stack_mass_g": aim, "stack_mass_g": stack,
        "ideal_stack_mass_g": ideal_stack, **{f"ideal_{k}": v for k, v in lim.items()},
        "meets_aim": None if stack is None else bool(stack <= aim),
        "physics_forbids_aim": bool(ideal_stack > aim),
        "utilisation": None if stack is None else ideal_stack / stack,
        "utilisation_needed_for_aim": ideal_stack / aim,
        **feasible_stiffness(d.settings, tr.choice, case),
        "dedicated_search": dedicated_json(d),
        "binding": binding_json(d),
        "by_stiffness": by_stiffness_json(d.screens, d.torsion_screens),
        "levers_fea": d.levers_fea,
        "lightest_fea_passing": lightest_fea_passing(d),
        "conclusion": mass_conclusion(d, stack, aim, ideal_stack),
    }  # fmt: skip


def dedicated_json(d: SeaDesign) -> dict[str, Any] | None:
    """The chosen stiffness's screened spring against its dedicated search's (None: no
    dedicated search ran)."""
    ded = next((t for t in d.tries if t.source == SOURCES[2]), None)
    scr = next((t for t in d.tries if t.source == SOURCES[1] and t.passed), None)
    if ded is None or scr is None:
        return None
    return {"stack_nm_per_deg": ded.stiffness_nm_per_deg,
            "screened_spring_mass_g": _mass_or_none(scr), "screened_family": _family(scr),
            "dedicated_spring_mass_g": _mass_or_none(ded), "dedicated_family": _family(ded),
            "dedicated_passed": ded.passed, "dedicated_fails": _fails(ded) if not ded.passed
            else [], "kept": d.reported_try.source,
            "searches": ded.choice.searches}  # fmt: skip


def _family(tr: StiffnessTry) -> str | None:
    return None if tr.choice.row is None else str(tr.choice.row["family"])


def binding_json(d: SeaDesign) -> dict[str, Any] | None:
    """What binds the chosen spring (each criterion's margin) and why no lighter shape of all
    the searches solved passes at its loads (None: nothing chosen)."""
    ch = d.chosen_try
    v = None if ch is None else ch.rejudged
    if ch is None or v is None:
        return None
    shapes = tuple(x for t in d.tries for x in t.choice.shapes)
    case = ch.final_case or ch.case
    out = {
        "margins": criterion_margins(v),
        "binding": binding_criterion(v),
        "shapes_known": len(shapes),
    }
    if _family(ch) == TORSION:  # the planar shapes judged as one spring would not compare
        return out
    return {**out, **lighter_failures(case, shapes, search_targets(case), spring_mass_g(ch))}


def by_stiffness_json(
    screens: dict[float, Screen], torsion: dict[float, dict[str, Any]] | None = None
) -> list[dict[str, Any]]:
    """Per screened stack stiffness: the ideal-bending stack mass and each family's lightest
    passing stack on the screen (g; None: none passes), the torsion bar's from its FEA sizing."""
    tor = torsion or {}
    return [{"stack_nm_per_deg": k, "ideal_stack_mass_g": x.ideal_stack_mass_g,
             **{f"{f}_stack_mass_g": None if v is None else x.springs * v["mass_g"]
                for f, v in x.lightest_by_family.items()},
             **({f"{TORSION}_stack_mass_g": _best_mass(tor[k])} if k in tor else {})}
            for k, x in sorted(screens.items())]  # fmt: skip


def _best_mass(sizing: dict[str, Any]) -> float | None:
    best = sizing.get("best")
    return None if best is None else float(best["mass_g"])


def lightest_fea_passing(d: SeaDesign) -> dict[str, Any] | None:
    """The lightest stack that passed the FEA and the loop: the chosen one or a lever's."""
    ch = d.chosen_try
    if ch is None:
        return None
    n = ch.springs
    out = {"option": "chosen", "placement": d.settings.placement,
           "stack_nm_per_deg": ch.stiffness_nm_per_deg, "stack_mass_g": n * spring_mass_g(ch),
           "family": _family(ch)}  # fmt: skip
    for name, lev in (d.levers_fea or {}).items():
        if lev["passed"] and lev["stack_mass_g"] < out["stack_mass_g"]:
            out = {"option": name, "placement": lev["placement"],
                   "stack_nm_per_deg": lev["stack_nm_per_deg"],
                   "stack_mass_g": lev["stack_mass_g"],
                   "family": lev["spring"]["family"]}  # fmt: skip
    return out


def mass_conclusion(d: SeaDesign, stack: float | None, aim: float, ideal: float) -> str:
    """One sentence: whether the aim is met, and what the physics and the families say."""
    best = lightest_fea_passing(d)
    if stack is None or best is None:
        return "no spring passes: no stack mass to compare with the aim"
    lead = (f"the lightest FEA-verified passing stack is {best['stack_mass_g']:.1f} g "
            f"({best['option']}, {best['family']}, {best['stack_nm_per_deg']:g} Nm/°, "
            f"{best['placement']}); the aim is {aim:.1f} g")  # fmt: skip
    if best["stack_mass_g"] <= aim:
        return lead + ": met"
    if ideal > aim:
        return lead + f": the physics forbids it (the ideal-bending bound is {ideal:.1f} g)"
    return (lead + f": NOT met, though the ideal-bending bound at the chosen stiffness is "
            f"{ideal:.1f} g; a spring family using at least {100 * ideal / aim:.0f} % of its "
            f"material's ideal energy capacity (the chosen one uses {100 * ideal / stack:.1f} %)"
            " would meet it")  # fmt: skip


def feasible_stiffness(
    s: SeaDesignSettings, choice: SpringChoice, case: LoadCase
) -> dict[str, Any]:
    """The least stack stiffness (Nm/°, ankle side) at which the searches' lowest stress per
    degree of rotation would meet safety, Goodman and Miner: σ = (σ/°)·T/k ≤ c_max·T. (Stress
    only: the thickness grows with k, see ``stiffness_window`` of each search.)"""
    got = [f.get("lowest_stress_per_deg_mpa") for f in choice.searches.values()]
    spd = [float(x) for x in got if x is not None]
    if not spd:
        return {"lowest_stress_per_deg_mpa": None, "least_feasible_stack_nm_per_deg": None}
    fac = stiffness_factor(s.placement, default_prosthesis("sea"))
    k_spring = min(spd) / max_mpa_per_nm(case)
    return {
        "lowest_stress_per_deg_mpa": min(spd),
        "least_feasible_stack_nm_per_deg": case.springs * k_spring / fac,
    }


class _Passes(Protocol):
    @property
    def passed(self) -> bool: ...


T = TypeVar("T", bound=_Passes)

#: The stiffness search's rule, as ``design.json`` states it.
STIFFNESS_RULE = (
    "the energy-optimal stack stiffness of the sweep first (a full spring search); while no "
    "spring meets every criterion (in the loop with its built stack too), the sweep's other "
    "stiffnesses (those meeting the walking tracking targets when any does, plus geometric "
    "bisections where the screen's verdict flips) are screened with that search's solved shapes "
    "at their own loads and one torsion bar is sized there by its FEA, and those where a shape "
    "passes the screen or a bar passes get the FEA check in order of increasing objective: the "
    "first whose stack passes and weighs at most the mass aim (2 x the seed's stack) is chosen, "
    "else the first that passes, i.e. the least energy cost on the refined grid (with "
    "mass_aim off: the first that passes). At each stiffness the lighter passing stack of the "
    "two (planar springs, one torsion bar) is kept"
)


def stiffness_order(curve: Sequence[CurvePoint]) -> list[CurvePoint]:
    """The order the stiffness search tries the sweep's points (:data:`STIFFNESS_RULE`)."""
    best, ok = best_point(curve)
    pool = [c for c in curve if c.meets_tracking] if ok else list(curve)
    rest = sorted((c for c in pool if c is not best),
                  key=lambda c: (c.objective_w, c.stiffness_nm_per_deg))  # fmt: skip
    return [best, *rest]


def search_stiffness(
    order: Sequence[CurvePoint],
    try_one: Callable[[CurvePoint], T],
    max_tries: int | None = None,
    enough: Callable[[T], bool] | None = None,
) -> tuple[list[T], int | None]:
    """Try ``order``'s points (at most ``max_tries``) until one passes (and is ``enough``,
    when given): every try and the index of the chosen one, the first that is enough, else the
    first that passes (None: none of them passes)."""
    tries: list[T] = []
    first: int | None = None
    for point in order[:max_tries]:
        tries.append(try_one(point))
        if tries[-1].passed:
            first = len(tries) - 1 if first is None else first
            if enough is None or enough(tries[-1]):
                return tries, len(tries) - 1
    return tries, first


def energy_cost(point: CurvePoint, best: CurvePoint, shares: Sequence[float]) -> dict[str, Any]:
    """What moving the stack from the optimum ``best`` to ``point`` costs on the sweep's curve:
    the objective (W, %) and the energy per stride per speed (J, %) and time-weighted (J)."""
    d = {f"{v:g}": point.energy_per_stride_j[v] - e for v, e in best.energy_per_stride_j.items()}
    pct = {f"{v:g}": 100.0 * (point.energy_per_stride_j[v] / e - 1.0)
           for v, e in best.energy_per_stride_j.items()}  # fmt: skip
    return {
        "objective_w": point.objective_w - best.objective_w,
        "objective_pct": 100.0 * (point.objective_w / best.objective_w - 1.0),
        "energy_per_stride_j": d,
        "energy_per_stride_pct": pct,
        "time_weighted_energy_per_stride_j": sum(
            w * x for w, x in zip(shares, d.values(), strict=True)
        ),
    }


#: Where a try's spring came from (``StiffnessTry.source``).
SOURCES = ("full search", "screened shapes", "dedicated search", "torsion sizing")


def try_stiffness(
    s: SeaDesignSettings, point: CurvePoint, say: Callable[[str], None],
    shapes: tuple[dict[str, Any], ...] | None = None, planar: bool = True,
) -> StiffnessTry:  # fmt: skip
    """Steps 2-4 at one stack stiffness: loads, the spring (a new search, or with ``shapes``
    the screened shapes of an earlier one, verified; skipped when not ``planar``) and one
    torsion bar (when ``s.torsion``), each passing one in the loop with its built stack and
    judged again on that loop's loads; the lighter passing stack is returned, the other's
    outcome in ``alternatives``."""
    k, place = point.stiffness_nm_per_deg, s.placement
    loads, metrics, case = case_at(s, k)
    tries = []
    if planar or not s.torsion:
        say(
            f"stack {k:g} Nm/° ({place}): spring {case.target_k_nm_per_deg:.3g} Nm/° at "
            f"{case.worst_torque_nm:.1f} Nm, at most {case.max_thickness_mm:.3g} mm thick"
        )
        if shapes is None:
            choice, source = choose_spring(case, s.budget, say), SOURCES[0]
        else:
            choice, source = choose_from_shapes(case, shapes, s.budget, say), SOURCES[1]
        tries.append(close_loop(s, StiffnessTry(point, loads, metrics, case, choice,
                                                source=source), say))  # fmt: skip
    if s.torsion:
        tries.append(torsion_try(s, point, loads, metrics, case, say))
    kept = tries[0] if len(tries) == 1 else lighter_passing(*tries)
    kept.alternatives = [try_summary(t) for t in tries if t is not kept]
    kept.planar_shapes = next((t.choice.shapes for t in tries if t.source != SOURCES[3]), ())
    return kept


def torsion_try(
    s: SeaDesignSettings, point: CurvePoint, loads: list[LoadSpectrum],
    metrics: dict[str, dict[str, float]], case: LoadCase, say: Callable[[str], None],
) -> StiffnessTry:  # fmt: skip
    """One torsion bar for the whole stack at ``point`` (its loads: ``case``'s × the springs),
    sized by its FEA and closed in the loop when it passes. A bar sized to the allowed stress
    has no margin for the loop with the built bar, whose loads differ by the run's scatter
    (a few %): when it fails there, it is sized once more on the stricter of the two load
    measurements and the loop closed again."""
    bar = one_bar_case(case)
    tr = close_loop(s, _bar_try(point, metrics, bar, choose_torsion(bar), say), say)
    if tr.choice.passed and not tr.passed and tr.final_case is not None:
        say(f"stack {point.stiffness_nm_per_deg:g} Nm/°: torsion bar sized again on the "
            "stricter of both loops' loads")  # fmt: skip
        again = choose_torsion(bar, tr.final_case)
        tr = close_loop(s, _bar_try(point, metrics, bar, again, say), say)
    return tr


def _bar_try(
    point: CurvePoint, metrics: dict[str, dict[str, float]], bar: LoadCase,
    choice: SpringChoice, say: Callable[[str], None],
) -> StiffnessTry:  # fmt: skip
    row = choice.row
    say(f"stack {point.stiffness_nm_per_deg:g} Nm/°: torsion bar "
        + ("none passes" if row is None else
           f"{row['built_mass_g']:.1f} g, ⌀{row['outer_diameter_mm']:.1f} x "
           f"{row['plate_mm']:.1f} mm"))  # fmt: skip
    return StiffnessTry(point, list(bar.spectra), metrics, bar, choice, source=SOURCES[3])


def try_summary(tr: StiffnessTry) -> dict[str, Any]:
    """A try's spring in a line: family, source, springs, stack mass (g), passed, fails."""
    m = stack_mass_g(tr)
    fam = _family(tr) or (TORSION if tr.source == SOURCES[3] else "planar")
    return {"family": fam, "source": tr.source, "springs": tr.springs,
            "stack_mass_g": m if math.isfinite(m) else None, "passed": tr.passed,
            "fails": [] if tr.passed else _fails(tr)}  # fmt: skip


def close_loop(s: SeaDesignSettings, tr: StiffnessTry, say: Callable[[str], None]) -> StiffnessTry:
    """Step 4 for a try whose spring passed: the loop with its built stack and the spring
    judged again on that loop's loads (``tr`` filled in and returned)."""
    n, place = tr.springs, s.placement
    fac = stiffness_factor(place, default_prosthesis("sea"))
    k, case = tr.stiffness_nm_per_deg, tr.case
    fin, row = tr.choice.final, tr.choice.row
    if not tr.choice.passed or fin is None or row is None:
        fails = "; ".join(fin.failures()) if fin else "no verified design inside the envelope"
        say(f"stack {k:g} Nm/°: no spring meets every criterion ({fails})")
        return tr
    tr.built_k_nm_per_deg = n * fin.stiffness_nm_per_deg / fac
    say(f"back into the loop with the built stack: {tr.built_k_nm_per_deg:.2f} Nm/°")
    tr.final_loads, tr.field_test = _spectra(s, tr.built_k_nm_per_deg, n, place)
    tr.final_case = load_case(s, tr.final_loads, tr.field_test, case.target_k_nm_per_deg, n, place)
    tr.rejudged = judge(tr.final_case, fin.stiffness_nm_per_deg, fin.mpa_per_nm,
                        row["outer_diameter_mm"], row["plate_mm"], fin.basis)  # fmt: skip
    if not tr.rejudged.meets_all:
        say(f"stack {k:g} Nm/°: in the built loop it fails {'; '.join(tr.rejudged.failures())}")
    return tr


def dedicated_try(
    s: SeaDesignSettings, tr: StiffnessTry, shapes: tuple[dict[str, Any], ...],
    say: Callable[[str], None],
) -> StiffnessTry:  # fmt: skip
    """The try ``tr``'s stiffness again, its spring from a search of its own load case
    (:func:`~.spring_choice.choose_dedicated`, started from ``shapes``' best there), then the
    loop with that spring's built stack (the loads of ``tr`` are reused: same seed, same k)."""
    say(f"stack {tr.stiffness_nm_per_deg:g} Nm/°: a dedicated spring search at its own loads")
    choice = choose_dedicated(tr.case, shapes, s.budget, say)
    new = StiffnessTry(tr.point, tr.loads, tr.metrics, tr.case, choice, source=SOURCES[2])
    return close_loop(s, new, say)


def spring_mass_g(tr: StiffnessTry) -> float:
    """The built mass (g) of a try's spring (inf when it has none)."""
    return math.inf if tr.choice.row is None else float(tr.choice.row["built_mass_g"])


def stack_mass_g(tr: StiffnessTry) -> float:
    """The built mass (g) of a try's whole stack (inf when it has no spring)."""
    return tr.springs * spring_mass_g(tr)


def lighter_passing(a: StiffnessTry, b: StiffnessTry) -> StiffnessTry:
    """Of two tries, the one to build: the lighter stack of those that pass (``a`` on a tie,
    or when neither passes)."""
    if not b.passed:
        return a
    if not a.passed:
        return b
    return b if stack_mass_g(b) < stack_mass_g(a) else a


def lightest_at(
    s: SeaDesignSettings, point: CurvePoint, shapes: tuple[dict[str, Any], ...],
    say: Callable[[str], None],
) -> tuple[StiffnessTry, StiffnessTry | None]:  # fmt: skip
    """At ``point``: the screened shapes verified (:func:`try_stiffness`) and, when the budget
    allows it, the dedicated search at the same loads (None when skipped)."""
    screened = try_stiffness(s, point, say, shapes)
    if not s.budget.dedicated:
        return screened, None
    return screened, dedicated_try(s, screened, shapes, say)


def screen_point(
    s: SeaDesignSettings, k: float, shapes: tuple[dict[str, Any], ...]
) -> tuple[Screen, LoadCase]:
    """The screen of ``shapes`` at stack stiffness ``k`` (Nm/°) on its own measured loads."""
    case = case_at(s, k)[2]
    return screen_case(case, shapes, search_targets(case), k)[0], case


def screen_sweep(
    s: SeaDesignSettings, curve: list[CurvePoint], shapes: tuple[dict[str, Any], ...],
    say: Callable[[str], None],
) -> tuple[dict[float, Screen], list[float], dict[float, dict[str, Any]]]:  # fmt: skip
    """Screen every point of the sweep (those meeting the walking targets when any does),
    then refine between neighbours whose verdict flips; refined points join ``curve``. With
    ``s.torsion`` a torsion bar is sized (FEA) at every screened point too, and a point is
    feasible when a planar shape or the bar passes there."""
    shares = time_shares(s.speeds_mps, s.time_share)
    _, ok = best_point(curve)
    screens: dict[float, Screen] = {}
    torsion: dict[float, dict[str, Any]] = {}

    def feasible(k: float) -> bool:
        if k not in screens:
            screens[k], case = screen_point(s, k, shapes)
            if s.torsion:
                torsion[k] = size_for(one_bar_case(case)).to_json()
        if all(c.stiffness_nm_per_deg != k for c in curve):
            curve.append(curve_point(s.base(), k, s.speeds_mps, shares, s.targets))
        pt = next(c for c in curve if c.stiffness_nm_per_deg == k)
        bar = k in torsion and torsion[k]["best"] is not None
        return (screens[k].feasible or bar) and (pt.meets_tracking or not ok)

    pool = [c.stiffness_nm_per_deg for c in curve if c.meets_tracking or not ok]
    for k in pool:
        feasible(k)
    refined = refine_boundary(pool, feasible, s.refine_steps)
    curve.sort(key=lambda c: c.stiffness_nm_per_deg)
    n_ok = sum(1 for x in screens.values() if x.feasible)
    n_bar = sum(1 for x in torsion.values() if x["best"] is not None)
    say(
        f"screen: {len(shapes)} solved shapes at {len(screens)} stiffnesses "
        f"({len(refined)} refined): a shape passes at {n_ok}, a torsion bar at {n_bar}"
    )
    return screens, refined, torsion


def levers(s: SeaDesignSettings, k: float, shapes: tuple[dict[str, Any], ...]) -> dict[str, Any]:
    """The screen at stack stiffness ``k`` with other spring counts and the other placement:
    what the two levers would change (the flow keeps the user's)."""
    out: dict[str, Any] = {"at_stack_nm_per_deg": k, "springs": {}, "placement": {}}
    for n in LEVER_SPRINGS:
        if s.envelope.min_plate_mm * n <= s.envelope.max_stack_axial_mm:
            out["springs"][str(n)] = screen_point(replace(s, springs=n), k, shapes)[0].to_json()
    for place in PLACEMENTS:
        out["placement"][place] = screen_point(replace(s, placement=place), k, shapes)[0].to_json()
    return out


def design_bounds(
    s: SeaDesignSettings, first: StiffnessTry, chosen: StiffnessTry | None
) -> dict[str, Any]:
    """The material's bound and the envelope that would pass, at the energy optimum (and the
    bound at the chosen stiffness), from the first search's shapes."""
    shapes = first.planar_shapes
    k0 = first.stiffness_nm_per_deg
    out: dict[str, Any] = {"energy_bound_at_optimum": energy_bound(first.case, k0),
           "envelope_needed_at_optimum": envelope_needed(
               first.case, shapes, search_targets(first.case), k0)}  # fmt: skip
    if chosen is not None:
        case = chosen.final_case or chosen.case
        out["energy_bound_at_chosen"] = energy_bound(case, chosen.stiffness_nm_per_deg)
    rep = chosen or first
    out["levers"] = levers(s, rep.stiffness_nm_per_deg, shapes) if shapes else None
    return out


def fea_levers(
    d: SeaDesign, shapes: tuple[dict[str, Any], ...], say: Callable[[str], None]
) -> dict[str, Any]:
    """The levers with the FEA and the loop, beside the chosen stack: the other placement at
    the chosen stiffness, and the stiffness whose screen has the lightest passing stack (when
    another), each the lighter passing of its screened shapes and a dedicated search."""
    s, ch = d.settings, d.chosen_try
    if ch is None:
        raise SeaDesignError("levers: need a chosen stack to compare with")
    out: dict[str, Any] = {}
    for place in PLACEMENTS:
        if place != s.placement:
            say(f"lever: placement {place} at {ch.stiffness_nm_per_deg:g} Nm/°")
            sp = replace(s, placement=place)
            out[f"placement_{place}"] = lever_json(d, sp, *lightest_at(sp, ch.point, shapes, say))
    k = lightest_screened_k(d.screens)
    if k is not None and k != ch.stiffness_nm_per_deg:
        say(f"lever: the screen's lightest passing stack, at {k:g} Nm/°")
        pt = next(c for c in d.curve if c.stiffness_nm_per_deg == k)
        out["lightest_screened_stiffness"] = lever_json(d, s, *lightest_at(s, pt, shapes, say))
    return out


def lightest_screened_k(screens: dict[float, Screen]) -> float | None:
    """The stack stiffness (Nm/°) whose screen has the lightest passing stack (None: none)."""
    ok = [(x.springs * x.lightest["mass_g"], k) for k, x in screens.items() if x.lightest]
    return min(ok)[1] if ok else None


def walking_tracking(
    s: SeaDesignSettings, field_test: dict[str, dict[str, float]] | None
) -> dict[str, Any] | None:
    """The walking speeds' delay (% cycle) and angle RMS (°) in a loop, and whether they meet
    the targets (None: no loop ran)."""
    if field_test is None:
        return None
    walk = {f"{v:g}": field_test[f"{v:g}"] for v in s.speeds_mps if v <= s.targets.walking_max_mps}
    return {
        "per_speed": {v: {"delay_pct_cycle": m["delay_pct_cycle"],
                          "angle_rms_error_deg": m["angle_rms_error_deg"]}
                      for v, m in walk.items()},
        "meets_targets": all(s.targets.met(m) for m in walk.values()),
    }  # fmt: skip


def lever_json(
    d: SeaDesign, s: SeaDesignSettings, screened: StiffnessTry, ded: StiffnessTry | None
) -> dict[str, Any]:
    """One lever's FEA-verified stack: the kept spring (the lighter passing of the screened
    and the dedicated one), its mass against the aim, its cost on the curve and the walking
    tracking in its loop, and both candidates' masses."""
    best = optimum_point(d)
    kept = screened if ded is None else lighter_passing(screened, ded)
    sp = _spring_json(kept, kept.springs, s.envelope) if kept.passed else None
    stack = None if sp is None else kept.springs * sp["mass_g"]
    aim = 2.0 * d.seed["springs"] * d.seed["spring"]["mass_g"]
    return {
        "placement": s.placement, "springs": kept.springs,
        "stack_nm_per_deg": kept.stiffness_nm_per_deg,
        "built_stack_nm_per_deg": kept.built_k_nm_per_deg,
        "passed": kept.passed, "source": kept.source, "stack_mass_g": stack,
        "meets_aim": None if stack is None else bool(stack <= aim),
        "spring": sp,
        "energy_cost": energy_cost(kept.point, best, time_shares(s.speeds_mps, s.time_share)),
        "walking_tracking": walking_tracking(s, kept.field_test),
        "screened": {"spring_mass_g": _mass_or_none(screened), "passed": screened.passed,
                     "fails": [] if screened.passed else _fails(screened)},
        "dedicated": None if ded is None else {
            "spring_mass_g": _mass_or_none(ded), "passed": ded.passed,
            "fails": [] if ded.passed else _fails(ded)},
    }  # fmt: skip


def _mass_or_none(tr: StiffnessTry) -> float | None:
    m = spring_mass_g(tr)
    return m if math.isfinite(m) else None


def _fails(tr: StiffnessTry) -> list[str]:
    v = tr.rejudged or tr.choice.final
    return v.failures() if v is not None else ["no verified design inside the envelope"]


def run_sea_design(
    s: SeaDesignSettings | None = None, progress: Callable[[str], None] | None = None
) -> SeaDesign:
    """The whole flow (see the module docstring)."""
    s = s or SeaDesignSettings()
    say = progress or (lambda _m: None)
    t0 = time.perf_counter()
    shares = time_shares(s.speeds_mps, s.time_share)
    say(f"stiffness curve: {len(s.grid_nm_per_deg)} stiffnesses x {len(s.speeds_mps)} speeds")
    curve = stiffness_curve(s.base(), s.speeds_mps, shares, s.grid_nm_per_deg, s.targets)
    best, tracking_ok = best_point(curve)
    say("the seed's stack on its own loads")
    seed = seed_choice(s)
    aim = 2.0 * seed["springs"] * seed["spring"]["mass_g"]

    def enough(tr: StiffnessTry) -> bool:
        return not s.mass_aim or stack_mass_g(tr) <= aim

    first = try_stiffness(s, best, say)
    tries, chosen = [first], (0 if first.passed else None)
    screens: dict[float, Screen] = {}
    torsion: dict[float, dict[str, Any]] = {}
    refined: list[float] = []
    shapes = first.planar_shapes
    go_on = chosen is None or not enough(first)
    if go_on and shapes and (s.max_tries is None or s.max_tries > 1):
        screens, refined, torsion = screen_sweep(s, curve, shapes, say)

        def feasible(k: float) -> bool:
            return screens[k].feasible or (k in torsion and torsion[k]["best"] is not None)

        order = [c for c in stiffness_order(curve)
                 if c is not best and c.stiffness_nm_per_deg in screens
                 and feasible(c.stiffness_nm_per_deg)]  # fmt: skip
        more, idx = search_stiffness(
            order,
            lambda pt: try_stiffness(
                s, pt, say, shapes, planar=screens[pt.stiffness_nm_per_deg].feasible
            ),
            None if s.max_tries is None else s.max_tries - 1,
            enough,
        )
        for tr in more:
            tr.screen = screens[tr.stiffness_nm_per_deg]
        tries += more
        if idx is not None and (chosen is None or (enough(more[idx]) and not enough(first))):
            chosen = idx + 1
    if chosen is not None and tries[chosen].source == SOURCES[1] and s.budget.dedicated:
        tries.append(dedicated_try(s, tries[chosen], shapes, say))
        if lighter_passing(tries[chosen], tries[-1]) is tries[-1]:
            chosen = len(tries) - 1
    ch = None if chosen is None else tries[chosen]
    if ch is not None:
        say(f"chosen: {ch.source}, {spring_mass_g(ch):.1f} g per spring")
    if ch is None or ch.field_test is None or ch.final_loads is None:
        say(f"NO spring meets every criterion at any of the {len(tries)} stiffnesses tried")
        field_test, final_loads = tries[0].metrics, tries[0].loads
    else:
        field_test, final_loads = ch.field_test, ch.final_loads
    d = SeaDesign(s, curve, best.stiffness_nm_per_deg, tracking_ok, tries, chosen, field_test,
                  final_loads, seed, {}, 0.0, screens, refined, torsion)  # fmt: skip
    if s.levers_fea and ch is not None:
        d.levers_fea = fea_levers(d, shapes, say)
    d.mass = mass_report(d)
    d.bounds = design_bounds(s, first, ch)
    d.seconds = time.perf_counter() - t0
    return d


def _spring_json(tr: StiffnessTry, springs: int, e: SpringEnvelope) -> dict[str, Any] | None:
    """The issue's ``spring`` keys of a try's spring (the built-loop verdict when it ran)."""
    row, fin = tr.choice.row, tr.rejudged or tr.choice.final
    if row is None or fin is None:
        return None
    f = fin.to_json()
    return {
        "stiffness_nm_per_deg": f["stiffness_nm_per_deg"], "mass_g": row["built_mass_g"],
        "outer_diameter_mm": row["outer_diameter_mm"], "thickness_mm": row["plate_mm"],
        "safety_factor_at_peak": f["safety_factor_at_peak"],
        "goodman_factor": f["goodman_factor"], "miner_damage_1e7": f["miner_damage_1e7"],
        "life_strides": life_strides(f["miner_damage_1e7"]),
        "family": row["family"], "params": row["params"], "basis": f["basis"],
        "plates": row["plates"] if row["family"] == TORSION
        else plates_per_spring(row["plate_mm"], e.max_plate_mm),
        "stack_axial_mm": springs * row["plate_mm"], "verdict": f,
        "plane_stress": tr.choice.plane.to_json() if tr.choice.plane else None,
    }  # fmt: skip


def life_strides(miner_damage_1e7: float | None) -> float | None:
    """Strides to Miner's damage 1 (linear in strides): 10⁷ / the damage at 10⁷ (None: inf)."""
    if miner_damage_1e7 is None or not math.isfinite(miner_damage_1e7):
        return None
    return math.inf if miner_damage_1e7 <= 0 else LIFE_STRIDES / miner_damage_1e7


def _try_json(tr: StiffnessTry, best: CurvePoint, s: SeaDesignSettings) -> dict[str, Any]:
    """One try of the stiffness search: its cost on the curve and every criterion's value."""
    v = tr.rejudged or tr.choice.final
    shares = time_shares(s.speeds_mps, s.time_share)
    return {
        "stack_stiffness_nm_per_deg": tr.stiffness_nm_per_deg,
        "source": tr.source,
        "objective_w": tr.point.objective_w,
        "meets_tracking": tr.point.meets_tracking,
        "energy_cost": energy_cost(tr.point, best, shares),
        "spring_target_nm_per_deg": tr.case.target_k_nm_per_deg,
        "worst_torque_per_spring_nm": tr.case.worst_torque_nm,
        "max_spring_thickness_mm": tr.case.max_thickness_mm,
        "peak_torque_per_spring_nm": {
            f"{x.speed_mps:g}": x.peak_torque_per_spring_nm for x in tr.loads
        },
        "candidates_verified": tr.choice.candidates,
        "meeting_plane_stress": tr.choice.meeting_plane,
        "stiffness_windows": {k: f.get("stiffness_window") for k, f in tr.choice.searches.items()},
        "springs": tr.springs,
        "spring": _spring_json(tr, tr.springs, s.envelope),
        "alternatives": tr.alternatives,
        "basis": None if v is None else v.basis,
        "criteria": None
        if v is None
        else {
            "stiffness_nm_per_deg": v.stiffness_nm_per_deg,
            "safety_factor_at_peak": v.safety_factor_at_peak,
            "goodman_factor": v.goodman_factor,
            "miner_damage_1e7": v.miner_damage_1e7,
            "outer_diameter_mm": v.outer_diameter_mm,
            "thickness_mm": v.thickness_mm,
            **{
                k: getattr(v, k)
                for k in (
                    "meets_stiffness",
                    "meets_safety",
                    "meets_goodman",
                    "meets_miner",
                    "meets_envelope",
                )
            },
        },
        "built_stack_nm_per_deg": tr.built_k_nm_per_deg,
        "screen": None if tr.screen is None else tr.screen.to_json(),
        "judged_in_built_loop": tr.rejudged is not None,
        "passed": tr.passed,
        "fails": v.failures() if v is not None else ["no verified design inside the envelope"],
    }


def stiffness_search_json(d: SeaDesign) -> dict[str, Any]:
    """``design.json``'s ``stiffness_search``: the rule, the optimum, the chosen stiffness, what
    the move cost and every try."""
    s = d.settings
    best = optimum_point(d)
    ch = d.chosen_try
    tried = [t.stiffness_nm_per_deg for t in d.tries if t.source != SOURCES[2]]
    if ch is None:
        n_ok = sum(1 for x in d.screens.values() if x.feasible)
        msg = (f"NO spring meets every criterion at any stack stiffness tried ({len(tried)} with "
               f"the FEA: {', '.join(f'{k:g}' for k in tried)} Nm/°; {len(d.screens)} screened, "
               f"{n_ok} with a passing shape); no spring is chosen")  # fmt: skip
    else:
        first = next(t for t in d.tries if t.passed)
        aim = d.mass.get("aim_stack_mass_g") if d.mass else None
        skipped = [] if first is ch or aim is None else [
            f"; the first passing stack, at {first.stiffness_nm_per_deg:g} Nm/° "
            f"({stack_mass_g(first):.1f} g), is over the mass aim ({aim:.1f} g)"]  # fmt: skip
        msg = (
            f"chosen: {ch.stiffness_nm_per_deg:g} Nm/° ({ch.springs} × {_family(ch)}, "
            f"{stack_mass_g(ch):.1f} g, try {d.tries.index(ch) + 1}){''.join(skipped)}; "
            f"the energy optimum is {best.stiffness_nm_per_deg:g} Nm/°; the spring built: "
            f"{ch.source}"
        )
    return {
        "rule": STIFFNESS_RULE,
        "energy_optimal_nm_per_deg": best.stiffness_nm_per_deg,
        "chosen_nm_per_deg": None if ch is None else ch.stiffness_nm_per_deg,
        "built_stack_nm_per_deg": None if ch is None else ch.built_k_nm_per_deg,
        "passed": ch is not None,
        "message": msg,
        "energy_cost": None if ch is None else energy_cost(
            ch.point, best, time_shares(s.speeds_mps, s.time_share)),
        "sweep_range_nm_per_deg": [min(s.grid_nm_per_deg), max(s.grid_nm_per_deg)],
        "refined_nm_per_deg": d.refined_nm_per_deg,
        "screen": [{"stack_nm_per_deg": k, **x.to_json()} for k, x in sorted(d.screens.items())],
        "max_tries": s.max_tries,
        "tries": [_try_json(t, best, s) for t in d.tries],
    }  # fmt: skip


def design_json(d: SeaDesign) -> dict[str, Any]:
    """``design.json``: the issue's keys, then how they were found. With no passing spring,
    ``stack_stiffness_nm_per_deg`` and ``spring`` are null, ``no_spring_passes`` says so and
    ``closest_spring`` (inside the envelope, or null) shows what the best one fails."""
    s = d.settings
    best = optimum_point(d)
    ch = d.chosen_try
    tr = d.reported_try
    search = stiffness_search_json(d)
    return {
        "stack_stiffness_nm_per_deg": None if ch is None else ch.built_k_nm_per_deg,
        "springs": s.springs if ch is None else ch.springs,
        "placement": s.placement,
        "spring": None if ch is None else _spring_json(ch, ch.springs, s.envelope),
        "load": {f"{x.speed_mps:g}": x.to_json() for x in d.final_loads},
        "field_test": d.field_test,
        "field_test_stack_nm_per_deg": (
            d.optimum_k_nm_per_deg if ch is None else ch.built_k_nm_per_deg),
        "field_test_basis": ("the energy-optimal stack stiffness (no spring passes: an ideal "
                             "spring, not one to build)" if ch is None
                             else "the built stack's 3-D stiffness"),
        "no_spring_passes": None if ch is not None else search["message"],
        "closest_spring": None if ch is not None else _closest(d),
        "seed": d.seed,
        "envelope": asdict(s.envelope),
        "stiffness_search": search,
        "stiffness": {
            "objective": "sum over speeds of time share x energy per stride / stride time (W)",
            "time_shares": dict(zip([f"{v:g}" for v in s.speeds_mps],
                                    time_shares(s.speeds_mps, s.time_share), strict=True)),
            "energy_optimal_nm_per_deg": d.optimum_k_nm_per_deg,
            "chosen_nm_per_deg": None if ch is None else ch.stiffness_nm_per_deg,
            "meets_tracking": d.meets_tracking,
            "targets": asdict(s.targets), "curve": [asdict(c) for c in d.curve],
            "seed": seed_standing(d.curve, SEED_SPRINGS * SEED_SPRING_NM_PER_DEG),
            "best_objective_w": best.objective_w,
        },
        "load_at_chosen_stiffness": {f"{x.speed_mps:g}": x.to_json() for x in tr.loads},
        "mass": d.mass,
        **d.bounds,
        "sn_curve": {**asdict(MARAGING_300_SN), "exponent": MARAGING_300_SN.exponent,
                     "coefficient_mpa": MARAGING_300_SN.coefficient_mpa},
        "search": {"candidates_verified": tr.choice.candidates,
                   "meeting_plane_stress": tr.choice.meeting_plane,
                   "families": tr.choice.searches, "solid": tr.choice.solid_solve},
        "settings": {**asdict(s), "budget": asdict(s.budget)},
        "seconds": d.seconds,
    }  # fmt: skip


def _closest(d: SeaDesign) -> dict[str, Any] | None:
    """The try whose best spring inside the envelope comes closest to passing (not chosen)."""
    cands = [(t, v) for t in d.tries if t.choice.row is not None
             for v in [t.rejudged or t.choice.final] if v is not None]  # fmt: skip
    if not cands:
        return None
    tr = max(cands, key=lambda x: margin(x[1]))[0]
    out = _spring_json(tr, tr.springs, d.settings.envelope)
    return None if out is None else {"at_stack_nm_per_deg": tr.stiffness_nm_per_deg, **out,
                                     "chosen": False}  # fmt: skip

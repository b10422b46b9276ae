"""The design study: the seed's single-factor sweeps, statistics and Taguchi L16 array, then a
seeded search of both spring families for the design to build (:func:`choose_design`: the
lightest that meets the stiffness, safety-factor, fatigue and envelope criteria), its stack and
its fatigue verdict. Designs are evaluated with ``parallel_map`` (process or Ray); the result
is a :class:`StudyResult` (``study.json`` through :meth:`StudyResult.to_json`)."""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import asdict, dataclass, field, replace
from typing import Any

import numpy as np
from scipy import stats

from anklegait.parallel import parallel_map
from anklegait.spring.criteria import TORQUE_PER, fatigue_check, fatigue_factor, stack_count
from anklegait.spring.families import HAIRPIN, KNOWN_SPIRAL_START, SPIRAL, Bounds
from anklegait.spring.material import MARAGING_300, Material
from anklegait.spring.params import (
    CONTROL,
    SEED_MAX_VON_MISES_MPA,
    SEED_STIFFNESS_NM_PER_DEG,
    SEED_TABLE3,
    InvalidSpringError,
    SpringParams,
)
from anklegait.spring.scaling import Row, plate_mass_g, plates_per_spring
from anklegait.spring.search import (
    FeasibilityResult,
    SearchCriteria,
    evaluate_at_target,
    run_feasibility,
)
from anklegait.spring.settings import FeasibilitySettings, FeasibilityTargets, SearchBudget
from anklegait.spring.solve import (
    DEFAULT_MESH_MM,
    DEFAULT_TORQUE_NM,
    design_from_dict,
    evaluate_job,
)

FACTORS = ("r_outer_mm", "t_inner_mm", "l_mm", "d_mm")
FACTOR_LABELS = {"r_outer_mm": "R_outer", "t_inner_mm": "T_inner", "l_mm": "L", "d_mm": "d"}
#: Single-factor levels (mm) around the control design (4, 1, 9, 1.5). R_outer stops at 4.5
#: because at 4.75 the roots would be shorter than two fillets in the 11.5 mm window.
SINGLE_FACTOR_LEVELS: dict[str, tuple[float, ...]] = {
    "r_outer_mm": (3.25, 3.5, 3.75, 4.0, 4.25, 4.5),
    "t_inner_mm": (0.6, 0.8, 1.0, 1.2, 1.4),
    "l_mm": (7.0, 8.0, 9.0, 10.0, 11.0),
    "d_mm": (1.0, 1.25, 1.5, 1.75, 2.0),
}
#: Four levels per factor for the L16 orthogonal array.
OA_LEVELS: dict[str, tuple[float, ...]] = {
    "r_outer_mm": (3.25, 3.5, 3.75, 4.0),
    "t_inner_mm": (0.8, 1.0, 1.2, 1.4),
    "l_mm": (8.0, 9.0, 10.0, 11.0),
    "d_mm": (1.25, 1.5, 1.75, 2.0),
}
TARGET_STIFFNESS_NM_PER_DEG = SEED_STIFFNESS_NM_PER_DEG
#: The full study's 3-D check: in-plane mesh (mm) and tetrahedral layers per half plate.
SOLID_MESH_MM = 1.0
SOLID_LAYERS = 2
#: Relative stiffness window around the target for the orthogonal-array choice.
TARGET_TOLERANCE = 0.03

# GF(4) = {0, 1, 2=x, 3=x+1} with x² = x + 1: addition is XOR; multiplication table below.
_GF4_MUL = np.array([[0, 0, 0, 0], [0, 1, 2, 3], [0, 2, 3, 1], [0, 3, 1, 2]])


def taguchi_l16() -> np.ndarray:
    """The L16(4⁵) orthogonal array (levels 0..3): columns a, b, a+b, a+2b, a+3b over GF(4)."""
    rows = []
    for a, b in itertools.product(range(4), range(4)):
        rows.append([a, b] + [a ^ int(_GF4_MUL[c, b]) for c in (1, 2, 3)])
    return np.array(rows, dtype=int)


@dataclass
class StudySettings:
    """How designs are evaluated."""

    base: SpringParams = CONTROL
    mesh_mm: float = DEFAULT_MESH_MM
    torque_nm: float = DEFAULT_TORQUE_NM
    backend: str = "process"
    workers: int | None = None
    ray_address: str | None = None
    single_levels: dict[str, tuple[float, ...]] = field(
        default_factory=lambda: dict(SINGLE_FACTOR_LEVELS)
    )
    oa_levels: dict[str, tuple[float, ...]] = field(default_factory=lambda: dict(OA_LEVELS))
    #: 3-D check of the chosen design (solid P2 tetrahedra on a ``solid_mesh_mm`` triangulation,
    #: ``solid_layers`` layers per half plate; docs/spring.md has its mesh convergence).
    solid_check: bool = True
    solid_mesh_mm: float = SOLID_MESH_MM
    solid_layers: int = SOLID_LAYERS
    #: "spring": every spring meets the criteria at ``torque_nm``; "stack": the SEA's
    #: ``torque_nm`` is shared by ``stack_springs`` springs turning together, so each spring
    #: is designed for ``torque_nm / stack_springs`` (the seed's L16 part stays at
    #: ``torque_nm``), and the spiral search gets :data:`STACK_SPIRAL_BOUNDS`.
    torque_per: str = "spring"
    stack_springs: int = 3
    #: One seeded search per entry (its ``family``); the chosen design is the lightest of all.
    searches: tuple[FeasibilitySettings, ...] = field(
        default_factory=lambda: (
            FeasibilitySettings(family=HAIRPIN),
            FeasibilitySettings(
                family=SPIRAL, budget=SearchBudget(start_units=(KNOWN_SPIRAL_START,))
            ),
        )
    )

    def __post_init__(self) -> None:
        if self.torque_per not in TORQUE_PER:
            raise InvalidSpringError(
                f"StudySettings.torque_per: must be one of {TORQUE_PER}, got {self.torque_per!r}"
            )
        if self.stack_springs < 1:
            raise InvalidSpringError(
                f"StudySettings.stack_springs: must be >= 1, got {self.stack_springs}"
            )

    @property
    def sharing_springs(self) -> int:
        """How many springs share ``torque_nm`` (1 on the per-spring reading)."""
        return self.stack_springs if self.torque_per == "stack" else 1

    @property
    def spring_torque_nm(self) -> float:
        """The torque (Nm) one spring is designed for."""
        return self.torque_nm / self.sharing_springs

    @property
    def targets(self) -> FeasibilityTargets:
        """The criteria the chosen design is confirmed against (the first search's)."""
        return self.searches[0].targets


@dataclass(frozen=True)
class StudyCriteria(SearchCriteria):
    """The first search's criteria, with how the SEA torque (Nm) is shared by the stack."""

    sea_torque_nm: float
    stack_springs: int


@dataclass(frozen=True)
class StudyFatigue:
    """10⁷-cycle fatigue checks (``criteria.fatigue_check`` dicts): the chosen design and the
    L16 choice (with their yield and infinite-life torques, Nm), the seed's reported design."""

    chosen: dict[str, Any] | None
    l16_choice: dict[str, Any]
    seed_table3_reported: dict[str, Any]


@dataclass(frozen=True)
class SeedComparison:
    """The seed's Table 3: its reported stiffness (Nm/°) and stress (MPa), and our model's."""

    reported: dict[str, float]
    our_model: Row


#: What the study's orthogonal-array runs are.
ARRAY_NAME = "L16(4^5), first four columns"


@dataclass(frozen=True)
class StudyResult:
    """A finished study. Rows (single factor, statistics, array runs, designs, ``chosen``,
    ``l16_choice``) are dicts of metrics; ``searches`` are the full search results, of which
    ``study.json`` keeps a summary (``search``)."""

    settings: StudySettings
    searches: list[FeasibilityResult]
    criteria: StudyCriteria | None
    single_factor: list[Row]
    statistics: list[Row]
    orthogonal_array: list[Row]
    chosen: Row | None
    l16_choice: Row
    stack: dict[str, Any]
    fatigue: StudyFatigue
    seed_table3: SeedComparison
    solid_check: dict[str, Any] | None
    designs: list[Row]
    seconds: float
    #: Wall time (s) of the demo's whole spring section, when the demo ran the study.
    demo_seconds: float | None = None

    def to_json(self) -> dict[str, Any]:
        """The JSON object of ``study.json``."""
        out = {
            "settings": _settings_json(self.settings, self.searches),
            "criteria": asdict(self.criteria) if self.criteria is not None else {},
            "single_factor": self.single_factor,
            "statistics": self.statistics,
            "orthogonal_array": {"array": ARRAY_NAME, "runs": self.orthogonal_array},
            "chosen": self.chosen,
            "l16_choice": self.l16_choice,
            "stack": self.stack,
            "fatigue": asdict(self.fatigue),
            "seed_table3": asdict(self.seed_table3),
            "search": [search_summary(r) for r in self.searches],
            "solid_check": self.solid_check,
            "designs": self.designs,
            "seconds": self.seconds,
        }
        if self.demo_seconds is not None:
            out["demo_seconds"] = self.demo_seconds
        return out


def _settings_json(s: StudySettings, searches: Sequence[FeasibilityResult]) -> dict[str, Any]:
    """The study's settings as ``study.json`` records them (with each search's as run)."""
    return {
        "mesh_mm": s.mesh_mm,
        "torque_nm": s.torque_nm,
        "torque_per": s.torque_per,
        "spring_torque_nm": s.spring_torque_nm,
        "backend": s.backend,
        "base": s.base.to_dict(),
        "single_factor_levels": s.single_levels,
        "oa_levels": s.oa_levels,
        "searches": [r.settings.to_json() for r in searches],
    }


def _evaluate_all(designs: Sequence[SpringParams], s: StudySettings) -> list[Row]:
    """Evaluate distinct designs once each (in parallel), returning rows in input order."""
    unique: dict[tuple[Any, ...], SpringParams] = {}
    for p in designs:
        unique.setdefault(tuple(p.to_dict().values()), p.validate())
    jobs = [
        {"params": p.to_dict(), "mesh_mm": s.mesh_mm, "torque_nm": s.torque_nm}
        for p in unique.values()
    ]
    rows = parallel_map(
        evaluate_job, jobs, backend=s.backend, workers=s.workers, ray_address=s.ray_address
    )
    failed = [r for r in rows if "failed" in r]
    if failed:
        raise RuntimeError(f"study evaluation failed: {failed[0]['failed']}")
    by_key = {tuple(r["params"].values()): r for r in rows}
    return [by_key[tuple(p.to_dict().values())] for p in designs]


def single_factor_designs(s: StudySettings) -> list[tuple[str, float, SpringParams]]:
    """(factor, level, design) for every single-factor run."""
    return [
        (f, lv, s.base.with_(**{f: lv})) for f, levels in s.single_levels.items() for lv in levels
    ]


def factor_statistics(rows: Sequence[Row]) -> list[Row]:
    """Per factor: Shapiro–Wilk on each response, Pearson r for stiffness, Spearman ρ for stress."""
    out = []
    for f in FACTORS:
        sel = [r for r in rows if r["factor"] == f]
        x = np.array([r["level"] for r in sel])
        k = np.array([r["stiffness_nm_per_deg"] for r in sel])
        s = np.array([r["max_von_mises_mpa"] for r in sel])
        pear = stats.pearsonr(x, k)
        spear = stats.spearmanr(x, s)
        out.append(
            {
                "factor": FACTOR_LABELS[f],
                "n": len(sel),
                "shapiro_stiffness_p": float(stats.shapiro(k).pvalue),
                "shapiro_stress_p": float(stats.shapiro(s).pvalue),
                "pearson_r_stiffness": float(pear.statistic),
                "pearson_p_stiffness": float(pear.pvalue),
                "spearman_rho_stress": float(spear.statistic),
                "spearman_p_stress": float(spear.pvalue),
            }
        )
    return out


def _main_effects(codes: np.ndarray, y: np.ndarray) -> tuple[float, np.ndarray]:
    """Grand mean and per-(factor, level) deviations of an additive model on an OA."""
    mean = float(y.mean())
    eff = np.array([[y[codes[:, j] == lv].mean() - mean for lv in range(4)] for j in range(4)])
    return mean, eff


def choose_from_array(
    codes: np.ndarray,
    stiffness: np.ndarray,
    stress: np.ndarray,
    target: float = TARGET_STIFFNESS_NM_PER_DEG,
    tolerance: float = TARGET_TOLERANCE,
) -> dict[str, Any]:
    """Additive (Taguchi main-effect) models of stiffness and log stress; the level set whose
    predicted stiffness is within ``tolerance`` of ``target`` with the lowest predicted stress
    (or, if none is, the one nearest the target)."""
    k0, k_eff = _main_effects(codes, stiffness)
    s0, s_eff = _main_effects(codes, np.log(stress))
    best: tuple[float, ...] | None = None
    best_combo: tuple[int, ...] = (0, 0, 0, 0)
    for combo in itertools.product(range(4), repeat=4):
        k = k0 + sum(k_eff[j, c] for j, c in enumerate(combo))
        s = s0 + sum(s_eff[j, c] for j, c in enumerate(combo))
        miss = abs(k / target - 1.0)
        key = (0.0, s) if miss <= tolerance else (1.0, miss)
        if best is None or key < best:
            best, best_combo = key, combo
    k_pred = k0 + sum(k_eff[j, c] for j, c in enumerate(best_combo))
    s_pred = math.exp(s0 + sum(s_eff[j, c] for j, c in enumerate(best_combo)))
    return {
        "levels": list(best_combo),
        "predicted_stiffness_nm_per_deg": float(k_pred),
        "predicted_max_von_mises_mpa": float(s_pred),
        "within_tolerance": bool(best is not None and best[0] == 0.0),
        "stiffness_effects": k_eff.tolist(),
        "log_stress_effects": s_eff.tolist(),
    }


def _metrics(r: Row) -> Row:
    keys = ("stiffness_nm_per_deg", "max_von_mises_mpa", "safety_factor", "dofs", "seconds")
    return {k: r[k] for k in keys} | {"max_von_mises_xy_mm": r["max_von_mises_xy_mm"]}


@dataclass(frozen=True)
class _SeedStudy:
    """The seed's part of the study: its runs, the L16 choice confirmed, our Table 3 row."""

    single_factor: list[Row]
    orthogonal_array: list[Row]
    l16_choice: Row
    l16_confirm: Row
    seed_row: Row
    evaluated: list[Row]


def _seed_study(s: StudySettings, say: Callable[[str], None]) -> _SeedStudy:
    """Single-factor runs, the L16 array and its choice (confirmed), and the seed's Table 3."""
    sf = single_factor_designs(s)
    oa = taguchi_l16()[:, :4]
    oa_designs = [
        s.base.with_(**{f: s.oa_levels[f][row[j]] for j, f in enumerate(FACTORS)}) for row in oa
    ]
    say(f"evaluating {len(sf)} single-factor and {len(oa_designs)} orthogonal-array runs")
    rows = _evaluate_all([p for _, _, p in sf] + oa_designs + [SEED_TABLE3], s)
    sf_rows = [
        {"factor": f, "level": lv, **_metrics(r)} for (f, lv, _), r in zip(sf, rows, strict=False)
    ]
    oa_rows = [
        {"levels": [int(c) for c in code], "params": r["params"], **_metrics(r)}
        for code, r in zip(oa, rows[len(sf) : len(sf) + len(oa)], strict=True)
    ]
    choice = choose_from_array(
        oa,
        np.array([r["stiffness_nm_per_deg"] for r in oa_rows]),
        np.array([r["max_von_mises_mpa"] for r in oa_rows]),
    )
    chosen_p = s.base.with_(
        **{f: s.oa_levels[f][lv] for f, lv in zip(FACTORS, choice["levels"], strict=True)}
    )
    say("confirming the L16 choice")
    (confirm,) = _evaluate_all([chosen_p], replace(s, backend="serial"))
    l16 = {"params": chosen_p.to_dict(), **_metrics(confirm), "prediction": choice}
    l16_fatigue = fatigue_check(confirm["max_von_mises_mpa"])
    l16["goodman_factor"] = l16_fatigue["goodman_factor"]
    l16["failure"] = l16_failure(l16, l16_fatigue)
    return _SeedStudy(sf_rows, oa_rows, l16, confirm, rows[-1], [*rows, confirm])


def _study_criteria(
    s: StudySettings, searches: Sequence[FeasibilityResult]
) -> StudyCriteria | None:
    """The first search's criteria with the torque reading (None without searches)."""
    if not searches:
        return None
    first = {**asdict(searches[0].criteria), "torque_per": s.torque_per}
    return StudyCriteria(**first, sea_torque_nm=s.torque_nm, stack_springs=s.sharing_springs)


def _study_fatigue(s: StudySettings, chosen: Row | None, l16_confirm: Row) -> StudyFatigue:
    """Fatigue of the chosen design (at its spring torque) and of the L16 choice (at the
    study's torque), with their torque limits; the seed's reported design."""
    l16_vm = l16_confirm["max_von_mises_mpa"]
    return StudyFatigue(
        chosen=(
            fatigue_check(chosen["max_von_mises_mpa"])
            | _torque_limits(chosen["max_von_mises_mpa"], s.spring_torque_nm)
            if chosen
            else None
        ),
        l16_choice=fatigue_check(l16_vm) | _torque_limits(l16_vm, s.torque_nm),
        seed_table3_reported=fatigue_check(SEED_MAX_VON_MISES_MPA),
    )


def run_study(
    s: StudySettings | None = None, progress: Callable[[str], None] | None = None
) -> StudyResult:
    """The whole study (``chosen`` holds the confirmed choice)."""
    s = s or StudySettings()
    say = progress or (lambda _msg: None)
    t0 = time.perf_counter()
    seed = _seed_study(s, say)
    searches = []
    for fs in s.searches:
        b = fs.budget
        say(f"searching the {fs.family.name} family ({b.n_samples} + {b.n_refine} designs)")
        searches.append(run_feasibility(_with_backend(fs, s), progress=say))
    chosen = choose_design(v for r in searches for v in r.verification)
    if chosen is not None:
        say("confirming the chosen design at its plate thickness")
        chosen = confirm_design(chosen, s.searches[0], s.spring_torque_nm)
    solid = None
    if chosen is not None and s.solid_check:
        chosen, solid = check_in_3d(chosen, s, say)
    return StudyResult(
        settings=s,
        searches=searches,
        criteria=_study_criteria(s, searches),
        single_factor=seed.single_factor,
        statistics=factor_statistics(seed.single_factor),
        orthogonal_array=seed.orthogonal_array,
        chosen=chosen,
        l16_choice=seed.l16_choice,
        stack=(
            stack_design(chosen, s.torque_nm, s.spring_torque_nm) if chosen else stack_count(7.5)
        ),
        fatigue=_study_fatigue(s, chosen, seed.l16_confirm),
        seed_table3=SeedComparison(
            reported={
                "stiffness_nm_per_deg": SEED_STIFFNESS_NM_PER_DEG,
                "max_von_mises_mpa": SEED_MAX_VON_MISES_MPA,
            },
            our_model={"params": SEED_TABLE3.to_dict(), **_metrics(seed.seed_row)},
        ),
        solid_check=solid,
        designs=[{"params": r["params"], **_metrics(r)} for r in _unique_rows(seed.evaluated)],
        seconds=time.perf_counter() - t0,
    )


def solid_check(chosen: Row, s: StudySettings) -> dict[str, Any]:
    """The chosen design in 3-D beside plane stress (:func:`anklegait.spring.solid.solve_solid`),
    on one plate of its stack of plates (a plate over 6 mm is several identical plates), on a
    ``solid_mesh_mm`` triangulation with ``solid_layers`` layers per half plate.

    The 3-D/2-D ratios (same triangles, so the plane-stress error alone) are applied to the
    chosen design's fine-mesh values: ``chosen_3d`` says whether it still meets the criteria."""
    from anklegait.spring.solid import solve_solid

    p = design_from_dict(chosen["params"], chosen["family"])
    t = s.targets
    plates = plates_per_spring(p.thickness_mm, t.max_plate_mm)
    one = p.with_(thickness_mm=p.thickness_mm / plates)
    out = solve_solid(one, s.solid_mesh_mm, s.solid_layers, s.spring_torque_nm / plates)
    k3 = chosen["stiffness_nm_per_deg"] * out["stiffness_ratio_3d_2d"]
    vm3 = chosen["max_von_mises_mpa"] * out["stress_ratio_3d_2d"]
    f = fatigue_check(vm3)
    corrected = {
        "stiffness_nm_per_deg": k3,
        "max_von_mises_mpa": vm3,
        "safety_factor": MARAGING_300.yield_mpa / vm3,
        "goodman_factor_pulsating": f["goodman_factor_pulsating"],
        "goodman_factor_reversed": f["reversed_factor"],
        "meets_stiffness": abs(k3 / t.target_k_nm_per_deg - 1) <= t.stiffness_tolerance,
        "meets_safety": MARAGING_300.yield_mpa / vm3 >= t.min_safety_factor,
        "meets_goodman": fatigue_factor(f, t.fatigue_cases) >= 1.0,
    }
    corrected["meets_all"] = all(v for k, v in corrected.items() if k.startswith("meets_"))
    corrected.update(_plate_for_3d(chosen, p.thickness_mm, k3, vm3, t))
    return {
        "plates": plates,
        **out,
        "stiffness_difference_pct": 100.0 * (out["stiffness_ratio_3d_2d"] - 1.0),
        "stress_difference_pct": 100.0 * (out["stress_ratio_3d_2d"] - 1.0),
        "chosen_3d": corrected,
    }


#: The spiral search box when the torque is shared by the stack (more and longer arms,
#: narrower middles: where the per-stack searches in docs/spring.md found 18.5 g).
STACK_SPIRAL_BOUNDS: dict[str, tuple[float, float]] = {
    "n_arms": (4, 8),
    "sweep_deg": (90.0, 220.0),
    "mid_width_mm": (0.4, 1.2),
}
#: Box overrides per family when the torque is shared by the stack.
STACK_BOUNDS: dict[str, Bounds] = {SPIRAL.name: STACK_SPIRAL_BOUNDS}
#: How often the study may thicken the chosen plate after a failed 3-D check.
MAX_3D_ROUNDS = 2


def check_in_3d(
    chosen: Row, s: StudySettings, say: Callable[[str], None] = lambda _m: None
) -> tuple[Row, dict[str, Any]]:
    """The 3-D check of ``chosen``, and the choice the study keeps after it.

    Where the 3-D-corrected design misses the stress criteria but a thicker plate (a
    ``plate_step_mm`` multiple) meets them and the stiffness window, that plate is confirmed in
    plane stress and checked in 3-D again (at most :data:`MAX_3D_ROUNDS` times). The kept
    ``chosen`` records ``meets_all_3d``, ``criteria_basis`` ("3-D corrected" when it meets
    every criterion after the 3-D correction) and, when the plate was thickened,
    ``plane_stress_choice`` (what plane stress alone had chosen). A 3-D solve that fails is
    reported as ``{"failed": reason}``; if it fails on a thickened plate, that plate is kept
    (plane stress confirmed it) with ``meets_all_3d = None``."""
    first = chosen
    for round_ in range(MAX_3D_ROUNDS + 1):
        say(f"3-D check of the chosen design ({chosen['params']['thickness_mm']:.2f} mm plate)")
        try:
            solid = solid_check(chosen, s)
        except RuntimeError as exc:  # e.g. a singular 3-D system: reported, not fatal
            solid = {"failed": str(exc)}
            break
        c3 = solid["chosen_3d"]
        plate = c3["plate_meeting_stress_mm"]
        if (
            c3["meets_all"]
            or round_ == MAX_3D_ROUNDS
            or not c3["meets_stiffness_at_that_plate"]
            or plate <= chosen["params"]["thickness_mm"] + 1e-9
        ):
            break
        row = {
            "params": chosen["params"],
            "family": chosen["family"],
            "plate_mm": plate,
            "built_stiffness_nm_per_deg": c3["stiffness_at_that_plate_nm_per_deg"],
            "built_max_von_mises_mpa": c3["max_von_mises_at_that_plate_mpa"],
        }
        chosen = confirm_design(row, s.searches[0], s.spring_torque_nm)
    if "failed" in solid:
        if chosen is first:  # nothing was changed on the strength of a 3-D result
            return chosen, solid
        basis, meets = "plane stress (3-D check of the thicker plate failed)", None
    else:
        meets = bool(c3["meets_all"])
        basis = "3-D corrected" if meets else "plane stress (misses in 3-D)"
    kept = {**chosen, "criteria_basis": basis, "meets_all_3d": meets}
    if chosen is not first:
        keys = ("params", "mass_g", "stiffness_nm_per_deg", "max_von_mises_mpa")
        kept["plane_stress_choice"] = {k: first[k] for k in keys}
    return kept, solid


def _plate_for_3d(
    chosen: Row, plate_mm: float, k3: float, vm3: float, t: FeasibilityTargets
) -> dict[str, Any]:
    """The thinnest plate (a ``plate_step_mm`` multiple, not thinner than today's) on which the
    3-D-corrected design meets the stress criteria (σ ∝ 1/t, k ∝ t), its stiffness and mass."""
    need = max(plate_mm, plate_mm * vm3 / t.allowable_mpa)
    step = t.plate_step_mm
    plate = math.ceil(need / step - 1e-9) * step
    k = k3 * plate / plate_mm
    return {
        "plate_meeting_stress_mm": plate,
        "stiffness_at_that_plate_nm_per_deg": k,
        "max_von_mises_at_that_plate_mpa": vm3 * plate_mm / plate,
        "mass_at_that_plate_g": chosen["mass_g"] * plate / plate_mm,
        "meets_stiffness_at_that_plate": abs(k / t.target_k_nm_per_deg - 1)
        <= t.stiffness_tolerance,
    }


def _with_backend(fs: FeasibilitySettings, s: StudySettings) -> FeasibilitySettings:
    """``fs`` on the study's backend and workers, for the torque one spring carries; when the
    stack shares the torque, in the family's :data:`STACK_BOUNDS` box without start points."""
    budget = replace(fs.budget, backend=s.backend, workers=s.workers)
    targets = replace(fs.targets, torque_nm=s.spring_torque_nm)
    family = fs.family
    if s.torque_per == "stack":  # another box: the per-spring start points mean nothing there
        family = family.with_bounds(STACK_BOUNDS.get(family.name, {}))
        budget = replace(budget, start_units=())
    return FeasibilitySettings(family=family, targets=targets, budget=budget)


def choose_design(verification: Iterable[Row]) -> Row | None:
    """The lightest built plate among verified designs (the searches' ``verification`` rows)
    that meet every criterion; if none does, the verified design closest to meeting them
    (``meets_all`` False)."""
    verified = [v for v in verification if "failed" not in v]
    ok = [v for v in verified if v["meets_all"]]
    if ok:
        return min(ok, key=lambda v: v["built_mass_g"])
    usable = [
        v
        for v in verified
        if v["meets_envelope"] and v["meets_min_plate"] and v.get("meets_max_thickness", True)
    ]
    if not usable:
        return None
    return max(usable, key=lambda v: min(v["built_safety_factor"] / 1.5, v["built_goodman_factor"]))


def confirm_design(row: Row, fs: FeasibilitySettings, torque_nm: float) -> Row:
    """Re-solve a search design at its built plate thickness on ``fs``'s verification mesh
    (capped by the design family's divisions as ``fs`` has them), under ``torque_nm``; the
    study's ``chosen`` entry (the L16 choice's keys plus ``safety_factor``, ``goodman_factor``
    (the worse load case), ``mass_g`` and every criterion of ``fs``)."""
    p = design_from_dict(row["params"], row["family"]).with_(thickness_mm=row["plate_mm"])
    t = replace(fs.targets, torque_nm=torque_nm)
    conf = evaluate_at_target(p, fs.family_for(p.family), t, fs.budget.verify_mesh_mm)
    if "failed" in conf:
        raise RuntimeError(f"confirming the chosen design failed: {conf['failed']}")
    f = fatigue_check(conf["max_von_mises_mpa"])
    keys = ("meets_stiffness", "meets_safety", "meets_goodman", "meets_envelope")
    k_ok = abs(conf["stiffness_nm_per_deg"] / t.target_k_nm_per_deg - 1) <= t.stiffness_tolerance
    meets = {
        "meets_stiffness": k_ok,
        "meets_safety": conf["safety_factor"] >= t.min_safety_factor,
        "meets_goodman": fatigue_factor(f, t.fatigue_cases) >= 1.0,
        "meets_envelope": conf["meets_envelope"],
    }
    return {
        "params": p.to_dict(),
        "family": row["family"],
        **_metrics(conf),
        "prediction": {
            "search_mesh_mm": row.get("search_mesh_mm"),
            "stiffness_nm_per_deg": row["built_stiffness_nm_per_deg"],
            "max_von_mises_mpa": row["built_max_von_mises_mpa"],
        },
        "goodman_factor": f["goodman_factor"],
        "goodman_factor_pulsating": f["goodman_factor_pulsating"],
        "goodman_factor_reversed": f["reversed_factor"],
        "mass_g": plate_mass_g(conf["area_mm2"], p.thickness_mm, MARAGING_300.density_g_cm3),
        "ideal_mass_g": conf["ideal_mass_g"],
        "utilisation": conf["utilisation"],
        "outer_diameter_mm": conf["outer_diameter_mm"],
        "area_mm2": conf["area_mm2"],
        "mesh_mm": conf["mesh_mm"],
        **{k: bool(meets[k]) for k in keys},
        "meets_all": bool(all(meets.values())),
        "fatigue_cases": t.fatigue_cases,
    }


def stack_design(
    chosen: Row, torque_nm: float, spring_torque_nm: float | None = None
) -> dict[str, Any]:
    """How many chosen springs make the ≈ 20 Nm/° stack, its mass, and how it shares stress:
    stacked springs turn together, so each carries T·k_i/Σk (1/n of the SEA torque
    ``torque_nm``). ``chosen``'s stress is at ``spring_torque_nm`` (default ``torque_nm``)."""
    st = stack_count(chosen["stiffness_nm_per_deg"])
    n = st["springs"]
    t_spring = torque_nm if spring_torque_nm is None else spring_torque_nm
    margin = min(chosen["safety_factor"] / 1.5, chosen["goodman_factor"])
    return {
        **st,
        "stack_mass_g": n * chosen["mass_g"],
        "stack_axial_mm": n * chosen["params"]["thickness_mm"],
        "torque_share": 1.0 / n,
        "per_spring_torque_at_sea_torque_nm": torque_nm / n,
        "per_spring_stress_at_sea_torque_mpa": chosen["max_von_mises_mpa"]
        * torque_nm
        / (n * t_spring),
        "sea_torque_limit_nm": n * t_spring * margin,
        "sea_torque_nm": torque_nm,
        "designed_spring_torque_nm": t_spring,
    }


def l16_failure(l16: Row, f: dict[str, Any]) -> str:
    """Why the seed's L16 method's choice is not a design to build (one sentence)."""
    reasons = []
    if l16["safety_factor"] < 1.5:
        reasons.append(f"safety factor {l16['safety_factor']:.2f} < 1.5 against yield")
    if not f["safe_pulsating"]:
        reasons.append(f"0-to-peak Goodman factor {f['goodman_factor_pulsating']:.2f} < 1")
    if not f["safe_reversed"]:
        reasons.append(f"fully reversed factor {f['reversed_factor']:.2f} < 1")
    return "; ".join(reasons) if reasons else "none"


def search_summary(r: FeasibilityResult) -> dict[str, Any]:
    """What ``study.json`` keeps of one search (``spring feasibility`` writes it all)."""
    full = r.to_json()
    keep = ("criteria", "counts", "verdict", "verification", "pareto_mass", "chosen", "seconds")
    return {"family": r.family, **{k: full[k] for k in keep}}


def _torque_limits(
    max_stress_mpa: float, torque_nm: float, material: Material = MARAGING_300
) -> dict[str, float]:
    """Per-spring torques (linear scaling) at first yield and at the 10⁷-cycle Goodman limit."""
    pulsating = fatigue_check(max_stress_mpa, material)["allowable_peak_pulsating_mpa"]
    return {
        "yield_torque_nm": torque_nm * material.yield_mpa / max_stress_mpa,
        "infinite_life_torque_nm": torque_nm * pulsating / max_stress_mpa,
    }


def _unique_rows(rows: Sequence[Row]) -> list[Row]:
    """``rows`` without repeated designs (the first of each kept)."""
    seen: dict[tuple[Any, ...], Row] = {}
    for r in rows:
        seen.setdefault(tuple(r["params"].values()), r)
    return list(seen.values())

"""The spring for a load case: a seeded search of both families (:func:`run_feasibility`) for
the stiffness per spring under the worst torque, every verified design judged on the measured
load spectrum (:func:`~anklegait.design.criteria.judge`), the lightest that meets it all
checked in 3-D (solid P2 tetrahedra) and judged again on the 3-D stiffness and stress."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import Any

from anklegait._checks import check_positive
from anklegait.design.criteria import LoadCase, SpringVerdict, judge, max_mpa_per_nm
from anklegait.spring.families import HAIRPIN, KNOWN_SPIRAL_START, SPIRAL, SpringFamily
from anklegait.spring.material import MARAGING_300
from anklegait.spring.scaling import Row, plates_per_spring
from anklegait.spring.search import FeasibilityResult, run_feasibility
from anklegait.spring.settings import FeasibilitySettings, FeasibilityTargets, SearchBudget
from anklegait.spring.solve import design_from_dict

#: How many plane-stress picks (lightest first) may go to the 3-D check.
MAX_3D_TRIES = 3
#: How many of an earlier search's screened shapes per family start a dedicated search.
DEDICATED_STARTS = 3
#: The families a spring search covers.
FAMILIES = (HAIRPIN, SPIRAL)


@dataclass(frozen=True)
class SpringBudget:
    """What the search may spend (per family) and the 3-D check's mesh (mm)."""

    n_samples: int = 24
    n_refine: int = 8
    n_verify: int = 4
    mesh_mm: float = 1.0
    verify_mesh_mm: float = 0.5
    seed: int = 0
    workers: int | None = 1
    solid_mesh_mm: float = 1.0
    solid_layers: int = 2
    #: The dedicated search at the chosen stiffness's own load case (:func:`choose_dedicated`):
    #: Latin-hypercube samples and refinement designs per family, in ``dedicated_rounds``
    #: rounds around the lightest passing designs; ``dedicated`` False skips it.
    dedicated: bool = True
    dedicated_samples: int = 12
    dedicated_refine: int = 12
    dedicated_rounds: int = 2

    def __post_init__(self) -> None:
        counts = ("n_refine", "n_verify", "dedicated_refine")  # these may be 0
        check_positive(self, ("n_samples", "dedicated_samples", "dedicated_rounds", *counts),
                       allow_zero=counts)  # fmt: skip

    def search(self, start: tuple[tuple[float, ...], ...]) -> SearchBudget:
        """The :class:`SearchBudget` of one family's search."""
        backend = "serial" if self.workers == 1 else "process"
        return SearchBudget(
            n_samples=self.n_samples, n_refine=self.n_refine, n_verify=self.n_verify,
            seed=self.seed, mesh_mm=self.mesh_mm, verify_mesh_mm=self.verify_mesh_mm,
            backend=backend, workers=self.workers, start_units=start,
        )  # fmt: skip

    def dedicated_search(self, start: tuple[tuple[float, ...], ...]) -> SearchBudget:
        """The :class:`SearchBudget` of one family's dedicated search (lightest-first)."""
        return replace(self.search(start), n_samples=self.dedicated_samples,
                       n_refine=self.dedicated_refine, refine_parents="lightest",
                       refine_rounds=self.dedicated_rounds)  # fmt: skip


@dataclass(frozen=True)
class SpringChoice:
    """The chosen spring (``row``: its verified evaluation), its plane-stress and 3-D
    verdicts, the 3-D solve and what the searches found."""

    row: Row | None
    plane: SpringVerdict | None
    solid: SpringVerdict | None
    solid_solve: dict[str, Any]
    candidates: int
    meeting_plane: int
    searches: dict[str, dict[str, Any]]
    #: Every in-plane shape the searches solved (for :mod:`.screen` at other stiffnesses).
    shapes: tuple[Row, ...] = ()

    @property
    def final(self) -> SpringVerdict | None:
        """The verdict that counts: 3-D when it ran, else plane stress."""
        return self.solid or self.plane

    @property
    def passed(self) -> bool:
        """Whether ``row`` meets every criterion (envelope included) on the verdict that counts;
        when False, ``row`` is at most the closest design inside the envelope, never a choice."""
        return self.final is not None and self.final.meets_all


def search_targets(case: LoadCase) -> FeasibilityTargets:
    """Search targets: the stiffness per spring at the worst torque, 1.5 against yield and
    Goodman on 0-to-peak (the measured cycles are judged afterwards), inside the case's
    envelope (outer diameter, the spring's share of the stack's axial length, plates)."""
    e = case.envelope
    return FeasibilityTargets(
        target_k_nm_per_deg=case.target_k_nm_per_deg, stiffness_tolerance=case.stiffness_tolerance,
        torque_nm=case.worst_torque_nm, max_stress_fraction=1.0 / 1.5, min_safety_factor=1.5,
        fatigue_cases="pulsating", max_outer_diameter_mm=e.max_outer_diameter_mm,
        total_k_nm_per_deg=case.target_k_nm_per_deg, plate_step_mm=e.plate_step_mm,
        max_plate_mm=e.max_plate_mm, min_thickness_mm=e.min_plate_mm,
        max_spring_thickness_mm=max(case.max_thickness_mm, e.min_plate_mm, e.plate_step_mm),
    )  # fmt: skip


def lightest_targets(case: LoadCase) -> FeasibilityTargets:
    """:func:`search_targets` with the case's own allowed peak stress at the worst torque (the
    least of c_max·T, yield / 1.5 and the 0-to-peak Goodman allowable): the search's
    ``meets_all``, its refinement parents and its verification picks then follow the flow's
    verdict, so the lightest design it finds is the lightest that meets every criterion."""
    t = search_targets(case)
    allowed = min(t.allowable_mpa, max_mpa_per_nm(case) * case.worst_torque_nm)
    y = MARAGING_300.yield_mpa
    return replace(t, max_stress_fraction=allowed / y, min_safety_factor=y / allowed)


def judge_row(case: LoadCase, row: Row, torque_nm: float) -> SpringVerdict:
    """A verified row on its built plate, judged in plane stress."""
    mpa_per_nm = row["built_max_von_mises_mpa"] / torque_nm
    k, od = row["built_stiffness_nm_per_deg"], row["outer_diameter_mm"]
    return judge(case, k, mpa_per_nm, od, row["plate_mm"], "plane stress")


def solid_verdict(
    case: LoadCase, row: Row, plane: SpringVerdict, b: SpringBudget
) -> tuple[SpringVerdict, dict[str, Any]]:
    """The built plate in 3-D (one plate of its stack of plates): the 3-D/2-D ratios on the
    same triangles applied to the verified plane-stress values, judged again."""
    from anklegait.spring.solid import solve_solid

    p = design_from_dict(row["params"], row["family"]).with_(thickness_mm=row["plate_mm"])
    plates = plates_per_spring(p.thickness_mm, case.envelope.max_plate_mm)
    one = p.with_(thickness_mm=p.thickness_mm / plates)
    out = solve_solid(one, b.solid_mesh_mm, b.solid_layers, case.worst_torque_nm / plates)
    k3 = plane.stiffness_nm_per_deg * out["stiffness_ratio_3d_2d"]
    c3 = plane.mpa_per_nm * out["stress_ratio_3d_2d"]
    v = judge(case, k3, c3, row["outer_diameter_mm"], row["plate_mm"], "3-D")
    return v, {"plates": plates, **out}


def run_searches(
    case: LoadCase, b: SpringBudget, say: Callable[[str], None]
) -> list[FeasibilityResult]:
    """One seeded search per family (the spiral one starts from its known design)."""
    t = search_targets(case)
    out = []
    for fam, start in ((HAIRPIN, ()), (SPIRAL, (KNOWN_SPIRAL_START,))):
        say(f"spring search: {fam.name} ({b.n_samples} + {b.n_refine} designs)")
        s = FeasibilitySettings(family=fam, targets=t, budget=b.search(start))
        out.append(run_feasibility(s, progress=say))
    return out


def choose_spring(
    case: LoadCase, b: SpringBudget, say: Callable[[str], None] = lambda _m: None
) -> SpringChoice:
    """Search, judge every verified design, 3-D check the lightest that meet it all. When none
    does, ``row`` is the verified design inside the envelope closest to passing (or None) and
    :attr:`SpringChoice.passed` is False: it is reported, never chosen."""
    results = run_searches(case, b, say)
    rows = [v for r in results for v in r.verification if "failed" not in v]
    summary = {r.family: _summary(r, case) for r in results}
    shapes = tuple(d for r in results for d in r.designs)
    return pick_verified(case, rows, summary, shapes, b, say)


def start_units(
    case: LoadCase, shapes: Sequence[Row], per_family: int = DEDICATED_STARTS
) -> dict[str, tuple[tuple[float, ...], ...]]:
    """Per family, the unit-cube points of ``shapes`` (an earlier search's) that the screen
    rates best at ``case``: those that pass, lightest first, then the closest inside the
    envelope (at most ``per_family`` each; shapes without a ``unit`` are left out)."""
    from anklegait.design.screen import judge_scaled, rescaled, screen_margin

    judged = [(r, judge_scaled(case, r)) for r in rescaled(shapes, search_targets(case))
              if "unit" in r]  # fmt: skip
    ok = sorted((x for x in judged if x[1].meets_all), key=lambda x: x[0]["built_mass_g"])
    rest = sorted((x for x in judged if x[1].meets_envelope and not x[1].meets_all),
                  key=lambda x: -screen_margin(x[1]))  # fmt: skip
    out: dict[str, list[tuple[float, ...]]] = {}
    for r, _ in [*ok, *rest]:
        picked = out.setdefault(r["family"], [])
        if len(picked) < per_family:
            picked.append(tuple(float(u) for u in r["unit"]))
    return {k: tuple(v) for k, v in out.items()}


def choose_dedicated(
    case: LoadCase, shapes: Sequence[Row], b: SpringBudget,
    say: Callable[[str], None] = lambda _m: None,
    families: Sequence[SpringFamily] = FAMILIES,
) -> SpringChoice:  # fmt: skip
    """A spring search of ``families`` for ``case`` itself (:func:`lightest_targets`,
    refinement around the lightest passing designs), started from the shapes of ``shapes``
    the screen rates best there (so it evaluates the screened spring again) and, for the
    spiral, its known design; judged and 3-D checked as :func:`choose_spring`."""
    t = lightest_targets(case)
    starts = start_units(case, shapes)
    results = []
    for fam in families:
        start = starts.get(fam.name, ()) + ((KNOWN_SPIRAL_START,) if fam is SPIRAL else ())
        say(f"dedicated search: {fam.name} ({len(start)} starts + {b.dedicated_samples} + "
            f"{b.dedicated_refine} designs, lightest first)")  # fmt: skip
        fs = FeasibilitySettings(family=fam, targets=t, budget=b.dedicated_search(start))
        results.append(run_feasibility(fs, progress=say))
    rows = [v for r in results for v in r.verification if "failed" not in v]
    summary = {r.family: {**_summary(r, case), "starts": len(starts.get(r.family, ())),
                          "allowed_peak_mpa": t.allowable_mpa}
               for r in results}  # fmt: skip
    return pick_verified(case, rows, summary, tuple(d for r in results for d in r.designs), b, say)


def pick_verified(
    case: LoadCase, rows: list[Row], summary: dict[str, dict[str, Any]],
    shapes: tuple[Row, ...], b: SpringBudget, say: Callable[[str], None],
) -> SpringChoice:  # fmt: skip
    """Judge verified ``rows`` on ``case`` and 3-D check the lightest that meet it all (up to
    :data:`MAX_3D_TRIES`); else the closest inside the envelope, not chosen."""
    judged = [(r, judge_row(case, r, case.worst_torque_nm)) for r in rows]
    ok = sorted((x for x in judged if x[1].meets_all), key=lambda x: x[0]["built_mass_g"])
    if not ok:
        inside = [x for x in judged if x[1].meets_envelope]
        best = max(inside, key=lambda x: margin(x[1]), default=None)
        row, plane = best if best else (None, None)
        return SpringChoice(row, plane, None, {}, len(rows), 0, summary, shapes)
    last: tuple[Row, SpringVerdict, SpringVerdict, dict[str, Any]] | None = None
    for row, plane in ok[:MAX_3D_TRIES]:
        say(f"3-D check: {row['family']}, {row['built_mass_g']:.1f} g, {row['plate_mm']:.2f} mm")
        solid, solve = solid_verdict(case, row, plane, b)
        last = (row, plane, solid, solve)
        if solid.meets_all:
            break
    assert last is not None
    return SpringChoice(last[0], last[1], last[2], last[3], len(rows), len(ok), summary, shapes)


def choose_from_shapes(
    case: LoadCase, shapes: tuple[Row, ...], b: SpringBudget,
    say: Callable[[str], None] = lambda _m: None,
) -> SpringChoice:  # fmt: skip
    """The spring at ``case`` from shapes an earlier search solved (no new search): the
    screen's passing shapes (lightest first, else the closest inside the envelope) verified on
    the finer mesh (at most ``n_verify``), judged and 3-D checked as :func:`choose_spring`."""
    from anklegait.design.screen import judge_scaled, rescaled, screen_margin

    t = search_targets(case)
    judged = [(r, judge_scaled(case, r)) for r in rescaled(shapes, t)]
    ok = sorted((x for x in judged if x[1].meets_all), key=lambda x: x[0]["built_mass_g"])
    rest = sorted((x for x in judged if x[1].meets_envelope and not x[1].meets_all),
                  key=lambda x: -screen_margin(x[1]))  # fmt: skip
    picks = [r for r, _ in [*ok, *rest][: b.n_verify]]
    say(f"verifying {len(picks)} screened shapes on a {b.verify_mesh_mm} mm mesh")
    rows = [v for v in (verify_row(r, t, b) for r in picks) if "failed" not in v]
    by_family: dict[str, list[Row]] = {}
    for r in shapes:
        by_family.setdefault(r["family"], []).append(r)
    summary = {fam: {"reused_shapes": len(rs), "screened_passing": sum(
        1 for r, v in ok if r["family"] == fam),
        "lowest_stress_per_deg_mpa": min(x["stress_per_deg_mpa"] for x in rs),
        "stiffness_window": stiffness_window(rescaled(rs, t), case)}
        for fam, rs in by_family.items()}  # fmt: skip
    return pick_verified(case, rows, summary, shapes, b, say)


def verify_row(row: Row, t: FeasibilityTargets, b: SpringBudget) -> Row:
    """One shape solved again on the verification mesh and scaled to ``t``."""
    from anklegait.spring.search import evaluate_at_target

    fam = {HAIRPIN.name: HAIRPIN, SPIRAL.name: SPIRAL}[row["family"]]
    p = design_from_dict(row["params"], row["family"])
    return evaluate_at_target(p, fam, t, b.verify_mesh_mm, 2.0)


def margin(v: SpringVerdict) -> float:
    """How close a verdict comes to passing (≥ 1 passes safety, Goodman and Miner; the
    envelope is judged apart)."""
    return min(
        v.safety_factor_at_peak / 1.5, v.goodman_factor, 1.0 / max(v.miner_damage_1e7, 1e-12)
    )


def stiffness_window(rows: list[Row], case: LoadCase) -> dict[str, Any] | None:
    """The spring stiffnesses (Nm/°) at which an in-plane shape of ``rows`` (inside the outer
    diameter) could pass: stress σ = (σ/°)·T/k ≤ c_max·T needs k ≥ (σ/°)/c_max; the plate
    t = k/(k per mm) ≤ the envelope's thickness needs k ≤ (k per mm)·t_max. The shape with the
    widest window (``ratio`` = k_max/k_min; < 1: no stiffness works for it), on the search
    mesh at this case's loads. None when no row fits the diameter."""
    c = max_mpa_per_nm(case)
    fits = [x for x in rows if x["outer_diameter_mm"] <= case.max_outer_diameter_mm + 1e-9]
    if not fits or c <= 0:
        return None
    ratio = {id(x): x["k_per_mm_nm_per_deg"] * case.max_thickness_mm * c / x["stress_per_deg_mpa"]
             for x in fits}  # fmt: skip
    x = max(fits, key=lambda r: ratio[id(r)])
    lo, hi = x["stress_per_deg_mpa"] / c, x["k_per_mm_nm_per_deg"] * case.max_thickness_mm
    k = case.target_k_nm_per_deg
    least = min(fits, key=lambda r: r["stress_per_deg_mpa"])
    return {
        "k_min_nm_per_deg": lo, "k_max_nm_per_deg": hi, "ratio": ratio[id(x)],
        "target_nm_per_deg": k, "target_in_window": bool(lo <= k <= hi),
        "outer_diameter_mm": x["outer_diameter_mm"], "stage": x.get("stage"),
        # the shape of least stress per degree: the lowest k_min of all, and its k_max
        "least_k_min_nm_per_deg": least["stress_per_deg_mpa"] / c,
        "least_k_min_shape_k_max_nm_per_deg": least["k_per_mm_nm_per_deg"] * case.max_thickness_mm,
        "shapes": len(fits),
        "shapes_with_target_in_window": sum(
            1 for r in fits
            if r["stress_per_deg_mpa"] / c <= k <= r["k_per_mm_nm_per_deg"] * case.max_thickness_mm
        ),
    }  # fmt: skip


def _summary(r: FeasibilityResult, case: LoadCase) -> dict[str, Any]:
    """What ``design.json`` keeps of one search."""
    return {
        "counts": r.to_json()["counts"],
        "verified": len(r.verification),
        "lowest_stress_per_deg_mpa": min(
            (x["stress_per_deg_mpa"] for x in r.designs), default=None
        ),
        "stiffness_window": stiffness_window(r.designs, case),
        "seconds": r.seconds,
    }

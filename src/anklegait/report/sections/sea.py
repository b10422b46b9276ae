"""The SEA design's report section and summary rows: the chosen stack and spring beside the
seed's, the stiffness curve, the load spectrum and the mass against the ideal-bending limit.

Computation lives in :mod:`anklegait.design.sea`; this module only renders its ``design.json``
(for the HTML report and the CLI's printed tables).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from anklegait.report import Report

Rows = list[list[Any]]


def _v(d: Mapping[str, Any] | None, key: str) -> Any:
    return None if d is None else d.get(key)


def design_rows(j: Mapping[str, Any]) -> Rows:
    """Ours beside the seed's: stack, spring and each criterion."""
    ours, seed = j.get("spring"), j["seed"]["spring"]
    v = _v(ours, "verdict") or {}
    ours_fails = (
        "; ".join(v.get("fails", [])) or "none" if ours else "NO SPRING PASSES (none chosen)"
    )
    rows: Rows = [
        ["stack stiffness (Nm/°, ankle side)", j["stack_stiffness_nm_per_deg"],
         j["seed"]["stack_stiffness_nm_per_deg"]],
        ["springs, placement", f"{j['springs']}, {j['placement']}", "3, ankle"],
        ["family", _v(ours, "family"), j["seed"]["spring"].get("family", "hairpin")],
    ]  # fmt: skip
    for label, key in (
        ("spring stiffness (Nm/°)", "stiffness_nm_per_deg"),
        ("spring mass (g)", "mass_g"),
        ("outer diameter (mm)", "outer_diameter_mm"),
        ("thickness (mm; a torsion bar: its length)", "thickness_mm"),
        ("safety factor at the worst torque", "safety_factor_at_peak"),
        ("Goodman factor", "goodman_factor"),
        ("Miner damage at 1e7 strides", "miner_damage_1e7"),
    ):
        rows.append([label, _v(ours, key), _v(seed, key)])
    rows.append(["basis", _v(ours, "basis"), seed["basis"]])
    rows.append(["fails", ours_fails, "; ".join(seed["fails"])])
    return rows


def search_rows(j: Mapping[str, Any]) -> Rows:
    """The stiffness search, one row per tried stack stiffness: its cost on the sweep's curve
    and the values of every criterion of its best spring inside the envelope."""
    out: Rows = []
    for t in j["stiffness_search"]["tries"]:
        c = t["criteria"] or {}
        sp = t["spring"] or {}
        out.append([
            t["stack_stiffness_nm_per_deg"], t["energy_cost"]["objective_pct"],
            t["energy_cost"]["time_weighted_energy_per_stride_j"], sp.get("family"),
            sp.get("mass_g"), c.get("outer_diameter_mm"), c.get("thickness_mm"),
            c.get("safety_factor_at_peak"), c.get("goodman_factor"), c.get("miner_damage_1e7"),
            "PASSES" if t["passed"] else "; ".join(t["fails"]), _alternatives(t),
        ])  # fmt: skip
    return out


def _alternatives(t: Mapping[str, Any]) -> str:
    """The other family tried at a stiffness, in a phrase (``-`` when none)."""
    parts = []
    for a in t.get("alternatives", []):
        m = a["stack_mass_g"]
        got = "passes" if a["passed"] else "fails"
        parts.append(f"{a['springs']} × {a['family']}: {got}"
                     + ("" if m is None else f", stack {m:.1f} g"))  # fmt: skip
    return "; ".join(parts) or "-"


SEARCH_HEADERS = ["stack (Nm/°)", "objective cost (%)", "ΔE/stride (J, time-weighted)", "family",
                  "mass (g)", "⌀ (mm)", "thickness (mm)", "SF", "Goodman", "Miner 1e7",
                  "verdict", "the other family"]  # fmt: skip


def curve_rows(j: Mapping[str, Any]) -> Rows:
    """The objective per stack stiffness and whether walking tracking holds."""
    return [
        [c["stiffness_nm_per_deg"], c["objective_w"], c["walking_delay_pct_cycle"],
         c["walking_angle_rms_error_deg"], c["meets_tracking"]]
        for c in j["stiffness"]["curve"]
    ]  # fmt: skip


def load_rows(j: Mapping[str, Any]) -> Rows:
    """Per speed: peak torque per spring, rainflow cycles per stride, field-test keys."""
    out = []
    for v, ld in j["load"].items():
        m = j["field_test"][v]
        row = [v, ld["peak_torque_per_spring_nm"], ld["cycles_per_stride"]]
        out.append([*row, m["energy_per_stride_j"], m["angle_rms_error_deg"], m["delay_pct_cycle"]])
    return out


def mass_text(j: Mapping[str, Any]) -> str:
    """The mass against the ideal limit and the aim, with the number that decides it."""
    m = j["mass"]
    stack = m["stack_mass_g"]
    head = "no spring met every criterion" if stack is None else f"stack {stack:.1f} g"
    head += f" (loads at {m['at_stack_nm_per_deg']:g} Nm/°)"
    verdict = (
        "the physics forbids the aim at these loads"
        if m["physics_forbids_aim"]
        else "the aim is within the physics"
    )
    least = m.get("least_feasible_stack_nm_per_deg")
    tail = (
        f" The searches' lowest stress per degree ({m['lowest_stress_per_deg_mpa']:.0f} MPa/°) "
        f"meets every criterion only from a stack of {least:.1f} Nm/°."
        if least is not None
        else ""
    )
    return (
        f"Mass: {head}; the ideal-bending limit of the stack is {m['ideal_stack_mass_g']:.1f} g "
        f"(stored energy {m['ideal_stored_energy_at_worst_j']:.2f} J per spring at the worst "
        f"torque, peak stress {m['ideal_allowed_peak_mpa']:.0f} MPa allowed); the aim is ≤ 2 × "
        f"the seed's stack = {m['aim_stack_mass_g']:.1f} g (seed spring "
        f"{m['seed_spring_mass_g']:.2f} g in our model): {verdict}.{tail}{_dedicated_text(m)}"
        + (f" Conclusion: {m['conclusion']}." if m.get("conclusion") else "")
    )


def _dedicated_text(m: Mapping[str, Any]) -> str:
    """The screened spring against the dedicated search's at the chosen stiffness."""
    d = m.get("dedicated_search")
    if not d:
        return ""
    ded = d["dedicated_spring_mass_g"]
    got = f"{ded:.1f} g ({d['dedicated_family']})" if d["dedicated_passed"] else "no pass"
    return (f" At {d['stack_nm_per_deg']:g} Nm/° the screened spring is "
            f"{d['screened_spring_mass_g']:.1f} g ({d['screened_family']}), the dedicated "
            f"search's {got}; built: the spring from the {d['kept']}.")  # fmt: skip


SCREEN_HEADERS = ["stack (Nm/°)", "spring target (Nm/°)", "worst T/spring (Nm)",
                  "allowed peak (MPa)", "shapes passing", "best margin inside", "axial needed (mm)",
                  "lightest passing (g)", "torsion bar (g, FEA)"]  # fmt: skip


def screen_rows(j: Mapping[str, Any]) -> Rows:
    """The pre-screen: per screened stack stiffness, the solved shapes passing there and the
    torsion bar its FEA sized there (stack mass, None: no bar passes)."""
    bars = {x["stack_nm_per_deg"]: x.get("torsion_stack_mass_g")
            for x in j["mass"].get("by_stiffness", [])}  # fmt: skip
    return [
        [x["stack_nm_per_deg"], x["target_k_nm_per_deg"], x["worst_torque_nm"],
         x["allowed_peak_mpa"], x["passing"], x["best_margin_inside"], x["axial_needed_mm"],
         _v(x["lightest"], "mass_g"), bars.get(x["stack_nm_per_deg"])]
        for x in j["stiffness_search"].get("screen", [])
    ]  # fmt: skip


def bound_text(j: Mapping[str, Any]) -> str:
    """The material's energy bound at the energy optimum (issue 22's "number that proves it")."""
    b = j.get("energy_bound_at_optimum")
    if not b:
        return ""
    y, f = b["yield"], b["fatigue"]
    return (
        f"Energy bound at the energy optimum ({b['stack_nm_per_deg']:g} Nm/°): each spring "
        f"stores {b['stored_energy_per_spring_j']:.2f} J at the worst torque "
        f"({b['worst_torque_per_spring_nm']:.1f} Nm), the stack {b['stored_energy_stack_j']:.1f} J;"
        f" a beam in pure bending holds σ²/(6E) = {y['energy_density_j_per_cm3']:.2f} J/cm³ at "
        f"the yield limit ({y['allowed_peak_mpa']:.0f} MPa) and {f['energy_density_j_per_cm3']:.2f}"
        f" J/cm³ at the fatigue limit ({f['allowed_peak_mpa']:.0f} MPa): at least "
        f"{f['min_stack_volume_cm3']:.1f} cm³ ({f['min_stack_mass_g']:.0f} g) of steel, against "
        f"{b['envelope_volume_cm3']:.0f} cm³ in the envelope "
        f"({f['envelope_over_min_volume']:.1f}×)."
    )


def add_sea_section(report: Report, j: Mapping[str, Any], bar_figure: str | None = None) -> None:
    """Add the section of a ``design.json`` (:func:`anklegait.design.sea.design_json`);
    ``bar_figure``: the chosen torsion bar's drawing, saved next to the page."""
    sec = report.section("SEA: the stack to machine, in the loop it runs in")
    st, ss = j["stiffness"], j["stiffness_search"]
    sec.text(
        f"Objective: {st['objective']}; energy optimum {st['energy_optimal_nm_per_deg']:g} Nm/° "
        f"(tracking targets met: {st['meets_tracking']}); the seed's "
        f"{st['seed']['stiffness_nm_per_deg']:g} Nm/° is "
        f"{st['seed']['excess_over_optimum_pct']:+.1f} % on the objective (rank "
        f"{st['seed']['rank_of'][0]} of {st['seed']['rank_of'][1]}, tracking met: "
        f"{st['seed']['meets_tracking']})."
    )
    e = j["envelope"]
    sec.text(
        f"Envelope: outer diameter ≤ {e['max_outer_diameter_mm']:g} mm, stack ≤ "
        f"{e['max_stack_axial_mm']:g} mm on the axis, plates {e['min_plate_mm']:g}-"
        f"{e['max_plate_mm']:g} mm. Stiffness search: {ss['rule']}. {ss['message']}."
    )
    if not ss["passed"]:
        sec.warning(j["no_spring_passes"])
    sec.table(["", "this design", "seed (3 × Table 3)"], design_rows(j), "Ours and the seed's")
    if bar_figure:
        sec.figure(bar_figure, "The torsion bar to machine: axial section (mm), von Mises at the "
                   "worst torque; + marks the peak (the fillet)")  # fmt: skip
    sec.table(SEARCH_HEADERS, search_rows(j), "Stiffness search: every try")
    if screen_rows(j):
        sec.table(SCREEN_HEADERS, screen_rows(j), "Pre-screen: the solved shapes at each stiffness")
    if bound_text(j):
        sec.text(bound_text(j))
    sp = j.get("spring")
    if sp is not None and sp.get("life_strides") is not None:
        sec.text(f"Life: Miner's damage {sp['miner_damage_1e7']:.3g} at 1e7 strides, i.e. "
                 f"{sp['life_strides']:.3g} strides to damage 1 (S-N curve below).")  # fmt: skip
    sec.table(
        ["stack (Nm/°)", "objective (W)", "walking delay (% cycle)", "walking angle RMS (°)",
         "tracking met"], curve_rows(j), "Stiffness curve",
    )  # fmt: skip
    sec.table(
        ["speed (m/s)", "peak T per spring (Nm)", "cycles / stride", "energy / stride (J)",
         "angle RMS (°)", "delay (% cycle)"], load_rows(j),
        f"In the loop at {j['field_test_stack_nm_per_deg']:.2f} Nm/° ({j['field_test_basis']})",
    )  # fmt: skip
    sec.text(mass_text(j))
    sn = j["sn_curve"]
    sec.text(f"S-N data: {sn['name']} ({sn['source']}); b = {sn['exponent']:.3f}.")
    if j.get("spring") is not None and not j["spring"]["verdict"].get("meets_all", False):
        sec.warning("The chosen spring fails a criterion in its built loop.")

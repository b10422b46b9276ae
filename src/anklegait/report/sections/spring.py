"""The spring's report section and tables: the seed's study, the design to build beside the
seed's L16 choice, the stack, the mass against the ideal-bending limit and the 3-D check.

Computation lives in :mod:`anklegait.spring` (the demo's study and its settings in
:mod:`anklegait.demo.spring`); this module only turns its results into tables, text and
figures (for the demo's HTML report, the CLI's printed tables and ``tables.md``).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import asdict
from pathlib import Path
from typing import TYPE_CHECKING, Any

from anklegait.report import Report, Section
from anklegait.spring.families import HAIRPIN, SPIRAL
from anklegait.spring.search import FeasibilityResult
from anklegait.spring.study import StudyResult

if TYPE_CHECKING:
    from anklegait.demo.spring import SpringResult

Table = tuple[str, list[str], list[list[Any]]]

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
SPIRAL_HEADER = [
    "N",
    "sweep (°)",
    "w root/mid/outer",
    "q",
    "H",
    "h",
    "ring",
    "fillet",
    "⌀ (mm)",
    "plate (mm)",
    "mass (g)",
    "VM (MPa)",
    "SF",
    "Goodman (worse)",
    "utilisation",
]


def _r(x: float, nd: int = 2) -> float:
    return round(float(x), nd)


# --------------------------------------------------------------------------- study tables
def study_tables(res: StudyResult) -> list[Table]:
    """Single factor, statistics, the L16 runs, the chosen design beside the L16 choice and the
    seed's Table 3, the stack and the mass against the ideal-bending limit."""
    from anklegait.spring.study import FACTOR_LABELS, FACTORS

    sf = [
        [
            FACTOR_LABELS[r["factor"]],
            r["level"],
            r["stiffness_nm_per_deg"],
            r["max_von_mises_mpa"],
            r["safety_factor"],
        ]
        for r in res.single_factor
    ]
    st = [
        [
            s["factor"],
            s["n"],
            s["shapiro_stiffness_p"],
            s["shapiro_stress_p"],
            s["pearson_r_stiffness"],
            s["pearson_p_stiffness"],
            s["spearman_rho_stress"],
            s["spearman_p_stress"],
        ]
        for s in res.statistics
    ]
    oa = [
        [
            i + 1,
            *[r["params"][f] for f in FACTORS],
            r["stiffness_nm_per_deg"],
            r["max_von_mises_mpa"],
        ]
        for i, r in enumerate(res.orthogonal_array)
    ]
    tables: list[Table] = [
        (
            "single-factor experiment",
            ["factor", "level (mm)", "k (Nm/°)", "max VM (MPa)", "SF"],
            sf,
        ),
        (
            "statistics (Shapiro–Wilk p, Pearson for stiffness, Spearman for stress)",
            ["factor", "n", "SW p (k)", "SW p (VM)", "Pearson r", "p", "Spearman ρ", "p"],
            st,
        ),
        (
            "L16 orthogonal array",
            ["run", "R_outer", "T_inner", "L", "d", "k (Nm/°)", "max VM (MPa)"],
            oa,
        ),
        (
            "the design to build beside the seed's L16 method and Table 3",
            ["quantity", "seed Table 3 (reported)", "our model of Table 3", "L16 choice", "chosen"],
            comparison_rows(res),
        ),
    ]
    if res.stack and res.chosen:
        tables.append(("stack of the chosen spring", ["quantity", "value"], stack_rows(res)))
    tables.append(
        (
            "mass against the ideal-bending limit (T²/2k stored at σ²/6E per volume)",
            ["design", "mass (g)", "ideal mass (g)", "utilisation", "peak VM (MPa)"],
            utilisation_rows(res),
        )
    )
    if res.solid_check and "failed" not in res.solid_check:
        tables.append(("3-D check of the chosen design", ["quantity", "value"], solid_rows(res)))
    return tables


def comparison_rows(res: StudyResult) -> list[list[Any]]:
    """Metrics of the seed's reported Table 3, our model of it, the L16 choice and the chosen
    design (at 20 Nm; the chosen design's geometry is in its own table)."""
    from anklegait.spring.params import SEED_TABLE3

    ch, l16, ours = res.chosen, res.l16_choice, res.seed_table3.our_model
    rep = res.seed_table3.reported
    fat = res.fatigue
    seed_fat = fat.seed_table3_reported
    dash = "–"
    rows: list[list[Any]] = [
        ["family", "hairpin?", "hairpin", "hairpin", ch["family"] if ch else dash],
        [
            "plate (mm)",
            dash,
            SEED_TABLE3.thickness_mm,
            l16["params"]["thickness_mm"],
            _r(ch["params"]["thickness_mm"]) if ch else dash,
        ],
        [
            "stiffness (Nm/°)",
            rep["stiffness_nm_per_deg"],
            _r(ours["stiffness_nm_per_deg"]),
            _r(l16["stiffness_nm_per_deg"]),
            _r(ch["stiffness_nm_per_deg"]) if ch else dash,
        ],
        [
            f"max von Mises at {res.settings.torque_nm:g} Nm (MPa)",
            rep["max_von_mises_mpa"],
            round(ours["max_von_mises_mpa"]),
            round(l16["max_von_mises_mpa"]),
            round(ch["max_von_mises_mpa"]) if ch else dash,
        ],
        [
            "safety factor (yield 1900 MPa)",
            _r(1900.0 / rep["max_von_mises_mpa"]),
            _r(ours["safety_factor"]),
            _r(l16["safety_factor"]),
            _r(ch["safety_factor"]) if ch else dash,
        ],
        [
            "Goodman 0-to-peak",
            _r(seed_fat["goodman_factor_pulsating"]),
            dash,
            _r(fat.l16_choice["goodman_factor_pulsating"]),
            _r(ch["goodman_factor_pulsating"]) if ch else dash,
        ],
        [
            "fully reversed (S_e / σ)",
            _r(seed_fat["reversed_factor"]),
            dash,
            _r(fat.l16_choice["reversed_factor"]),
            _r(ch["goodman_factor_reversed"]) if ch else dash,
        ],
        [
            "mass (g)",
            dash,
            dash,
            dash,
            _r(ch["mass_g"], 1) if ch else dash,
        ],
        [
            "outer diameter (mm)",
            dash,
            _r(2 * SEED_TABLE3.outer_radius_mm, 1),
            _r(2 * SEED_TABLE3.outer_radius_mm, 1),
            _r(ch["outer_diameter_mm"], 1) if ch else dash,
        ],
        [
            "meets every criterion",
            dash,
            dash,
            f"no: {l16['failure']}",
            (
                ("yes" if ch["meets_all"] else f"no: {chosen_failure(ch)}")
                if ch
                else "no design found"
            ),
        ],
    ]
    return rows


def chosen_failure(ch: dict[str, Any]) -> str:
    """Which criteria the chosen design misses (when none meets them all)."""
    names = {
        "meets_stiffness": "stiffness",
        "meets_safety": "safety factor",
        "meets_goodman": "Goodman",
        "meets_envelope": "envelope",
    }
    return ", ".join(v for k, v in names.items() if not ch.get(k, True)) or "none"


def chosen_geometry_rows(ch: dict[str, Any]) -> list[list[Any]]:
    """The chosen design's parameters (mm, count, degrees) as rows."""
    return [[k, _r(v, 3) if isinstance(v, float) else v] for k, v in ch["params"].items()]


def stack_rows(res: StudyResult) -> list[list[Any]]:
    """Springs in the stack, its stiffness, mass, length and how the torque is shared."""
    st = res.stack
    return [
        ["springs (stiffness per spring 7.5 Nm/° ± 5 %)", st["springs"]],
        ["stack stiffness (Nm/°), target ≈ 20", _r(st["total_nm_per_deg"])],
        ["stack mass (g)", _r(st["stack_mass_g"], 1)],
        ["stack length (plates, mm)", _r(st["stack_axial_mm"], 1)],
        ["torque share per spring", _r(st["torque_share"], 3)],
        [
            f"per-spring torque / peak VM at {st['sea_torque_nm']:g} Nm of SEA torque",
            f"{st['per_spring_torque_at_sea_torque_nm']:.2f} Nm / "
            f"{st['per_spring_stress_at_sea_torque_mpa']:.0f} MPa",
        ],
        [
            "SEA torque at which a spring reaches SF 1.5 or Goodman 1 (Nm)",
            _r(st["sea_torque_limit_nm"], 1),
        ],
    ]


def utilisation_rows(res: StudyResult) -> list[list[Any]]:
    """Every verified search design and the chosen one: mass against the ideal limit."""
    rows: list[list[Any]] = []
    for s in res.searches:
        for v in s.verification:
            if "failed" in v:
                continue
            rows.append(
                [
                    f"{s.family} (verified)",
                    _r(v["mass_g"], 1),
                    _r(v["ideal_mass_g"], 1),
                    _r(v["utilisation"], 3),
                    round(v["max_von_mises_at_target_mpa"]),
                ]
            )
    ch = res.chosen
    if ch:
        rows.append(
            [
                "chosen (confirmed)",
                _r(ch["mass_g"], 1),
                _r(ch["ideal_mass_g"], 1),
                _r(ch["utilisation"], 3),
                round(ch["max_von_mises_mpa"]),
            ]
        )
    return rows


def solid_rows(res: StudyResult) -> list[list[Any]]:
    """The 3-D against the plane-stress model of the chosen design, on the same triangles."""
    s = res.solid_check
    assert s is not None
    rows: list[list[Any]] = [
        ["plates in the chosen spring (one is modelled)", s.get("plates", 1)],
        [
            "mesh (mm) / tetrahedral layers per half plate",
            f"{s['mesh_mm']:.3g} / {s['layers_half_thickness']}",
        ],
        ["DOFs 2-D / 3-D", f"{s['dofs_2d']} / {s['dofs_3d']}"],
        [
            "stiffness 2-D / 3-D (Nm/°)",
            f"{s['stiffness_2d_nm_per_deg']:.3f} / {s['stiffness_3d_nm_per_deg']:.3f}",
        ],
        ["stiffness ratio 3-D / 2-D", _r(s["stiffness_ratio_3d_2d"], 4)],
        [
            "peak VM 2-D / 3-D (MPa)",
            f"{s['max_von_mises_2d_mpa']:.0f} / {s['max_von_mises_3d_mpa']:.0f}",
        ],
        ["peak stress ratio 3-D / 2-D", _r(s["stress_ratio_3d_2d"], 4)],
        ["seconds 2-D / 3-D", f"{s['seconds_2d']:.1f} / {s['seconds_3d']:.1f}"],
    ]
    c = s.get("chosen_3d")
    if c:
        rows += [
            [
                "chosen design with the 3-D ratios: k (Nm/°) / peak VM (MPa)",
                f"{c['stiffness_nm_per_deg']:.3f} / {c['max_von_mises_mpa']:.0f}",
            ],
            [
                "... safety factor / Goodman 0-to-peak / fully reversed",
                f"{c['safety_factor']:.2f} / {c['goodman_factor_pulsating']:.2f} / "
                f"{c['goodman_factor_reversed']:.2f}",
            ],
            ["... meets every criterion in 3-D", "yes" if c["meets_all"] else "no"],
            [
                "... plate that meets the stress criteria in 3-D (mm) / k (Nm/°) / mass (g)",
                f"{c['plate_meeting_stress_mm']:.2f} / "
                f"{c['stiffness_at_that_plate_nm_per_deg']:.3f} / {c['mass_at_that_plate_g']:.1f}",
            ],
        ]
    return rows


def summary_lines(res: StudyResult) -> list[str]:
    """Plain sentences: the chosen design, the stack, the fatigue verdicts."""
    from anklegait.spring.criteria import fatigue_verdict

    ch = res.chosen
    crit = asdict(res.criteria) if res.criteria is not None else {}
    out = []
    if crit:
        out.append(
            f"Criteria: {crit['target_k_nm_per_deg']} Nm/° "
            f"± {100 * crit['stiffness_tolerance']:.0f} %"
            f" per spring at {crit['torque_nm']:.4g} Nm{_shared(crit)}, safety factor ≥ "
            f"{crit['min_safety_factor']}"
            f" against yield, Goodman ≥ 1 at 10^7 cycles ({crit['fatigue_cases']} load cases), "
            f"outer diameter ≤ {crit['max_outer_diameter_mm']:g} mm (design stress "
            f"{crit['design_allowable_mpa']:.0f} MPa; ideal-bending mass there "
            f"{crit['ideal_mass_at_allowable_g']:.1f} g)."
        )
    if ch:
        verdict = "meets every criterion" if ch["meets_all"] else f"misses: {chosen_failure(ch)}"
        out.append(
            f"Chosen: a {ch['family']} spring of {ch['mass_g']:.1f} g on a "
            f"{ch['params']['thickness_mm']:.2f} mm plate, ⌀ {ch['outer_diameter_mm']:.1f} mm: "
            f"{ch['stiffness_nm_per_deg']:.2f} Nm/°, {ch['max_von_mises_mpa']:.0f} MPa at "
            f"{crit.get('torque_nm', 20.0):.4g} Nm, "
            f"SF {ch['safety_factor']:.2f}, Goodman {ch['goodman_factor']:.2f} (worse case); "
            f"{verdict}."
        )
        out += basis_sentence(ch)
        st = res.stack
        out.append(
            f"Stack: {st['springs']} springs give {st['total_nm_per_deg']:.1f} Nm/° "
            f"(target ≈ {st['target_nm_per_deg']:g}), {st['stack_mass_g']:.0f} g; each carries "
            f"{st['torque_share']:.2f} of the SEA torque."
        )
        assert res.fatigue.chosen is not None
        out.append(fatigue_verdict(res.fatigue.chosen, "The chosen design"))
        out.append(solid_sentence(res.solid_check))
    else:
        out.append("No searched design could be verified; see the search tables.")
    l16 = res.l16_choice
    out.append(
        f"The seed's L16 method chooses R_outer {l16['params']['r_outer_mm']}, T_inner "
        f"{l16['params']['t_inner_mm']}, L {l16['params']['l_mm']}, d {l16['params']['d_mm']}: "
        f"{l16['stiffness_nm_per_deg']:.2f} Nm/° at {l16['max_von_mises_mpa']:.0f} MPa; it fails: "
        f"{l16['failure']}."
    )
    out.append(fatigue_verdict(res.fatigue.seed_table3_reported, "The seed's reported design"))
    return out


def _shared(crit: dict[str, Any]) -> str:
    """On the per-stack reading, e.g. " (the SEA's 20 Nm shared by 3 springs)"; else empty."""
    if crit.get("torque_per") != "stack":
        return ""
    return f" (the SEA's {crit['sea_torque_nm']:g} Nm shared by {crit['stack_springs']} springs)"


def basis_sentence(ch: dict[str, Any]) -> list[str]:
    """Whether the chosen design was judged in plane stress or with the 3-D correction."""
    first = ch.get("plane_stress_choice")
    if first:
        return [
            f"Plane stress alone chose this geometry on a {first['params']['thickness_mm']:.2f} mm "
            f"plate ({first['mass_g']:.1f} g); with the 3-D check's correction it missed a "
            f"criterion, so the study thickened the plate to {ch['params']['thickness_mm']:.2f} "
            "mm, checked again in 3-D: "
            + {
                True: "it meets every criterion.",
                None: "that check failed (see the 3-D check).",
            }.get(ch.get("meets_all_3d"), "it still misses one.")
        ]
    if "meets_all_3d" not in ch:
        return []
    if ch["meets_all_3d"]:
        return ["It also meets every criterion with the 3-D check's correction."]
    return [
        "With the 3-D check's correction it misses a criterion, and no thicker plate fixes "
        "that inside the stiffness window, so this choice rests on plane stress alone (see the "
        "3-D check)."
    ]


def solid_sentence(sc: dict[str, Any] | None) -> str:
    """One sentence on the 3-D check of the chosen design (or why there is none)."""
    if not sc:
        return "3-D check: not run (--no-solid)."
    if "failed" in sc:
        return f"3-D check: failed ({sc['failed']})."
    c = sc["chosen_3d"]
    return (
        f"3-D check ({sc['mesh_mm']:.3g} mm mesh, {sc['layers_half_thickness']} "
        f"layer{'' if sc['layers_half_thickness'] == 1 else 's'} per half "
        f"plate, {sc['dofs_3d']} DOFs): solid tetrahedra are {sc['stiffness_difference_pct']:+.1f} "
        f"% stiffer and read {sc['stress_difference_pct']:+.1f} % peak stress against plane "
        f"stress; with these corrections the chosen design has {c['stiffness_nm_per_deg']:.2f} "
        f"Nm/° and {c['max_von_mises_mpa']:.0f} MPa (fully reversed Goodman "
        f"{c['goodman_factor_reversed']:.2f}): "
        + (
            "it still meets every criterion."
            if c["meets_all"]
            else f"it misses a criterion; a {c['plate_meeting_stress_mm']:.2f} mm plate "
            f"({c['mass_at_that_plate_g']:.1f} g, {c['stiffness_at_that_plate_nm_per_deg']:.2f} "
            "Nm/°) meets the stress criteria in 3-D"
            + (
                " and the stiffness window."
                if c["meets_stiffness_at_that_plate"]
                else " but not the stiffness window."
            )
        )
    )


def markdown(tables: Sequence[Table], lines: Sequence[str]) -> str:
    """Tables and sentences as Markdown (``tables.md``)."""
    out = []
    for title, header, rows in tables:
        out.append(f"### {title}\n")
        out.append("| " + " | ".join(header) + " |")
        out.append("|" + "---|" * len(header))
        for row in rows:
            out.append(
                "| "
                + " | ".join(f"{v:.4g}" if isinstance(v, float) else str(v) for v in row)
                + " |"
            )
        out.append("")
    out += [f"- {line}" for line in lines]
    return "\n".join(out) + "\n"


def write_tables_md(res: StudyResult, out: Path) -> Path:
    """``tables.md`` of a study next to its ``study.json``."""
    path = out / "tables.md"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(markdown(study_tables(res), summary_lines(res)), encoding="utf-8")
    return path


# ------------------------------------------------------------------------ search tables
def front_row(r: dict[str, Any]) -> list[Any]:
    """One hairpin design as a table row (geometry in mm, values at the target stiffness)."""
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


def spiral_row(r: dict[str, Any]) -> list[Any]:
    """One spiral design on its built plate as a table row."""
    p = r["params"]
    return [
        p["n_arms"],
        round(p["sweep_deg"]),
        f"{p['root_width_mm']:.2f}/{p['mid_width_mm']:.2f}/{p['outer_root_width_mm']:.2f}",
        _r(p["taper_exponent"]),
        _r(p["window_mm"]),
        _r(p["bore_radius_mm"]),
        _r(p["ring_mm"]),
        _r(p["fillet_mm"]),
        _r(r["outer_diameter_mm"], 1),
        _r(r["plate_mm"]),
        _r(r["built_mass_g"], 1),
        round(r["built_max_von_mises_mpa"]),
        _r(r["built_safety_factor"]),
        _r(r["built_goodman_factor"]),
        _r(r["utilisation"], 3),
    ]


#: Header and row of a search table, by the family of its designs.
DESIGN_TABLES: dict[str, tuple[list[str], Callable[[dict[str, Any]], list[Any]]]] = {
    HAIRPIN.name: (FRONT_HEADER, front_row),
    SPIRAL.name: (SPIRAL_HEADER, spiral_row),
}


def _design_rows(rows: Sequence[dict[str, Any]]) -> tuple[list[str], list[list[Any]]]:
    family = rows[0].get("family", HAIRPIN.name) if rows else HAIRPIN.name
    header, row = DESIGN_TABLES[family]
    return header, [row(r) for r in rows]


def summary_rows(res: FeasibilityResult) -> list[Table]:
    """Printable tables of a search: counts, both Pareto fronts, the mesh verification and the
    verdict."""
    c, crit = asdict(res.counts), res.criteria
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
            v["meets_all"],
        ]
        for v in res.verification
        if "failed" not in v
    ]
    target = (
        f"at {crit.target_k_nm_per_deg} Nm/° and {crit.torque_nm} Nm "
        f"(allowed {crit.allowable_stress_mpa:.0f} MPa, Goodman "
        f"{crit.fatigue_allowable_peak_mpa:.0f} MPa)"
    )
    h_mass, r_mass = _design_rows(res.pareto_mass)
    h_dia, r_dia = _design_rows(res.pareto_diameter)
    return [
        ("search counts", ["what", "n"], counts),
        (f"Pareto front, stress vs mass {target}", h_mass, r_mass),
        (f"Pareto front, stress vs ⌀ {target}", h_dia, r_dia),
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
                "all criteria",
            ],
            ver,
        ),
        ("verdict", ["question", "answer"], [[k, v] for k, v in asdict(res.verdict).items()]),
    ]


# ----------------------------------------------------------------------- demo section
def add_spring_design_section(report: Report, result: SpringResult) -> None:
    """Add "SEA planar torsional spring (FEA)" to ``report`` for the demo's spring stage
    (:func:`anklegait.demo.spring.run_spring`): geometry, convergence, the seed's study, the
    chosen design beside the L16 choice, its stack and the mass against the ideal limit."""
    from anklegait.spring.draw import draw_spring
    from anklegait.spring.figures import single_factor_plot, stress_map
    from anklegait.spring.params import CONTROL
    from anklegait.spring.solve import DEFAULT_MESH_MM
    from anklegait.spring.study import FACTOR_LABELS

    res, st = result.study, result.settings
    sec = report.section("SEA planar torsional spring (FEA)")
    _intro(sec)
    draw_spring(CONTROL, report.path("spring_drawing.png"), "control design")
    sec.figure(
        "spring_drawing.png",
        "Our hairpin geometry with every seed parameter labelled (control design): check that "
        "the branches, U-turns and root fillets do not touch.",
    )
    rows = result.convergence
    sec.table(
        ["mesh (mm)", "DOFs", "k (Nm/°)", "Δk (%)", "max VM (MPa)", "ΔVM (%)", "s"],
        [[r[k] for k in list(rows[0])] for r in rows],
        caption=f"Mesh convergence (stiffness < 3 % at {result.converged_mm} mm).",
    )
    if not st.full:
        sec.warning(
            f"Reduced study for the demo: three levels per factor, the L16 array and a "
            f"{st.mesh_mm} mm mesh away from the roots (default {DEFAULT_MESH_MM} mm), and a "
            f"spiral search of {sum(st.search[:2])} designs started at the full search's "
            f"choice, and a 3-D check on a {st.solid_mesh_mm} mm mesh with {st.solid_layers} "
            "layer(s) per half plate. `anklegait spring study` (or `anklegait demo --full`) "
            "runs it all."
        )
    for title, header, table in study_tables(res):
        sec.table(header, table, caption=title)
    labelled = [{**r, "factor": FACTOR_LABELS[r["factor"]]} for r in res.single_factor]
    single_factor_plot(labelled, report.path("spring_single_factor.png"))
    sec.figure(
        "spring_single_factor.png",
        "Single-factor experiment: stiffness rises and peak stress falls with d; look for the "
        "monotone trends the seed's Pearson and Spearman tests report.",
    )
    ch = res.chosen
    if ch:
        sec.table(["parameter", "value"], chosen_geometry_rows(ch), caption="chosen design")
    if ch and result.chosen_solution is not None:
        stress_map(result.chosen_solution, report.path("spring_chosen_stress.png"))
        sec.figure(
            "spring_chosen_stress.png",
            "von Mises at 20 Nm, chosen design: the peak (cross) should sit in a root fillet or "
            "along the tapered arm, below the design stress.",
        )
    for line in summary_lines(res):
        sec.text(line)


def _intro(sec: Section) -> None:
    sec.text(
        "Two spring families of our own (the seed's figure is missing): the seed's parameters on "
        "hairpin pair arms, and tapered spiral arms. 2-D plane stress, P2 triangles "
        "(scikit-fem) on a gmsh mesh refined at the root fillets; bore fixed, uniform shear "
        "traction (the torque) on the outer edge; maraging steel 300."
    )

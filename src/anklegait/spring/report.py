"""Tables and files of a finished study (shared by the CLI and the demo report)."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

from anklegait.spring.params import SEED_TABLE3, SpringParams
from anklegait.spring.study import FACTOR_LABELS, FACTORS, fatigue_verdict

Table = tuple[str, list[str], list[list[Any]]]


def _clean(o: Any) -> Any:
    """NaN -> None recursively so the JSON is standard."""
    if isinstance(o, float) and math.isnan(o):
        return None
    if isinstance(o, dict):
        return {k: _clean(v) for k, v in o.items()}
    if isinstance(o, list | tuple):
        return [_clean(v) for v in o]
    return o


def study_tables(res: dict[str, Any]) -> list[Table]:
    """Single factor, statistics, the L16 runs, chosen vs Table 3, stack and fatigue."""
    sf = [
        [
            FACTOR_LABELS[r["factor"]],
            r["level"],
            r["stiffness_nm_per_deg"],
            r["max_von_mises_mpa"],
            r["safety_factor"],
        ]
        for r in res["single_factor"]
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
        for s in res["statistics"]
    ]
    oa = [
        [
            i + 1,
            *[r["params"][f] for f in FACTORS],
            r["stiffness_nm_per_deg"],
            r["max_von_mises_mpa"],
        ]
        for i, r in enumerate(res["orthogonal_array"]["runs"])
    ]
    return [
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
            "chosen design beside the seed's Table 3",
            ["quantity", "seed Table 3", "our model of Table 3", "our choice"],
            comparison_rows(res),
        ),
    ]


def comparison_rows(res: dict[str, Any]) -> list[list[Any]]:
    """Parameters and metrics: the seed's reported Table 3, our model of it, our choice."""
    ch, ours = res["chosen"], res["seed_table3"]["our_model"]
    seed = SEED_TABLE3.to_dict()
    rows: list[list[Any]] = []
    for key, label in [
        ("window_mm", "H (window)"),
        ("bore_radius_mm", "h (bore radius)"),
        ("ring_mm", "D (outer ring)"),
    ] + [(f, FACTOR_LABELS[f]) for f in FACTORS]:
        rows.append(
            [
                f"{label} (mm)",
                "n/a" if key == "d_mm" else seed[key],
                ours["params"][key],
                ch["params"][key],
            ]
        )
    rep = res["seed_table3"]["reported"]
    rows.append(
        [
            "stiffness (Nm/°)",
            rep["stiffness_nm_per_deg"],
            ours["stiffness_nm_per_deg"],
            ch["stiffness_nm_per_deg"],
        ]
    )
    rows.append(
        [
            f"max von Mises at {res['settings']['torque_nm']:g} Nm (MPa)",
            rep["max_von_mises_mpa"],
            ours["max_von_mises_mpa"],
            ch["max_von_mises_mpa"],
        ]
    )
    rows.append(
        [
            "safety factor (yield)",
            1900.0 / rep["max_von_mises_mpa"],
            ours["safety_factor"],
            ch["safety_factor"],
        ]
    )
    return rows


def summary_lines(res: dict[str, Any]) -> list[str]:
    """Plain sentences: the stack count and the fatigue verdicts."""
    st, fc = res["stack"], res["fatigue"]["chosen"]
    return [
        f"Stack: {st['springs']} springs of {res['chosen']['stiffness_nm_per_deg']:.2f} Nm/° give "
        f"{st['total_nm_per_deg']:.1f} Nm/° (target ≈ {st['target_nm_per_deg']:g} Nm/°).",
        fatigue_verdict(fc, "Our chosen design"),
        f"Scaling linearly, our chosen spring first yields at {fc['yield_torque_nm']:.1f} Nm and "
        f"reaches the 10^7-cycle Goodman limit at {fc['infinite_life_torque_nm']:.1f} Nm "
        "(0-to-peak) per spring.",
        fatigue_verdict(res["fatigue"]["seed_table3_reported"], "The seed's reported design"),
    ]


def _markdown(tables: list[Table], lines: list[str]) -> str:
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


def write_study_outputs(res: dict[str, Any], out: Path, pictures: bool = True) -> list[Path]:
    """study.json, tables.md and (optionally) the single-factor plot, drawing and stress map."""
    out.mkdir(parents=True, exist_ok=True)
    files = [out / "study.json", out / "tables.md"]
    files[0].write_text(json.dumps(_clean(res), indent=2), encoding="utf-8")
    files[1].write_text(_markdown(study_tables(res), summary_lines(res)), encoding="utf-8")
    if pictures:
        from anklegait.spring.draw import draw_spring
        from anklegait.spring.figures import single_factor_plot, stress_map
        from anklegait.spring.solve import evaluate

        labelled = [{**r, "factor": FACTOR_LABELS[r["factor"]]} for r in res["single_factor"]]
        files.append(single_factor_plot(labelled, out / "single_factor.png"))
        chosen = SpringParams(**res["chosen"]["params"])
        files.append(draw_spring(chosen, out / "chosen_drawing.png", "chosen design"))
        sol = evaluate(chosen, res["settings"]["mesh_mm"], res["settings"]["torque_nm"])
        files.append(stress_map(sol, out / "chosen_stress.png"))
    return files

"""The spring's section of the demo report (a reduced study so it runs in about a minute)."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

from anklegait.spring.convergence import converged_size, convergence_table
from anklegait.spring.draw import draw_spring
from anklegait.spring.figures import single_factor_plot, stress_map
from anklegait.spring.params import CONTROL, SpringParams
from anklegait.spring.report import study_tables, summary_lines
from anklegait.spring.solve import DEFAULT_MESH_MM, evaluate
from anklegait.spring.study import FACTOR_LABELS, StudySettings, run_study

#: The demo's study mesh: coarser than the default away from the roots (the root fillets keep
#: their 0.1 mm refinement), so stiffness is unchanged to < 0.1 % and stress to ~2 %.
DEMO_MESH_MM = 1.0
DEMO_SIZES_MM = (1.6, 1.0, 0.5)


def run_demo(report: Any, workdir: Path, backend: str = "process") -> dict[str, Any]:
    """Add the spring section to ``report``; return the study dict (also in ``workdir``)."""
    t0 = time.perf_counter()
    workdir.mkdir(parents=True, exist_ok=True)
    sec = report.section("SEA planar torsional spring (FEA)")
    sec.text(
        "Our own parametric geometry (the seed's figure is missing): inner ring, outer ring and "
        f"{CONTROL.n_arms} hairpin pair arms; plate {CONTROL.thickness_mm} mm, maraging steel "
        "300. 2-D plane stress, P2 triangles (scikit-fem) on a gmsh mesh refined at the root "
        "fillets; bore fixed, uniform shear traction (the torque) on the outer edge."
    )
    draw_spring(CONTROL, report.path("spring_drawing.png"), "control design")
    sec.figure("spring_drawing.png", "Geometry and parameters (control design).")
    rows = convergence_table(CONTROL, DEMO_SIZES_MM)
    sec.table(
        ["mesh (mm)", "DOFs", "k (Nm/°)", "Δk (%)", "max VM (MPa)", "ΔVM (%)", "s"],
        [
            [
                r["mesh_mm"],
                r["dofs"],
                r["stiffness_nm_per_deg"],
                r["stiffness_change_pct"],
                r["max_von_mises_mpa"],
                r["stress_change_pct"],
                r["seconds"],
            ]
            for r in rows
        ],
        caption=f"Mesh convergence (stiffness < 3 % at {converged_size(rows)} mm).",
    )
    control = evaluate(CONTROL, DEFAULT_MESH_MM)
    stress_map(control, report.path("spring_control_stress.png"))
    sec.figure("spring_control_stress.png", "von Mises at 20 Nm, control design.")
    res = run_study(StudySettings(mesh_mm=DEMO_MESH_MM, backend=backend))
    sec.warning(
        f"Reduced study for the demo: the full factor levels and L16 array, but a "
        f"{DEMO_MESH_MM} mm mesh away from the roots (default {DEFAULT_MESH_MM} mm); "
        "`anklegait spring study` runs it at the default mesh."
    )
    for title, header, table in study_tables(res):
        sec.table(header, table, caption=title)
    labelled = [{**r, "factor": FACTOR_LABELS[r["factor"]]} for r in res["single_factor"]]
    single_factor_plot(labelled, report.path("spring_single_factor.png"))
    sec.figure("spring_single_factor.png", "Single-factor experiment.")
    chosen = evaluate(SpringParams(**res["chosen"]["params"]), DEFAULT_MESH_MM)
    stress_map(chosen, report.path("spring_chosen_stress.png"))
    sec.figure("spring_chosen_stress.png", "von Mises at 20 Nm, chosen design (cf. Fig. 4d).")
    for line in summary_lines(res):
        sec.text(line)
    from anklegait.spring.feasibility import add_demo_section

    res["feasibility_example"] = add_demo_section(sec)
    res["demo_seconds"] = time.perf_counter() - t0
    from anklegait.spring.report import write_study_outputs

    write_study_outputs(res, workdir, pictures=False)
    return res

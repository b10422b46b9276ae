"""``anklegait sea design``: the SEA spring stack for a prosthesis and a person, in one flow."""

from __future__ import annotations

import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

import typer
from rich.console import Console

from anklegait.cli._common import fail, print_table, write_json
from anklegait.design.loads import PLACEMENTS
from anklegait.errors import AnkleGaitError

if TYPE_CHECKING:
    from anklegait.report import Report

app = typer.Typer(help="The series elastic actuator as one design.", no_args_is_help=True)
console = Console()


def _floats(text: str | None, flag: str) -> tuple[float, ...] | None:
    if text is None:
        return None
    try:
        return tuple(float(x) for x in text.split(",") if x.strip())
    except ValueError as exc:
        raise typer.BadParameter(f"{flag}: comma-separated numbers, got {text!r}") from exc


@app.command("design")
def design(
    out: Path = typer.Option(..., "--out", help="Folder for design.json and the report."),
    speeds: str = typer.Option("1.2,3.2,3.9", "--speeds", help="Speeds (m/s), comma-separated."),
    body_mass: float = typer.Option(75.0, "--body-mass", help="Body mass (kg)."),
    springs: int = typer.Option(
        3,
        "--springs",
        help="Planar springs in the stack (one torsion bar replaces the whole stack when it is "
        "the lighter passing one; --no-torsion keeps the stack).",
    ),
    placement: str = typer.Option(
        "ankle",
        "--placement",
        help=f"Where the stack sits: one of {', '.join(PLACEMENTS)} "
        "(ankle: after the belt, as simulated; motor: before the belt).",
    ),
    time_share: str | None = typer.Option(
        None, "--time-share", help="Time share per speed (default 85 % walking)."
    ),
    cycles: int = typer.Option(30, "--cycles", help="Gait cycles per field test."),
    seed: int = typer.Option(1, "--seed", help="Seed of the trials and the spring search."),
    controller: str = typer.Option(
        "cascade",
        "--controller",
        help="The field test's controller: cascade (SEA torque loop, default) | pid (the "
        "seed's) | pid-ff | impedance.",
    ),
    samples: int = typer.Option(24, "--samples", help="Spring search: LHS designs per family."),
    refine: int = typer.Option(8, "--refine", help="Spring search: refinement designs per family."),
    workers: int = typer.Option(1, "--workers", help="Processes for the FEA (1: serial)."),
    max_tries: int | None = typer.Option(
        None, "--max-tries", help="Stiffnesses of the sweep the spring search may try (all)."
    ),
    refine_steps: int = typer.Option(
        3, "--refine-steps", help="Bisections of the sweep where the pre-screen's verdict flips."
    ),
    dedicated: bool = typer.Option(
        True,
        "--dedicated/--no-dedicated",
        help="After the stiffness is chosen, a spring search of its own load case (kept when "
        "lighter).",
    ),
    dedicated_samples: int = typer.Option(
        12, "--dedicated-samples", help="Dedicated search: LHS designs per family."
    ),
    dedicated_refine: int = typer.Option(
        12, "--dedicated-refine", help="Dedicated search: refinement designs per family."
    ),
    levers_fea: bool = typer.Option(
        False,
        "--levers-fea",
        help="The levers (the other placement; the screen's lightest stiffness) with the FEA "
        "and the loop (minutes).",
    ),
    torsion: bool = typer.Option(
        True,
        "--torsion/--no-torsion",
        help="Also size one hollow torsion bar (axisymmetric FEA) in place of the stack at each "
        "stiffness; the lighter passing stack is built.",
    ),
    mass_aim: bool = typer.Option(
        True,
        "--mass-aim/--no-mass-aim",
        help="Go on past the first passing stiffness to the first whose stack weighs at most 2 × "
        "the seed's stack (--no-mass-aim: the first passing, the least energy).",
    ),
    max_outer_diameter_mm: float = typer.Option(
        60.0, "--max-outer-diameter-mm", help="Envelope: spring outer diameter (mm)."
    ),
    max_stack_axial_mm: float = typer.Option(
        60.0, "--max-stack-axial-mm", help="Envelope: the whole stack on the ankle axis (mm)."
    ),
) -> None:
    """Stiffness, load spectrum, spring (the planar families in 3-D, one torsion bar) and the
    loop with the built stack."""
    from anklegait.design.criteria import SpringEnvelope
    from anklegait.design.sea import SeaDesignSettings, run_sea_design
    from anklegait.design.spring_choice import SpringBudget
    from anklegait.report import Report
    from anklegait.report.sections.sea import (
        SEARCH_HEADERS,
        add_sea_section,
        bound_text,
        design_rows,
        load_rows,
        mass_text,
        search_rows,
    )

    t0 = time.perf_counter()
    try:
        v = _floats(speeds, "--speeds") or ()
        s = SeaDesignSettings(
            speeds_mps=v, body_mass_kg=body_mass, springs=springs, placement=placement,
            cycles=cycles, seed=seed, controller=controller,
            time_share=_floats(time_share, "--time-share"),
            budget=SpringBudget(n_samples=samples, n_refine=refine, seed=seed, workers=workers,
                                dedicated=dedicated, dedicated_samples=dedicated_samples,
                                dedicated_refine=dedicated_refine),
            envelope=SpringEnvelope(max_outer_diameter_mm=max_outer_diameter_mm,
                                    max_stack_axial_mm=max_stack_axial_mm),
            max_tries=max_tries, refine_steps=refine_steps, levers_fea=levers_fea,
            torsion=torsion, mass_aim=mass_aim,
        )  # fmt: skip
        d = run_sea_design(
            s, progress=lambda m: console.print(f"[{time.perf_counter() - t0:6.1f} s] {m}")
        )
    except AnkleGaitError as exc:
        fail(exc)
    j = d.to_json()
    write_json(out / "design.json", j)
    report = Report(out / "report", title="anklegait SEA design")
    add_sea_section(report, j, bar_figure=_draw_bar(report, j))
    report.write()
    ss = j["stiffness_search"]
    print_table(SEARCH_HEADERS, search_rows(j), "Stiffness search", console)
    print_table(["", "this design", "seed"], design_rows(j), "SEA design", console)
    print_table(["speed", "peak T/spring (Nm)", "cycles/stride", "E/stride (J)", "angle RMS",
                 "delay %"], load_rows(j),
                f"In the loop at {j['field_test_stack_nm_per_deg']:.2f} Nm/°", console)  # fmt: skip
    console.print(mass_text(j))
    console.print(bound_text(j))
    where = "after the belt, as simulated" if j["placement"] == "ankle" else "before the belt"
    console.print(f"Placement: {j['placement']} ({where}), {j['springs']} springs.")
    if ss["passed"]:
        sp = j["spring"]
        life = sp.get("life_strides")
        what = (f"a hollow torsion bar {sp['thickness_mm']:.1f} mm long (bore "
                f"⌀{2 * sp['params']['bore_radius_mm']:.1f} mm, splined heads)"
                if sp["family"] == "torsion" else
                f"{j['springs']} × {sp['family']} ({sp['plates']} plates of "
                f"{sp['thickness_mm'] / sp['plates']:.2f} mm each)")  # fmt: skip
        console.print(
            f"Machine {what}, "
            f"⌀ {sp['outer_diameter_mm']:.1f} mm: "
            f"life {'beyond the S-N reach' if life is None else f'{life:.3g} strides'} (Miner)."
        )
        cost = ss["energy_cost"]
        console.print(
            f"Energy optimum {ss['energy_optimal_nm_per_deg']:g} Nm/°; chosen "
            f"{ss['chosen_nm_per_deg']:g} Nm/°: +{cost['objective_pct']:.1f} % objective, "
            f"{cost['time_weighted_energy_per_stride_j']:+.2f} J/stride (time-weighted)."
        )
    else:
        console.print(f"[bold red]{j['no_spring_passes']}[/bold red]")
    console.print(f"design.json and report/ in {out} ({time.perf_counter() - t0:.0f} s)")


def _draw_bar(report: Report, j: dict[str, Any]) -> str | None:
    """The chosen torsion bar's drawing in the report (its file name; None: not a bar)."""
    sp = j.get("spring")
    if sp is None or sp["family"] != "torsion":
        return None
    from anklegait.spring.torsion import TorsionBarParams
    from anklegait.spring.torsion_draw import draw_torsion_bar

    v = sp["verdict"]
    torque = v["max_von_mises_at_peak_mpa"] / v["mpa_per_nm"]
    name = "torsion_bar.png"
    draw_torsion_bar(TorsionBarParams(**sp["params"]), torque, report.path(name),
                     f"torsion bar to machine: {sp['mass_g']:.1f} g, "
                     f"{sp['stiffness_nm_per_deg']:.0f} Nm/°")  # fmt: skip
    return name


def register(root: typer.Typer) -> None:
    """Add the ``sea`` group to the root app."""
    root.add_typer(app, name="sea")

"""``anklegait spring``: draw, evaluate, convergence and study of the SEA's torsional spring."""

from __future__ import annotations

import functools
import inspect
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import typer
from rich.console import Console
from rich.progress import Progress, SpinnerColumn, TextColumn, TimeElapsedColumn

from anklegait.cli._common import (
    backend_option,
    choice_option,
    json_option,
    print_table,
    seed_option,
    write_json,
)
from anklegait.errors import ParameterError
from anklegait.spring.criteria import TORQUE_PER
from anklegait.spring.families import FAMILIES, HAIRPIN, SpringFamily
from anklegait.spring.params import CONTROL, SpringParams
from anklegait.spring.solve import DEFAULT_MESH_MM, DEFAULT_TORQUE_NM

app = typer.Typer(
    help="Planar torsional spring of the SEA: parametric FEA (gmsh + scikit-fem).",
    no_args_is_help=True,
)
console = Console()

#: The geometry options every single-design command takes: (field, help); the flag is the
#: field name with dashes, the default the control design's value (:data:`CONTROL`).
GEOMETRY_OPTIONS: tuple[tuple[str, str], ...] = (
    ("r_outer_mm", "R_outer: U-turn outer radius (mm)."),
    ("t_inner_mm", "T_inner: inner ring thickness (mm)."),
    ("l_mm", "L: pair-arm centre-line length (mm)."),
    ("d_mm", "d: branch width (mm)."),
    ("window_mm", "H: arm window height (mm)."),
    ("bore_radius_mm", "h: bore radius (mm)."),
    ("ring_mm", "D: outer ring width (mm)."),
    ("n_arms", "Number of pair arms."),
    ("thickness_mm", "Plate thickness (mm)."),
    ("fillet_mm", "Root fillet radius (mm)."),
    ("root_mm", "Root width on the mid radius (mm)."),
)


def _geometry_parameters() -> list[inspect.Parameter]:
    """One keyword-only ``typer.Option`` per :data:`GEOMETRY_OPTIONS` entry (fresh each call)."""
    out = []
    for name, text in GEOMETRY_OPTIONS:
        default = getattr(CONTROL, name)
        flag = "--" + name.replace("_", "-")
        out.append(
            inspect.Parameter(
                name,
                inspect.Parameter.KEYWORD_ONLY,
                default=typer.Option(default, flag, help=text),
                annotation=type(default),
            )
        )
    return out


def geometry_options(func: Callable[..., None]) -> Callable[..., None]:
    """Give a command the spring-geometry options; it receives them as one validated
    ``params: SpringParams`` (an :class:`InvalidSpringError` names every bad field and ends
    as one ``error:`` line, see ``anklegait.cli``)."""
    sig = inspect.signature(func)
    own = [p for p in sig.parameters.values() if p.name != "params"]
    geometry = _geometry_parameters()
    names = [p.name for p in geometry]

    @functools.wraps(func)
    def command(**values: Any) -> None:
        geo = {name: values.pop(name) for name in names}
        func(params=SpringParams(**geo).validate(), **values)

    command.__signature__ = sig.replace(parameters=own + geometry)  # type: ignore[attr-defined]
    hints = {k: v for k, v in func.__annotations__.items() if k != "params"}
    command.__annotations__ = {**hints, **{p.name: p.annotation for p in geometry}}
    return command


@contextmanager
def _spinner(text: str) -> Iterator[Callable[[str], None]]:
    with Progress(
        SpinnerColumn(),
        TextColumn("{task.description}"),
        TimeElapsedColumn(),
        console=console,
        transient=True,
    ) as prog:
        task = prog.add_task(text, total=None)
        yield lambda msg: prog.update(task, description=msg)


@app.command()
@geometry_options
def draw(
    out: Path = typer.Option(Path("spring.png"), "--out", help="PNG to write."),
    params: SpringParams = CONTROL,
) -> None:
    """Draw the geometry with every parameter labelled."""
    from anklegait.spring.draw import draw_spring

    console.print(f"wrote {draw_spring(params, out)}")


@app.command()
@geometry_options
def evaluate(
    json_out: Path = json_option("the metrics"),
    stress_map: Path = typer.Option(None, "--stress-map", help="Also save a stress-map PNG."),
    mesh_mm: float = typer.Option(DEFAULT_MESH_MM, "--mesh-mm", help="Nominal mesh size (mm)."),
    torque_nm: float = typer.Option(
        DEFAULT_TORQUE_NM, "--torque-nm", help="Torque on the outer ring (Nm)."
    ),
    params: SpringParams = CONTROL,
) -> None:
    """Mesh, solve and post-process one design; print (and write) its metrics."""
    from anklegait.spring import solve

    with _spinner("meshing and solving"):
        sol = solve.evaluate(params, mesh_mm, torque_nm)
    r = sol.result.to_dict()
    print_table(["metric", "value"], [[k, v] for k, v in r.items()], "spring evaluation", console)
    if json_out is not None:
        write_json(json_out, {"params": params.to_dict(), **r})
        console.print(f"wrote {json_out}")
    if stress_map is not None:
        from anklegait.spring.figures import stress_map as draw_map

        console.print(f"wrote {draw_map(sol, stress_map)}")


@app.command()
@geometry_options
def convergence(
    sizes: str = typer.Option(
        "1.6,1.2,0.8,0.5,0.35", "--sizes", help="Mesh sizes (mm), coarse first."
    ),
    json_out: Path = json_option("the table"),
    torque_nm: float = typer.Option(DEFAULT_TORQUE_NM, "--torque-nm"),
    params: SpringParams = CONTROL,
) -> None:
    """Refine until the stiffness changes by < 3 % (the seed's criterion); print the table."""
    from anklegait.spring.convergence import converged_size, convergence_table

    size_list = [float(s) for s in sizes.split(",") if s.strip()]
    with _spinner(f"{len(size_list)} meshes"):
        rows = convergence_table(params, size_list, torque_nm)
    keys = list(rows[0])
    print_table(keys, [[r[k] for k in keys] for r in rows], "mesh convergence", console)
    size = converged_size(rows)
    console.print(f"stiffness converged (< 3 % change) at mesh_mm = {size}")
    if json_out is not None:
        write_json(json_out, {"params": params.to_dict(), "rows": rows, "converged_mesh_mm": size})


@app.command()
def study(
    out: Path = typer.Option(..., "--out", help="Directory for study.json, tables and pictures."),
    backend: str = backend_option(),
    workers: int = typer.Option(None, "--workers", help="Parallel workers (default: CPUs)."),
    mesh_mm: float = typer.Option(DEFAULT_MESH_MM, "--mesh-mm", help="Nominal mesh size (mm)."),
    torque_nm: float = typer.Option(DEFAULT_TORQUE_NM, "--torque-nm"),
    pictures: bool = typer.Option(True, "--pictures/--no-pictures"),
    solid: bool = typer.Option(
        True, "--solid/--no-solid", help="3-D (solid tetrahedra) check of the chosen design."
    ),
    solid_mesh_mm: float = typer.Option(
        None, "--solid-mesh-mm", help="In-plane mesh (mm) of the 3-D check (default 1.0)."
    ),
    solid_layers: int = typer.Option(
        None,
        "--solid-layers",
        help="Tetrahedral layers per half plate (default 2).",
    ),
    reduced: bool = typer.Option(
        False, "--reduced", help="The demo's reduced study (three levels, small search)."
    ),
    torque_per: str = choice_option(
        "--torque-per",
        TORQUE_PER,
        "spring",
        "Does every spring carry --torque-nm ('spring'), or does the stack share it ('stack': "
        "each spring is designed for --torque-nm / --stack-springs; the seed's L16 part stays "
        "at --torque-nm)?",
    ),
    stack_springs: int = typer.Option(
        3, "--stack-springs", min=1, help="Springs sharing the torque with --torque-per stack."
    ),
    ray_address: str = typer.Option(
        None, "--ray-address", help="Existing Ray cluster ('auto' or ray://host:port)."
    ),
) -> None:
    """The seed's study (single factor, statistics, L16), then a seeded search of both spring
    families for the lightest design meeting every criterion; its stack, fatigue and 3-D check."""
    from dataclasses import replace

    from anklegait.demo.spring import SpringSettings
    from anklegait.report.sections.spring import study_tables, summary_lines, write_tables_md
    from anklegait.spring.report import write_study_outputs
    from anklegait.spring.study import StudySettings, run_study

    if reduced:
        settings = replace(SpringSettings().study_settings(backend), workers=workers)
    else:
        settings = StudySettings(
            mesh_mm=mesh_mm, torque_nm=torque_nm, backend=backend, workers=workers
        )
    settings = replace(
        settings,
        solid_check=solid,
        ray_address=ray_address,
        torque_per=torque_per,
        stack_springs=stack_springs,
    )
    if solid_mesh_mm is not None:
        settings = replace(settings, solid_mesh_mm=solid_mesh_mm)
    if solid_layers is not None:
        settings = replace(settings, solid_layers=solid_layers)
    with _spinner("design study") as say:
        res = run_study(settings, progress=say)
        say("writing tables and pictures")
        files = write_study_outputs(res, out, pictures=pictures)
        files.append(write_tables_md(res, out))
    for title, header, rows in study_tables(res):
        print_table(header, rows, title, console)
    for line in summary_lines(res):
        console.print(line)
    console.print(f"wrote {', '.join(str(f) for f in files)}")


@app.command()
def solid(
    study_json: Path = typer.Option(
        ..., "--study", help="A study.json; its `chosen` design is checked in 3-D."
    ),
    json_out: Path = json_option("the 3-D check"),
    mesh_mm: float = typer.Option(0.7, "--mesh-mm", help="In-plane mesh (mm), straight triangles."),
    layers: int = typer.Option(2, "--layers", help="Tetrahedral layers per half plate."),
    torque_nm: float = typer.Option(DEFAULT_TORQUE_NM, "--torque-nm"),
) -> None:
    """3-D check (solid P2 tetrahedra, sparse LU) of a study's chosen design against the
    plane-stress model on the same triangles; prints the stiffness and peak-stress ratios."""
    import json

    from anklegait.errors import AnkleGaitError
    from anklegait.spring.study import StudySettings, solid_check

    need = {"params", "family", "stiffness_nm_per_deg", "max_von_mises_mpa"}
    try:
        chosen = json.loads(study_json.read_text()).get("chosen")
    except (OSError, ValueError, AttributeError) as exc:
        raise AnkleGaitError(f"{study_json}: not a readable study.json ({exc})") from exc
    if not isinstance(chosen, dict) or not need <= set(chosen):
        raise AnkleGaitError(f"{study_json}: chosen: needs a design with {sorted(need)}")
    settings = StudySettings(solid_mesh_mm=mesh_mm, solid_layers=layers, torque_nm=torque_nm)
    with _spinner("3-D check"):
        res = solid_check(chosen, settings)
    rows = [[k, v] for k, v in res.items() if not isinstance(v, dict)]
    rows += [[f"chosen_3d.{k}", v] for k, v in res["chosen_3d"].items()]
    print_table(["quantity", "value"], rows, "3-D check of the chosen design", console)
    if json_out is not None:
        write_json(json_out, res)
        console.print(f"wrote {json_out}")


@app.command()
def feasibility(
    json_out: Path = typer.Option(..., "--json", help="Write the search result as JSON here."),
    family: str = choice_option("--family", tuple(FAMILIES), HAIRPIN.name, "Design family."),
    fatigue_cases: str = choice_option(
        "--fatigue-cases",
        ("both", "pulsating"),
        "both",
        "Goodman load cases: both (0-to-peak and fully reversed) or 0-to-peak only.",
    ),
    min_safety_factor: float = typer.Option(1.5, "--min-safety-factor"),
    max_outer_diameter_mm: float = typer.Option(60.0, "--max-outer-diameter-mm"),
    target_k_nm_per_deg: float = typer.Option(7.5, "--target-k-nm-per-deg"),
    torque_nm: float = typer.Option(DEFAULT_TORQUE_NM, "--torque-nm", help="Torque (Nm)."),
    max_stress_fraction: float = typer.Option(
        0.5, "--max-stress-fraction", help="Allowed peak von Mises as a fraction of yield."
    ),
    samples: int = typer.Option(32, "--samples", help="Latin-hypercube designs."),
    refine: int = typer.Option(16, "--refine", help="Local-refinement designs."),
    verify: int = typer.Option(4, "--verify", help="Best designs re-run on --verify-mesh-mm."),
    mesh_mm: float = typer.Option(1.0, "--mesh-mm", help="Search mesh size (mm)."),
    verify_mesh_mm: float = typer.Option(0.35, "--verify-mesh-mm"),
    seed: int = seed_option("the sampling and the refinement"),
    backend: str = backend_option(),
    workers: int = typer.Option(None, "--workers", help="Parallel workers (default: CPUs)."),
    bound: list[str] = typer.Option(
        [],
        "--bound",
        help="Override one search-box bound of the family, NAME=LO:HI (repeatable), e.g. "
        "--bound n_arms=2:6 --bound sweep_deg=60:300 --bound taper_exponent=0.5:0.5.",
    ),
) -> None:
    """Search one design family (seeded): Pareto fronts, the seed's stress question and the
    lightest design meeting every criterion (``chosen``)."""
    from anklegait.report.sections.spring import summary_rows
    from anklegait.spring.families import get_family
    from anklegait.spring.search import run_feasibility
    from anklegait.spring.settings import FeasibilitySettings, FeasibilityTargets, SearchBudget

    try:
        targets = FeasibilityTargets(
            fatigue_cases=fatigue_cases,
            min_safety_factor=min_safety_factor,
            max_outer_diameter_mm=max_outer_diameter_mm,
            target_k_nm_per_deg=target_k_nm_per_deg,
            torque_nm=torque_nm,
            max_stress_fraction=max_stress_fraction,
        )
        budget = SearchBudget(
            n_samples=samples,
            n_refine=refine,
            n_verify=verify,
            mesh_mm=mesh_mm,
            verify_mesh_mm=verify_mesh_mm,
            seed=seed,
            backend=backend,
            workers=workers,
        )
        box = with_bounds(get_family(family), bound)
        settings = FeasibilitySettings(family=box, targets=targets, budget=budget)
    except ValueError as exc:
        raise typer.BadParameter(str(exc)) from exc
    with _spinner("feasibility search") as say:
        res = run_feasibility(settings, progress=say)
    for title, header, rows in summary_rows(res):
        print_table(header, rows, title, console)
    write_json(json_out, res.to_json())
    console.print(f"wrote {json_out}")


@app.command()
def rescreen(
    search_json: Path = typer.Option(..., "--search", help="A `spring feasibility` JSON."),
    torque_nm: float = typer.Option(
        DEFAULT_TORQUE_NM,
        "--torque-nm",
        help="Torque per spring (Nm); 20/3 reads the 20 Nm as the SEA torque of a 3-spring stack.",
    ),
    fatigue_cases: str = choice_option(
        "--fatigue-cases", ("both", "pulsating"), "both", "Goodman load cases."
    ),
    json_out: Path = json_option("the rescreen"),
) -> None:
    """Judge a finished search's designs again under another torque or fatigue case, by the
    exact linear scaling (no new solves; search-mesh values, not verified)."""
    import json

    from anklegait.errors import AnkleGaitError
    from anklegait.spring.families import get_family
    from anklegait.spring.search import rescreen as do_rescreen
    from anklegait.spring.settings import FeasibilityTargets

    try:
        result = json.loads(search_json.read_text())
        family = get_family(result["settings"]["family"]).name
        if not isinstance(result["designs"], list):
            raise TypeError("designs is not a list")
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise AnkleGaitError(f"{search_json}: not a feasibility JSON ({exc})") from exc
    targets = FeasibilityTargets(torque_nm=torque_nm, fatigue_cases=fatigue_cases)
    out = do_rescreen(result["designs"], family, targets)
    best = out.lightest_meets_all
    console.print(
        f"{out.meet_all} of {out.designs} designs meet every criterion at {torque_nm:.3g} "
        f"Nm per spring ({fatigue_cases})"
    )
    if best:
        console.print(
            f"lightest: {best['built_mass_g']:.1f} g on a {best['plate_mm']:.2f} mm plate, "
            f"{best['built_max_von_mises_mpa']:.0f} MPa, ⌀ {best['outer_diameter_mm']:.1f} mm, "
            f"{best['params']['n_arms']} arms (search mesh, not verified)"
        )
    if json_out is not None:
        write_json(json_out, out.to_json())
        console.print(f"wrote {json_out}")


def with_bounds(family: SpringFamily, overrides: list[str]) -> SpringFamily:
    """``family`` with box bounds overridden by ``NAME=LO:HI`` strings."""
    bounds: dict[str, tuple[float, float]] = {}
    for item in overrides:
        name, _, span = item.partition("=")
        lo, _, hi = span.partition(":")
        if name not in family.bounds:
            raise ParameterError(f"--bound {item}: {name!r} is not one of {sorted(family.bounds)}")
        try:
            lo_v, hi_v = float(lo), float(hi)
        except ValueError as exc:
            raise ParameterError(f"--bound {item}: expected NAME=LO:HI with numbers") from exc
        if hi_v < lo_v:
            raise ParameterError(f"--bound {item}: HI must be >= LO")
        bounds[name] = (lo_v, hi_v)
    return family.with_bounds(bounds)


def register(root: typer.Typer) -> None:
    """Add ``spring`` to the root app."""
    root.add_typer(app, name="spring")

"""``anklegait spring``: draw, evaluate, convergence and study of the SEA's torsional spring."""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import fields
from pathlib import Path
from typing import Any

import typer
from rich.console import Console
from rich.progress import Progress, SpinnerColumn, TextColumn, TimeElapsedColumn
from rich.table import Table

from anklegait.spring.params import CONTROL, SpringParams
from anklegait.spring.solve import DEFAULT_MESH_MM, DEFAULT_TORQUE_NM

app = typer.Typer(
    help="Planar torsional spring of the SEA: parametric FEA (gmsh + scikit-fem).",
    no_args_is_help=True,
)
console = Console()

_C = CONTROL
R_OUTER = typer.Option(_C.r_outer_mm, "--r-outer-mm", help="R_outer: U-turn outer radius (mm).")
T_INNER = typer.Option(_C.t_inner_mm, "--t-inner-mm", help="T_inner: inner ring thickness (mm).")
L_ARM = typer.Option(_C.l_mm, "--l-mm", help="L: pair-arm centre-line length (mm).")
D_BRANCH = typer.Option(_C.d_mm, "--d-mm", help="d: branch width (mm).")
WINDOW = typer.Option(_C.window_mm, "--window-mm", help="H: arm window height (mm).")
BORE = typer.Option(_C.bore_radius_mm, "--bore-radius-mm", help="h: bore radius (mm).")
RING = typer.Option(_C.ring_mm, "--ring-mm", help="D: outer ring width (mm).")
ARMS = typer.Option(_C.n_arms, "--n-arms", help="Number of pair arms.")
THICK = typer.Option(_C.thickness_mm, "--thickness-mm", help="Plate thickness (mm).")
FILLET = typer.Option(_C.fillet_mm, "--fillet-mm", help="Root fillet radius (mm).")
ROOT = typer.Option(_C.root_mm, "--root-mm", help="Root width on the mid radius (mm).")


_FIELDS = frozenset(f.name for f in fields(SpringParams))


def _params(values: dict[str, Any]) -> SpringParams:
    """Build (from the geometry options among ``values``) and validate; an
    :class:`InvalidSpringError` (every reason) ends as one ``error:`` line (``anklegait.cli``)."""
    p = SpringParams(**{k: v for k, v in values.items() if k in _FIELDS})
    return p.validate()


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


def _print_table(title: str, header: Sequence[str], rows: Sequence[Sequence[Any]]) -> None:
    table = Table(title=title)
    for h in header:
        table.add_column(h)
    for row in rows:
        table.add_row(*(f"{v:.4g}" if isinstance(v, float) else str(v) for v in row))
    console.print(table)


def _write_json(path: Path, data: Any) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(data, indent=2, default=_json_default), encoding="utf-8")


def _json_default(o: Any) -> Any:
    if isinstance(o, float) and math.isnan(o):
        return None
    return str(o)


@app.command()
def draw(
    out: Path = typer.Option(Path("spring.png"), "--out", help="PNG to write."),
    r_outer_mm: float = R_OUTER,
    t_inner_mm: float = T_INNER,
    l_mm: float = L_ARM,
    d_mm: float = D_BRANCH,
    window_mm: float = WINDOW,
    bore_radius_mm: float = BORE,
    ring_mm: float = RING,
    n_arms: int = ARMS,
    thickness_mm: float = THICK,
    fillet_mm: float = FILLET,
    root_mm: float = ROOT,
) -> None:
    """Draw the geometry with every parameter labelled."""
    from anklegait.spring.draw import draw_spring

    p = _params(locals())
    console.print(f"wrote {draw_spring(p, out)}")


@app.command()
def evaluate(
    json_out: Path = typer.Option(None, "--json", help="Write the metrics as JSON here."),
    stress_map: Path = typer.Option(None, "--stress-map", help="Also save a stress-map PNG."),
    mesh_mm: float = typer.Option(DEFAULT_MESH_MM, "--mesh-mm", help="Nominal mesh size (mm)."),
    torque_nm: float = typer.Option(
        DEFAULT_TORQUE_NM, "--torque-nm", help="Torque on the outer ring (Nm)."
    ),
    r_outer_mm: float = R_OUTER,
    t_inner_mm: float = T_INNER,
    l_mm: float = L_ARM,
    d_mm: float = D_BRANCH,
    window_mm: float = WINDOW,
    bore_radius_mm: float = BORE,
    ring_mm: float = RING,
    n_arms: int = ARMS,
    thickness_mm: float = THICK,
    fillet_mm: float = FILLET,
    root_mm: float = ROOT,
) -> None:
    """Mesh, solve and post-process one design; print (and write) its metrics."""
    from anklegait.spring import solve

    p = _params(locals())
    with _spinner("meshing and solving"):
        sol = solve.evaluate(p, mesh_mm, torque_nm)
    r = sol.result.to_dict()
    _print_table("spring evaluation", ["metric", "value"], [[k, v] for k, v in r.items()])
    if json_out is not None:
        _write_json(json_out, {"params": p.to_dict(), **r})
        console.print(f"wrote {json_out}")
    if stress_map is not None:
        from anklegait.spring.figures import stress_map as draw_map

        console.print(f"wrote {draw_map(sol, stress_map)}")


@app.command()
def convergence(
    sizes: str = typer.Option(
        "1.6,1.2,0.8,0.5,0.35", "--sizes", help="Mesh sizes (mm), coarse first."
    ),
    json_out: Path = typer.Option(None, "--json", help="Write the table as JSON here."),
    torque_nm: float = typer.Option(DEFAULT_TORQUE_NM, "--torque-nm"),
    r_outer_mm: float = R_OUTER,
    t_inner_mm: float = T_INNER,
    l_mm: float = L_ARM,
    d_mm: float = D_BRANCH,
    window_mm: float = WINDOW,
    bore_radius_mm: float = BORE,
    ring_mm: float = RING,
    n_arms: int = ARMS,
    thickness_mm: float = THICK,
    fillet_mm: float = FILLET,
    root_mm: float = ROOT,
) -> None:
    """Refine until the stiffness changes by < 3 % (the seed's criterion); print the table."""
    from anklegait.spring.convergence import converged_size, convergence_table

    p = _params(locals())
    size_list = [float(s) for s in sizes.split(",") if s.strip()]
    with _spinner(f"{len(size_list)} meshes"):
        rows = convergence_table(p, size_list, torque_nm)
    keys = list(rows[0])
    _print_table("mesh convergence", keys, [[r[k] for k in keys] for r in rows])
    size = converged_size(rows)
    console.print(f"stiffness converged (< 3 % change) at mesh_mm = {size}")
    if json_out is not None:
        _write_json(json_out, {"params": p.to_dict(), "rows": rows, "converged_mesh_mm": size})


@app.command()
def study(
    out: Path = typer.Option(..., "--out", help="Directory for study.json, tables and pictures."),
    backend: str = typer.Option("process", "--backend", help="process | ray | serial"),
    workers: int = typer.Option(None, "--workers", help="Parallel workers (default: CPUs)."),
    mesh_mm: float = typer.Option(DEFAULT_MESH_MM, "--mesh-mm", help="Nominal mesh size (mm)."),
    torque_nm: float = typer.Option(DEFAULT_TORQUE_NM, "--torque-nm"),
    pictures: bool = typer.Option(True, "--pictures/--no-pictures"),
    solid: bool = typer.Option(
        True, "--solid/--no-solid", help="3-D (solid tetrahedra) check of the chosen design."
    ),
    reduced: bool = typer.Option(
        False, "--reduced", help="The demo's reduced study (three levels, small search)."
    ),
    ray_address: str = typer.Option(
        None, "--ray-address", help="Existing Ray cluster ('auto' or ray://host:port)."
    ),
) -> None:
    """The seed's study (single factor, statistics, L16), then a seeded search of both spring
    families for the lightest design meeting every criterion; its stack, fatigue and 3-D check."""
    from dataclasses import replace

    from anklegait.report.sections.spring import (
        demo_study_settings,
        study_tables,
        summary_lines,
        write_tables_md,
    )
    from anklegait.spring.report import write_study_outputs
    from anklegait.spring.study import StudySettings, run_study

    if backend not in ("process", "ray", "serial"):
        raise typer.BadParameter(f"--backend must be process, ray or serial, got {backend!r}")
    if reduced:
        settings = replace(demo_study_settings(backend, full=False), workers=workers)
    else:
        settings = StudySettings(
            mesh_mm=mesh_mm, torque_nm=torque_nm, backend=backend, workers=workers
        )
    settings = replace(settings, solid_check=solid, ray_address=ray_address)
    with _spinner("design study") as say:
        res = run_study(settings, progress=say)
        say("writing tables and pictures")
        files = write_study_outputs(res, out, pictures=pictures)
        files.append(write_tables_md(res, out))
    for title, header, rows in study_tables(res):
        _print_table(title, header, rows)
    for line in summary_lines(res):
        console.print(line)
    console.print(f"wrote {', '.join(str(f) for f in files)}")


@app.command()
def feasibility(
    json_out: Path = typer.Option(..., "--json", help="Write the search result as JSON here."),
    family: str = typer.Option("hairpin", "--family", help="hairpin | spiral"),
    fatigue_cases: str = typer.Option(
        "both", "--fatigue-cases", help="both (0-to-peak and fully reversed) | pulsating"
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
    seed: int = typer.Option(0, "--seed", help="Seed of the sampling and the refinement."),
    backend: str = typer.Option("process", "--backend", help="process | ray | serial"),
    workers: int = typer.Option(None, "--workers", help="Parallel workers (default: CPUs)."),
) -> None:
    """Search one design family (seeded): Pareto fronts, the seed's stress question and the
    lightest design meeting every criterion (``chosen``)."""
    from anklegait.report.sections.spring import summary_rows
    from anklegait.spring.feasibility import FeasibilitySettings, run_feasibility

    if backend not in ("process", "ray", "serial"):
        raise typer.BadParameter(f"--backend must be process, ray or serial, got {backend!r}")
    try:
        settings = FeasibilitySettings(
            family=family,
            fatigue_cases=fatigue_cases,
            min_safety_factor=min_safety_factor,
            max_outer_diameter_mm=max_outer_diameter_mm,
            target_k_nm_per_deg=target_k_nm_per_deg,
            torque_nm=torque_nm,
            max_stress_fraction=max_stress_fraction,
            n_samples=samples,
            n_refine=refine,
            n_verify=verify,
            mesh_mm=mesh_mm,
            verify_mesh_mm=verify_mesh_mm,
            seed=seed,
            backend=backend,
            workers=workers,
        )
    except ValueError as exc:
        raise typer.BadParameter(str(exc)) from exc
    with _spinner("feasibility search") as say:
        res = run_feasibility(settings, progress=say)
    for title, header, rows in summary_rows(res):
        _print_table(title, header, rows)
    _write_json(json_out, res)
    console.print(f"wrote {json_out}")


def register(root: typer.Typer) -> None:
    """Add ``spring`` to the root app."""
    root.add_typer(app, name="spring")

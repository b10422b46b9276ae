"""``anklegait demo``: the whole pipeline on the built-in defaults, written as an HTML report."""

from __future__ import annotations

from pathlib import Path

import typer

from anklegait.parallel import BACKENDS


def demo(
    out: Path = typer.Option(Path("report"), "--out", help="Report folder (index.html, PNGs)."),
    real_data: Path = typer.Option(
        Path("../shared/data/opensim"),
        "--real-data",
        help="Folder with MANIFEST.tsv of real OpenSim recordings; skipped when absent.",
    ),
    seed: int = typer.Option(0, "--seed", help="Seed of every random source."),
    full: bool = typer.Option(
        False, "--full", help="The paper's full protocols (200 epochs, ...): much longer."
    ),
    models: bool = typer.Option(True, "--models/--no-models", help="Run gait recognition."),
    spring: bool = typer.Option(True, "--spring/--no-spring", help="Run the spring study."),
    backend: str = typer.Option("process", "--backend", help=f"One of {', '.join(BACKENDS)}."),
    prosthesis: bool = typer.Option(
        True, "--prosthesis/--no-prosthesis", help="Run the prosthesis simulation."
    ),
) -> None:
    """Run the whole pipeline on the built-in defaults and write an HTML report."""
    from anklegait.demo import DemoConfig, run_demo

    if backend not in BACKENDS:
        raise typer.BadParameter(f"--backend must be one of {BACKENDS}")
    result = run_demo(
        DemoConfig(out, real_data, seed, full, models, spring, backend, prosthesis=prosthesis)
    )
    typer.echo(
        f"wrote {result.index}  ("
        + ", ".join(f"{k} {v:.0f} s" for k, v in result.timings_s.items())
        + ")"
    )


def register(app: typer.Typer) -> None:
    """Add ``demo`` to the root app."""
    app.command("demo")(demo)

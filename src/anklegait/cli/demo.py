"""``anklegait demo``: the whole pipeline on the built-in defaults, written as an HTML report."""

from __future__ import annotations

from pathlib import Path

import typer

from anklegait.cli._common import backend_option, seed_option


def demo(
    out: Path = typer.Option(Path("report"), "--out", help="Report folder (index.html, PNGs)."),
    real_data: Path = typer.Option(
        Path("../shared/data/opensim"),
        "--real-data",
        help="Folder with MANIFEST.tsv of real OpenSim recordings; skipped when absent.",
    ),
    seed: int = seed_option(),
    full: bool = typer.Option(
        False, "--full", help="The paper's full protocols (200 epochs, ...): much longer."
    ),
    models: bool = typer.Option(True, "--models/--no-models", help="Run gait recognition."),
    spring: bool = typer.Option(True, "--spring/--no-spring", help="Run the spring study."),
    backend: str = backend_option(),
    tiny: bool = typer.Option(
        False, "--tiny", help="Smoke run of every stage (4 subjects, 2 epochs): seconds."
    ),
    screenshot: bool = typer.Option(
        True, "--screenshot/--no-screenshot", help="Save report/screenshot.png (Chromium)."
    ),
) -> None:
    """Run the whole pipeline on the built-in defaults and write an HTML report."""
    from anklegait.demo import DemoConfig, run_demo

    cfg = DemoConfig(out, real_data, seed, full, models, spring, backend, tiny, screenshot)
    result = run_demo(cfg)
    typer.echo(
        f"wrote {result.index}  ("
        + ", ".join(f"{k} {v:.0f} s" for k, v in result.timings_s.items())
        + ")"
    )


def register(app: typer.Typer) -> None:
    """Add ``demo`` to the root app."""
    app.command("demo")(demo)

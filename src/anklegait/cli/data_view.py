"""``anklegait data info`` and ``anklegait data plot``."""

from __future__ import annotations

from pathlib import Path

import typer
from rich.console import Console
from rich.table import Table

from anklegait.data.dataset import read_dataset
from anklegait.data.summary import summarize
from anklegait.report.sections.data import plot_phase, summary_rows


def info(directory: Path = typer.Argument(..., help="Dataset folder (Parquet files).")) -> None:
    """Print subjects, trials, speeds, samples, strides and the walk/run share."""
    ds = read_dataset(directory)
    table = Table(title=f"dataset {directory}")
    table.add_column("quantity")
    table.add_column("value")
    for name, value in summary_rows(summarize(ds)):
        table.add_row(name, value)
    Console().print(table)


def plot(
    directory: Path = typer.Argument(..., help="Dataset folder (Parquet files)."),
    out: Path = typer.Option(Path("phase.png"), "--out", help="PNG file to write."),
) -> None:
    """Draw shank and ankle angle against phase, one colour per speed (mean ± sd)."""
    ds = read_dataset(directory)
    path = plot_phase(ds, out, title=f"{directory}")
    typer.echo(f"wrote {path}")


def register(app: typer.Typer) -> None:
    """Add ``info`` and ``plot`` to the ``data`` app."""
    app.command("info")(info)
    app.command("plot")(plot)

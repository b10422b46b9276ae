"""``anklegait data template-holdout``: the synthetic cohort against people it never saw."""

from __future__ import annotations

from pathlib import Path

import typer
from rich.console import Console
from rich.table import Table

from anklegait.cli._common import write_json


def template_holdout(
    dataset: Path = typer.Argument(..., help="Imported real dataset folder."),
    template: list[Path] = typer.Option(
        [], "--template", help="Extra template JSON to score as well (repeatable)."
    ),
    seed: int = typer.Option(0, "--seed", help="Seed of the fits and synthetic cohorts."),
    json_out: Path | None = typer.Option(None, "--json", help="Write rows and summary here."),
) -> None:
    """Leave one real subject out: RMS (deg) from its mean curves to a cohort re-fitted on
    the others, to the other real subjects' mean curves, and to any --template."""
    from anklegait.data.dataset import read_dataset
    from anklegait.data.synth.holdout import holdout_rows, summarize_holdout
    from anklegait.data.synth.template import load_template

    extra = {p.stem: load_template(p) for p in template}
    rows = holdout_rows(read_dataset(dataset), extra, seed=seed)
    summary = summarize_holdout(rows)
    keys = sorted({k for v in summary.values() for k in v}, key=lambda k: (k != "all", k))
    table = Table("source", *keys, title="RMS over phase to the held-out subject (deg)")
    for src, vals in summary.items():
        table.add_row(src, *(f"{vals.get(k, float('nan')):.2f}" for k in keys))
    Console().print(table)
    if json_out is not None:
        write_json(json_out, {"summary": summary, "rows": rows}, indent=1)


def register(app: typer.Typer) -> None:
    """Add the command to ``anklegait data``."""
    app.command("template-holdout")(template_holdout)

"""``anklegait data ...``: inspect, plot, import and synthesise gait datasets."""

from __future__ import annotations

import typer

from anklegait.cli import data_holdout, data_import, data_kinetics, data_synth, data_view

app = typer.Typer(
    help="Gait datasets: info, plot, import-opensim, synth, fit-template, template-holdout, "
    "ankle-moment.",
    no_args_is_help=True,
)

data_view.register(app)
data_import.register(app)
data_synth.register(app)
data_holdout.register(app)
data_kinetics.register(app)

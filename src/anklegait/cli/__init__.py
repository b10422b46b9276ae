"""The ``anklegait`` command line. Each capability adds its own sub-command module."""

from __future__ import annotations

import typer

from anklegait import __version__

app = typer.Typer(
    name="anklegait",
    help="Gait recognition, control and SEA spring design for a powered ankle prosthesis.",
    no_args_is_help=True,
    add_completion=False,
)


def _version(value: bool) -> None:
    if value:
        typer.echo(f"anklegait {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: bool = typer.Option(
        False, "--version", callback=_version, is_eager=True, help="Print the version and exit."
    ),
) -> None:
    """anklegait command line."""


def _register() -> None:
    from anklegait.cli import data as data_cli
    from anklegait.cli import demo as demo_cli
    from anklegait.cli import export as export_cli
    from anklegait.cli import hardware as hardware_cli
    from anklegait.cli import models as models_cli
    from anklegait.cli import runtime as runtime_cli
    from anklegait.cli import sim as sim_cli
    from anklegait.cli import spring as spring_cli

    app.add_typer(data_cli.app, name="data")
    demo_cli.register(app)
    export_cli.register(app)
    models_cli.register(app)
    runtime_cli.register(app)
    spring_cli.register(app)
    hardware_cli.register(app)
    sim_cli.register(app)


_register()


def main() -> None:
    """Console-script entry point."""
    app()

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

    app.add_typer(data_cli.app, name="data")
    demo_cli.register(app)
    for optional in ("models", "spring"):
        try:
            module = __import__(f"anklegait.cli.{optional}", fromlist=["register"])
        except ModuleNotFoundError as exc:  # pragma: no cover - only while a module is absent
            if exc.name != f"anklegait.cli.{optional}":
                raise
            continue
        module.register(app)


_register()


def main() -> None:
    """Console-script entry point."""
    app()

"""Pieces every command module shares: JSON output, rich tables, the seed and backend options.

Options are built by functions (a fresh ``typer.Option`` per command) so each command can say
what its seed seeds.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NoReturn

import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from anklegait import _json
from anklegait.parallel import BACKENDS

MODEL_HELP = "'default' is the model shipped with the package (anklegait.models.pretrained)."


def model_path(value: Path | None) -> Path | None:
    """``--model`` callback: the name ``default`` is the shipped model folder."""
    from anklegait.models.pretrained import resolve_model

    return None if value is None else resolve_model(value)


def seed_option(what: str = "every random source") -> Any:
    """``--seed`` (default 0) with a help text naming what it seeds."""
    return typer.Option(0, "--seed", help=f"Seed of {what}.")


def choice_option(flag: str, choices: Sequence[str], default: str, help: str) -> Any:
    """An option that accepts only ``choices``; anything else is a usage error naming
    ``flag`` and the choices (one ``error:`` line at the command line)."""
    names = tuple(choices)

    def check(value: str) -> str:
        if value not in names:
            raise typer.BadParameter(f"{value!r} is not one of {', '.join(names)}")
        return value

    return typer.Option(default, flag, callback=check, help=f"{help} One of: {', '.join(names)}.")


#: ``--stage2`` choices (``runtime.normative.STAGE2_CHOICES``; kept here so that --help does
#: not import the runtime).
STAGE2_CHOICES: tuple[str, ...] = ("network", "normative")


def stage2_option() -> Any:
    """``--stage2 network|normative`` (default network): where the ankle comes from."""
    return choice_option(
        "--stage2",
        STAGE2_CHOICES,
        "network",
        "Where the ankle angle and velocity come from: network (the trained stage 2, the "
        "default) or normative (the model folder's normative.json, the training people's "
        "mean curves read at the network's phase and speed; health, phase and speed stay "
        "the network's; docs/models.md).",
    )


def require_stage2_table(model: Any, stage2: str, path: Path | None) -> None:
    """With ``--stage2 normative``, refuse a model without a normative table: the error
    names the file and the command that writes it."""
    if stage2 != "normative" or model.normative is not None:
        return
    from anklegait.runtime.normative import NORMATIVE_FILE, NormativeTableError, missing_message

    if path is None or Path(path).is_dir():
        where: Any = Path(path or ".") / NORMATIVE_FILE
    else:
        where = f"{path} (a runtime model file without a table; use the model folder)"
    raise NormativeTableError(missing_message(where))


def backend_option(default: str = "process") -> Any:
    """``--backend``: where independent jobs run, one of :data:`anklegait.parallel.BACKENDS`."""
    return choice_option("--backend", BACKENDS, default, "Where independent jobs run.")


def json_option(what: str = "the results") -> Any:
    """``--json PATH``: where to write ``what`` as JSON (optional)."""
    return typer.Option(None, "--json", help=f"Write {what} as JSON here.")


def write_json(path: Path, obj: Any, indent: int = 2) -> Path:
    """Write ``obj`` as indented JSON, creating the folder (:func:`anklegait._json.write_json`)."""
    return _json.write_json(path, obj, indent)


def cell_text(value: Any) -> str:
    """A table cell: floats with four significant digits, None as "n/a"."""
    if value is None:
        return "n/a"
    if isinstance(value, float):
        return f"{value:.4g}"
    return str(value)


def print_table(
    header: Sequence[str],
    rows: Sequence[Sequence[Any]],
    title: str = "",
    console: Console | None = None,
) -> None:
    """Print a rich table: first column left-aligned, the others right-aligned; text in
    square brackets ("[95 % CI]") is printed, not read as rich markup."""
    table = Table(title=escape(title) if title else None)
    for i, h in enumerate(header):
        table.add_column(escape(h), justify="left" if i == 0 else "right")
    for row in rows:
        table.add_row(*[escape(cell_text(v)) for v in row])
    (console or Console()).print(table)


def debugging() -> bool:
    """True when ``--debug`` or ``ANKLEGAIT_DEBUG=1`` asks for tracebacks."""
    return os.environ.get("ANKLEGAIT_DEBUG", "") not in ("", "0")


#: The exit status of every command on bad input (a file, field or option at fault), as
#: click gives a usage error; a missing optional extra exits 1.
BAD_INPUT = 2


def fail(exc: BaseException, code: int = BAD_INPUT) -> NoReturn:
    """End the command on ``exc``: one ``error: <what>`` line on stderr and exit ``code``
    (2: bad input); with ``--debug`` / ``ANKLEGAIT_DEBUG=1`` re-raise it for the traceback."""
    if debugging():
        raise exc
    typer.echo(f"error: {exc}", err=True)
    raise typer.Exit(code) from exc

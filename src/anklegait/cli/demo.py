"""``anklegait demo``: the whole pipeline on the built-in defaults, written as an HTML report."""

from __future__ import annotations

import typer


def register(app: typer.Typer) -> None:
    """Add ``demo`` to the root app."""

"""``anklegait data info`` and ``anklegait data plot``."""

from __future__ import annotations

import typer


def register(app: typer.Typer) -> None:
    """Add ``info`` and ``plot`` to the ``data`` app."""

"""Placeholder: commands registered by this module are added as they are built."""

from __future__ import annotations

import typer


def register(app: typer.Typer) -> None:
    """Add this module's commands to the data app."""

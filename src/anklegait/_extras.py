"""Import helpers for optional heavy dependencies (the package's extras)."""

from __future__ import annotations

import importlib
from types import ModuleType

from anklegait.errors import AnkleGaitError


class MissingExtraError(AnkleGaitError, ImportError):
    """An optional dependency is not installed; the message names the pip command."""


def require(module: str, extra: str) -> ModuleType:
    """Import ``module``, or raise :class:`MissingExtraError` naming the pip command."""
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        raise MissingExtraError(
            f"'{module}' is needed for this feature but is not installed; "
            f"install it with: pip install 'anklegait[{extra}]'"
        ) from exc

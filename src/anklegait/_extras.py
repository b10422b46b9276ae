"""Import helpers for optional heavy dependencies (the package's extras).

``pip install anklegait`` brings numpy, scipy, pandas and friends: data, the streaming
runtime, control, the prosthesis simulation, the hardware loop and the spring's pure parts.
torch (training, personalisation, the torch estimators) is the ``train`` extra; a command
that needs it calls :func:`require_torch` first, so a missing torch is one ``error:`` line
naming ``pip install 'anklegait[train]'``.
"""

from __future__ import annotations

import importlib
from types import ModuleType
from typing import Any

from anklegait.errors import AnkleGaitError

#: The extra that brings torch.
TORCH_EXTRA = "train"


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


def missing_torch(feature: str) -> MissingExtraError:
    """The error of ``feature`` (e.g. ``"anklegait train"``) when torch is not installed."""
    return MissingExtraError(
        f"{feature} needs torch, which is not installed; "
        f"install it with: pip install 'anklegait[{TORCH_EXTRA}]'"
    )


def is_torch_import_error(exc: BaseException) -> bool:
    """True when ``exc`` is the ImportError of torch (or one of its modules) missing."""
    name = getattr(exc, "name", None) or ""
    return isinstance(exc, ImportError) and (name == "torch" or name.startswith("torch."))


def lazy_export(package: str, exports: dict[str, str], name: str) -> Any:
    """The attribute ``name`` of a package's lazy API (PEP 562 ``__getattr__``): imported
    from ``exports[name]`` on first use. A torch-backed name without torch raises
    :class:`MissingExtraError` naming the ``train`` extra."""
    module = exports.get(name)
    if module is None:
        raise AttributeError(f"module {package!r} has no attribute {name!r}")
    try:
        return getattr(importlib.import_module(module), name)
    except ImportError as exc:
        if is_torch_import_error(exc):
            raise missing_torch(f"{package}.{name}") from exc
        raise


def require_torch(feature: str = "this feature") -> ModuleType:
    """Import torch, or raise :class:`MissingExtraError` naming the ``train`` extra."""
    try:
        return importlib.import_module("torch")
    except ImportError as exc:
        raise missing_torch(feature) from exc

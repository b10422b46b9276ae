"""The one JSON writer of the package: indented UTF-8, numpy values as numbers.

Model folders, dataset sidecars, demo summaries, the export's report, the runtime model's
metadata, the tick log's header and summary chunks and the ``--json`` output of the command
line all go through :func:`write_json` or :func:`dumps`, so they read back the same way.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np


def json_default(value: Any) -> Any:
    """JSON form of what :mod:`json` cannot write: numpy scalars and arrays as numbers and
    lists, a dataclass with a ``to_json()`` method (the package's typed results) as what it
    returns, other dataclasses as dicts, sets as sorted lists, anything else (paths) as
    text."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        to_json = getattr(value, "to_json", None)
        return to_json() if callable(to_json) else dataclasses.asdict(value)
    if isinstance(value, set | frozenset):
        return sorted(value, key=str)
    return str(value)


def dumps(obj: Any, indent: int | None = 2) -> str:
    """``obj`` as strict JSON text (see :func:`json_default`): a NaN or infinite number is
    written as ``null``, never as the bare ``NaN``/``Infinity`` that JSON does not have."""
    try:
        return json.dumps(obj, indent=indent, default=json_default, allow_nan=False)
    except ValueError as exc:
        if "JSON compliant" not in str(exc):
            raise  # a circular reference, not a number
    plain = json.loads(json.dumps(obj, default=json_default))  # numpy and dataclasses gone
    return json.dumps(_finite_or_null(plain), indent=indent, allow_nan=False)


def _finite_or_null(value: Any) -> Any:
    """``value`` with every non-finite float replaced by None (lists and dicts walked)."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, list):
        return [_finite_or_null(v) for v in value]
    if isinstance(value, dict):
        return {k: _finite_or_null(v) for k, v in value.items()}
    return value


def write_json(path: str | Path, obj: Any, indent: int | None = 2) -> Path:
    """Write ``obj`` to ``path`` as JSON (its folder created); return the path.

    The text goes to a temporary name beside ``path`` and is renamed over it when complete,
    so a reader (or a crash) never sees half a file, and a value that cannot be written
    leaves the old file as it was.
    """
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    text = dumps(obj, indent)
    tmp = out.with_name(f".{out.name}.{os.getpid()}.tmp")
    try:
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, out)
    finally:
        tmp.unlink(missing_ok=True)
    return out


def read_json_object(
    path: str | Path | None,
    default: tuple[str, str],
    error: type[Exception],
) -> tuple[dict[str, Any], str]:
    """Read a JSON object from ``path`` or, when ``path`` is None, from the packaged
    resource ``default = (package, file name)``; return it and its name for messages.

    Every failure (unreadable file, invalid JSON, not an object) raises ``error`` with a
    message that starts with the file's name.
    """
    if path is None:
        package, name = default
        where = f"{package}/{name}"
        text = resources.files(package).joinpath(name).read_text(encoding="utf-8")
    else:
        where = str(path)
        try:
            text = Path(path).read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            raise error(f"{where}: cannot read ({exc})") from exc
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise error(f"{where}: invalid JSON ({exc})") from exc
    if not isinstance(data, dict):
        raise error(f"{where}: expected a JSON object")
    return data, where

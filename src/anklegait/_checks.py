"""Validation of a settings dataclass's numeric fields: the one "finite and > 0" loop.

Every validated constant of the package (drive-train components, PID gains, safety limits,
protocol ranges) checks its fields through :func:`check_positive`, so a bad value always
gives the same message, naming the class and the field: ``SafetyConfig.max_rate_dps: must
be finite and > 0, got -1.0``; by default a :class:`~anklegait.errors.ParameterError` (a
``ValueError`` too), so the command line prints it as one ``error:`` line.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import fields

from anklegait.errors import ParameterError


def check_positive(
    obj: object,
    names: Iterable[str] | None = None,
    *,
    allow_zero: Iterable[str] = (),
    error: type[Exception] = ParameterError,
    numbers_only: bool = False,
) -> None:
    """Raise ``error`` when a field of the dataclass ``obj`` is not finite and > 0 (>= 0
    for the fields in ``allow_zero``). ``names``: the fields to check (default: every int
    or float field; booleans never count). A checked field that is not a number is skipped
    (an optional ``None``), or refused with ``numbers_only``."""
    zero_ok = set(allow_zero)
    if names is None:
        names = [f.name for f in fields(obj)]  # type: ignore[arg-type]
    for name in names:
        value = getattr(obj, name)
        if isinstance(value, bool) or not isinstance(value, int | float):
            if numbers_only:
                raise error(f"{type(obj).__name__}.{name}: must be a number, got {value!r}")
            continue
        ok = value >= 0 if name in zero_ok else value > 0
        if not (ok and math.isfinite(value)):
            bound = ">= 0" if name in zero_ok else "> 0"
            raise error(f"{type(obj).__name__}.{name}: must be finite and {bound}, got {value}")

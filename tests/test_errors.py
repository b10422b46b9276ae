"""The error hierarchy: every error a bad input can raise is an ``AnkleGaitError`` (one
``error:`` line on the command line), and a bad parameter stays a ``ValueError`` too."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from anklegait.errors import AnkleGaitError, ParameterError

PKG = Path(__file__).resolve().parents[1] / "src" / "anklegait"


def _bare_raises(name: str) -> list[str]:
    """``file:line`` of every ``raise <name>(...)`` in the package."""
    out = []
    for path in sorted(PKG.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Raise) and isinstance(node.exc, ast.Call):
                f = node.exc.func
                if isinstance(f, ast.Name) and f.id == name:
                    out.append(f"{path.relative_to(PKG)}:{node.lineno}")
    return out


def test_no_bare_value_error_is_raised() -> None:
    assert _bare_raises("ValueError") == []


def test_a_parameter_error_is_both() -> None:
    with pytest.raises(ValueError, match="folds"):
        raise ParameterError("folds must be >= 2, got 1")
    assert issubclass(ParameterError, AnkleGaitError)


def test_a_library_parameter_error_reaches_the_caller_as_both() -> None:
    import pandas as pd

    from anklegait.evaluation.cv import make_folds

    with pytest.raises(AnkleGaitError, match="folds must be >= 2"):
        make_folds(pd.DataFrame(), 1)


def test_the_shared_field_check_raises_a_parameter_error() -> None:
    """``check_positive`` (every validated constant's check) raises the package's error by
    default, not a bare ``ValueError``, which the scan above cannot see (it is a variable)."""
    from anklegait.hardware.safety import SafetyConfig

    with pytest.raises(ParameterError, match=r"SafetyConfig\.max_rate_dps"):
        SafetyConfig(max_rate_dps=-1.0)

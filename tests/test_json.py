"""The package's one JSON writer: numpy values as numbers, folders created."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from anklegait._json import write_json


@dataclass(frozen=True)
class _Point:
    x_m: float
    y_m: float


def test_numpy_dataclasses_sets_and_paths_are_written_as_json(tmp_path: Path) -> None:
    obj = {
        "n": np.int64(3),
        "rmse": np.float32(0.5),
        "curve": np.arange(3.0),
        "at": _Point(1.0, 2.0),
        "tags": {"b", "a"},
        "where": tmp_path,
    }
    out = write_json(tmp_path / "new" / "deep" / "x.json", obj)
    back = json.loads(out.read_text(encoding="utf-8"))
    assert back == {
        "n": 3,
        "rmse": 0.5,
        "curve": [0.0, 1.0, 2.0],
        "at": {"x_m": 1.0, "y_m": 2.0},
        "tags": ["a", "b"],
        "where": str(tmp_path),
    }
    assert isinstance(back["n"], int) and out.read_text().startswith("{\n  ")


@dataclass(frozen=True)
class _Typed:
    """A typed result: written as its to_json(), not field by field."""

    rows: dict[str, float]

    def to_json(self) -> dict[str, object]:
        return {"labelled": self.rows, "n": len(self.rows)}


def test_a_dataclass_with_to_json_is_written_as_that(tmp_path: Path) -> None:
    out = write_json(tmp_path / "t.json", {"result": _Typed({"a": np.float64(1.5)})})
    assert json.loads(out.read_text()) == {"result": {"labelled": {"a": 1.5}, "n": 1}}


def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path: Path) -> None:

    path = write_json(tmp_path / "out.json", {"a": 1})
    circular: dict[str, object] = {}
    circular["self"] = circular
    with pytest.raises(ValueError):
        write_json(path, circular)
    assert json.loads(path.read_text()) == {"a": 1}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.json"]


def test_what_is_written_is_strict_json(tmp_path: Path) -> None:
    """Issue 25: NaN and infinity are not JSON; they are written as null."""

    def strict(text: str) -> object:
        def refuse(name: str) -> None:
            raise ValueError(f"not JSON: {name}")

        return json.loads(text, parse_constant=refuse)

    obj = {"a": float("nan"), "b": [1.5, float("inf")], "c": np.array([np.nan, 2.0]), "d": "x"}
    path = write_json(tmp_path / "o.json", obj)
    assert strict(path.read_text()) == {"a": None, "b": [1.5, None], "c": [None, 2.0], "d": "x"}
    assert strict(write_json(tmp_path / "f.json", {"a": 1.0}).read_text()) == {"a": 1.0}

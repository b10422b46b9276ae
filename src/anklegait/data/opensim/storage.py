"""Reading OpenSim ``.mot``/``.sto`` tables (IK coordinates, ground reaction forces).

Two header dialects are understood:

- the old SIMM motion header (``name``, ``datacolumns N``, ``datarows N``, ``range a b``,
  no ``inDegrees`` key: angles are in degrees);
- the OpenSim Storage header (``key=value`` lines such as ``nRows=``, ``nColumns=``,
  ``inDegrees=yes|no``).

Both end with a line ``endheader`` followed by a line of column names (the first is
``time``) and whitespace-separated numbers. Extra columns (e.g. marker ``*_tx/_ty/_tz``)
are kept; the caller picks the ones it knows.
"""

from __future__ import annotations

import io
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from anklegait.data.schema import DataFormatError

Array = NDArray[np.float64]
Dialect = Literal["simm", "storage"]

_YES = {"yes", "true", "1"}
_NO = {"no", "false", "0"}
#: Unit words accepted in a ``units=`` header key (S.I. only: m, s, N, rad or deg).
_SI_UNITS = {"si", "s.i.", "s.i. units", "meters", "m", "n", "newtons"}


@dataclass(frozen=True)
class Storage:
    """A parsed table: ``time_s`` (N,), ``values`` (N, C) for ``columns`` (C names)."""

    path: Path
    columns: tuple[str, ...]
    time_s: Array
    values: Array
    dialect: Dialect
    in_degrees: bool | None
    header: dict[str, str] = field(default_factory=dict)

    @property
    def angles_in_degrees(self) -> bool:
        """Whether rotational values are degrees (an absent ``inDegrees`` key means degrees,
        as in the SIMM format and OpenSim's own readers)."""
        return True if self.in_degrees is None else self.in_degrees

    @property
    def rate_hz(self) -> float:
        """Sampling rate (Hz) from the median time step."""
        if self.time_s.size < 2:
            raise DataFormatError(f"{self.path}: fewer than 2 rows; no sampling rate")
        return float(1.0 / np.median(np.diff(self.time_s)))

    def has(self, name: str) -> bool:
        """True when ``name`` is a column."""
        return name in self.columns

    def column(self, name: str) -> Array:
        """The values of column ``name``; :class:`DataFormatError` naming the file if absent."""
        try:
            index = self.columns.index(name)
        except ValueError:
            raise DataFormatError(
                f"{self.path}: missing column '{name}' (has {len(self.columns)} columns: "
                f"{', '.join(self.columns[:8])}{', ...' if len(self.columns) > 8 else ''})"
            ) from None
        return self.values[:, index]


def _parse_header(path: Path, lines: list[str]) -> tuple[dict[str, str], Dialect, int]:
    """Header key/values, the dialect and the index of the column-name line."""
    header: dict[str, str] = {}
    dialect: Dialect = "storage"
    for i, raw in enumerate(lines):
        line = raw.strip()
        if line.lower() == "endheader":
            return header, dialect, i + 1
        if "=" in line:
            key, _, value = line.partition("=")
            header[key.strip()] = value.strip()
        elif line:
            key, _, value = line.partition(" ")
            if key in ("datacolumns", "datarows", "range", "otherdata", "name"):
                dialect = "simm"
                header[key] = value.strip()
    raise DataFormatError(f"{path}: no 'endheader' line; not an OpenSim .mot/.sto file")


def _in_degrees(path: Path, header: dict[str, str]) -> bool | None:
    raw = header.get("inDegrees")
    if raw is None:
        return None
    value = raw.strip().lower()
    if value in _YES:
        return True
    if value in _NO:
        return False
    raise DataFormatError(f"{path}: unknown unit 'inDegrees={raw}' (expected yes or no)")


def _check_units(path: Path, header: dict[str, str]) -> None:
    for key in ("units", "Units"):
        if key in header and header[key].strip().lower() not in _SI_UNITS:
            raise DataFormatError(
                f"{path}: unknown unit '{key}={header[key]}' (only S.I. units are supported)"
            )


def _expected_rows(header: dict[str, str]) -> int | None:
    for key in ("nRows", "datarows"):
        if key in header:
            try:
                return int(header[key].split()[0])
            except (ValueError, IndexError):
                return None
    return None


def _read_table(path: Path, lines: list[str], start: int) -> tuple[list[str], Array]:
    if start >= len(lines) or not lines[start].strip():
        raise DataFormatError(f"{path}: no column-name line after 'endheader'")
    names = lines[start].split()
    if names[0].lower() != "time":
        raise DataFormatError(f"{path}: first column is '{names[0]}', expected 'time'")
    if len(set(names)) != len(names):
        dup = sorted({n for n in names if names.count(n) > 1})
        raise DataFormatError(f"{path}: duplicate column name(s) {', '.join(dup)}")
    body = [ln for ln in lines[start + 1 :] if ln.strip()]
    if not body:
        raise DataFormatError(f"{path}: header but no data rows (truncated file?)")
    counts = np.fromiter((len(ln.split()) for ln in body), dtype=int, count=len(body))
    bad = np.flatnonzero(counts != len(names))
    if bad.size:
        row = int(bad[0])
        raise DataFormatError(
            f"{path}: data row {row + 1} (line {start + row + 2}) has {counts[row]} values, "
            f"expected {len(names)} (truncated or malformed file)"
        )
    try:
        frame = pd.read_csv(
            io.StringIO("\n".join(body)), sep=r"\s+", header=None, engine="c", dtype=np.float64
        )
    except ValueError as exc:
        raise DataFormatError(f"{path}: non-numeric value in the data ({exc})") from exc
    return names, frame.to_numpy(dtype=float)


def read_storage(path: str | Path) -> Storage:
    """Parse a ``.mot``/``.sto`` file; :class:`DataFormatError` naming the file on bad input."""
    file = Path(path)
    try:
        text = file.read_text(errors="strict")
    except FileNotFoundError:
        raise DataFormatError(f"{file}: file not found") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise DataFormatError(f"{file}: cannot be read as text ({exc})") from exc
    lines = text.splitlines()
    header, dialect, start = _parse_header(file, lines)
    in_degrees = _in_degrees(file, header)
    _check_units(file, header)
    names, table = _read_table(file, lines, start)
    expected = _expected_rows(header)
    if expected is not None and table.shape[0] < expected:
        raise DataFormatError(
            f"{file}: header announces {expected} rows but only {table.shape[0]} were found "
            "(truncated file)"
        )
    if not np.isfinite(table).all():
        row, col = np.argwhere(~np.isfinite(table))[0]
        raise DataFormatError(f"{file}: NaN/infinite value in column '{names[col]}' row {row + 1}")
    time_s = table[:, 0]
    if time_s.size > 1 and not (np.diff(time_s) > 0).all():
        row = int(np.flatnonzero(np.diff(time_s) <= 0)[0]) + 2
        raise DataFormatError(f"{file}: time is not strictly increasing at data row {row}")
    return Storage(
        path=file,
        columns=tuple(names[1:]),
        time_s=time_s.copy(),
        values=np.ascontiguousarray(table[:, 1:]),
        dialect=dialect,
        in_degrees=in_degrees,
        header=header,
    )

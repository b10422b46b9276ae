"""The trial list of an import: a ``MANIFEST.tsv`` or explicit files.

Columns: ``dataset, subject, trial, task, speed_m_per_s, ik, grf, model, grf_right_vy,
grf_left_vy`` (paths relative to the manifest's folder; more columns are ignored). Empty
``grf``/``speed`` cells are allowed. A path that leads outside the manifest's folder (``../``
or absolute) is refused unless the caller allows it (``allow_outside``): a manifest from
somewhere else cannot make an import read files the user did not point at.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

from anklegait.data.schema import DataFormatError

MANIFEST = "MANIFEST.tsv"
MANIFEST_COLUMNS: tuple[str, ...] = (
    "dataset",
    "subject",
    "trial",
    "task",
    "speed_m_per_s",
    "ik",
    "grf",
    "model",
    "grf_right_vy",
    "grf_left_vy",
)


@dataclass(frozen=True)
class TrialSpec:
    """One recording to import. ``speed_mps`` is used as the trial's speed when the trial
    is on a treadmill (else the pelvis speed is used and compared with it)."""

    dataset: str
    subject: str
    trial: str
    task: str
    ik: Path
    model: Path
    grf: Path | None = None
    speed_mps: float | None = None
    grf_right_vy: str | None = None
    grf_left_vy: str | None = None

    @property
    def trial_id(self) -> str:
        """``dataset/subject/trial``, used in messages and the skipped list."""
        return f"{self.dataset}/{self.subject}/{self.trial}"

    @property
    def treadmill(self) -> bool:
        """True when the task text says treadmill."""
        return "treadmill" in self.task.lower()

    @property
    def task_label(self) -> str:
        """'walk' or 'run' from the free task text ('treadmill running' -> 'run')."""
        text = self.task.lower()
        if "run" in text or "jog" in text:
            return "run"
        if "walk" in text:
            return "walk"
        raise DataFormatError(f"{self.trial_id}: task '{self.task}' is neither walking nor running")


def _speed(path: Path, line: int, text: str) -> float | None:
    if not text.strip():
        return None
    try:
        value = float(text)
    except ValueError:
        raise DataFormatError(f"{path}: line {line}: speed '{text}' is not a number") from None
    if not math.isfinite(value) or value < 0:
        raise DataFormatError(f"{path}: line {line}: speed {value} must be finite and >= 0")
    return value


def _inside(base: Path, cell: str, where: str, column: str, allow_outside: bool) -> Path:
    """``base / cell``, refused (naming the manifest, line and column) when it resolves
    outside ``base`` and ``allow_outside`` is false."""
    path = base / cell
    if not allow_outside and not path.resolve().is_relative_to(base.resolve()):
        raise DataFormatError(
            f"{where}: '{column}' {cell!r} lies outside {base} (paths are relative to the "
            "manifest's folder; allow it with --allow-outside-root)"
        )
    return path


def read_manifest(root: str | Path, *, allow_outside: bool = False) -> list[TrialSpec]:
    """Trials listed in ``root/MANIFEST.tsv`` (or a manifest file given directly); a file
    path outside the manifest's folder is an error unless ``allow_outside``."""
    given = Path(root)
    path = given / MANIFEST if given.is_dir() else given
    if not path.is_file():
        raise DataFormatError(f"{path}: manifest not found")
    base = path.parent
    with path.open(newline="") as handle:
        reader = csv.DictReader(handle, delimiter="\t")
        missing = [c for c in MANIFEST_COLUMNS if c not in (reader.fieldnames or [])]
        if missing:
            raise DataFormatError(f"{path}: missing column(s) {', '.join(missing)}")
        specs = []
        for line, row in enumerate(reader, start=2):
            cell = {k: (row.get(k) or "").strip() for k in MANIFEST_COLUMNS}
            for key in ("subject", "trial", "ik", "model"):
                if not cell[key]:
                    raise DataFormatError(f"{path}: line {line}: empty '{key}'")
            where = f"{path}: line {line}"
            files = {
                k: _inside(base, cell[k], where, k, allow_outside) if cell[k] else None
                for k in ("ik", "model", "grf")
            }
            specs.append(
                TrialSpec(
                    dataset=cell["dataset"] or base.name,
                    subject=cell["subject"],
                    trial=cell["trial"],
                    task=cell["task"],
                    ik=files["ik"] or base,
                    model=files["model"] or base,
                    grf=files["grf"],
                    speed_mps=_speed(path, line, cell["speed_m_per_s"]),
                    grf_right_vy=cell["grf_right_vy"] or None,
                    grf_left_vy=cell["grf_left_vy"] or None,
                )
            )
    return specs

"""The demo's data stages: the synthetic cohort, the real recordings (when present) and the
synthetic cohort against them.

Rendered by :mod:`anklegait.report.sections.data`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from anklegait.data.dataset import Dataset
from anklegait.data.synth import DEFAULT_SPEEDS
from anklegait.data.synth.validate import CohortValidation
from anklegait.demo._settings import DemoSettingsError


@dataclass(frozen=True)
class CohortSettings:
    """The synthetic cohort the demo draws; ``description`` is what the report says of it."""

    n_subjects: int = 10
    speeds_mps: tuple[float, ...] = DEFAULT_SPEEDS
    ramps: bool = True
    description: str = (
        "the embedded default (10 subjects, the seed's 14 speeds plus speed ramps, 100 Hz)"
    )

    def __post_init__(self) -> None:
        if self.n_subjects < 1:
            raise DemoSettingsError(f"n_subjects must be >= 1, got {self.n_subjects}")
        if not self.speeds_mps or min(self.speeds_mps) <= 0:
            raise DemoSettingsError(f"speeds_mps must be positive, got {self.speeds_mps}")

    @classmethod
    def preset(cls, *, full: bool = False, tiny: bool = False) -> CohortSettings:
        """The default cohort (quick and ``--full`` alike), or :data:`TINY_COHORT`."""
        return TINY_COHORT if tiny else cls()


#: The cohort of a tiny demo run: 4 subjects, 3 speeds, no ramps (seconds, not minutes).
TINY_COHORT = CohortSettings(
    n_subjects=4,
    speeds_mps=(1.0, 1.5, 3.0),
    ramps=False,
    description="a tiny cohort (4 subjects at 1.0, 1.5 and 3.0 m/s, no ramps)",
)


@dataclass(frozen=True)
class CohortResult:
    """The drawn cohort, where it was written and how."""

    dataset: Dataset
    seed: int
    path: Path
    description: str


@dataclass(frozen=True)
class RealRecordings:
    """The imported recordings, where they came from and the trials that were skipped."""

    dataset: Dataset
    root: Path
    skipped: list[tuple[str, str]] = field(default_factory=list)


def run_synthetic_cohort(settings: CohortSettings, seed: int, workdir: Path) -> CohortResult:
    """Draw the cohort of ``settings`` and write it to ``workdir``."""
    from anklegait.data.dataset import write_dataset
    from anklegait.data.synth import synthesize_cohort

    synth = synthesize_cohort(
        n_subjects=settings.n_subjects,
        speeds_mps=settings.speeds_mps,
        ramps=settings.ramps,
        seed=seed,
    )
    write_dataset(synth, workdir)
    return CohortResult(synth, seed, workdir, settings.description)


def run_real_recordings(root: Path | None, seed: int, workdir: Path) -> RealRecordings | None:
    """Import the OpenSim recordings under ``root`` (when its MANIFEST.tsv exists) and write
    them to ``workdir``; None when there are none."""
    if root is None or not (root / "MANIFEST.tsv").exists():
        return None
    from anklegait.data.dataset import write_dataset
    from anklegait.data.opensim import import_manifest

    imported = import_manifest(root, seed=seed)
    write_dataset(imported.dataset, workdir)
    return RealRecordings(imported.dataset, root, list(imported.skipped))


def run_synthetic_vs_real(real: Dataset, synth: Dataset) -> CohortValidation:
    """The synthetic cohort against the real recordings
    (:func:`anklegait.data.synth.validate.validate_cohort`)."""
    from anklegait.data.synth.validate import validate_cohort

    return validate_cohort(real, synth)

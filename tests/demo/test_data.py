"""The demo's data stages: the cohort of each preset, no recordings without a manifest."""

from __future__ import annotations

from pathlib import Path

import pytest

from anklegait.data.dataset import read_dataset
from anklegait.demo.data import (
    TINY_COHORT,
    CohortSettings,
    run_real_recordings,
    run_synthetic_cohort,
)
from anklegait.report import Report
from anklegait.report.sections.data import add_synthetic_cohort_section


def test_tiny_cohort_is_drawn_written_and_rendered(tmp_path: Path) -> None:
    cohort = run_synthetic_cohort(CohortSettings.preset(tiny=True), 3, tmp_path / "synth")
    assert cohort.dataset.subjects and len(cohort.dataset.subjects) == 4
    assert read_dataset(tmp_path / "synth").subjects == cohort.dataset.subjects
    report = Report(tmp_path / "rep")
    add_synthetic_cohort_section(report, cohort)
    page = report.write().read_text()
    assert "`anklegait data synth --seed 3`: a tiny cohort" in page


def test_presets_and_validation() -> None:
    assert CohortSettings.preset() == CohortSettings() == CohortSettings.preset(full=True)
    assert CohortSettings.preset(tiny=True) is TINY_COHORT
    with pytest.raises(ValueError):
        CohortSettings(n_subjects=0)
    with pytest.raises(ValueError):
        CohortSettings(speeds_mps=(0.0,))


def test_no_manifest_no_recordings(tmp_path: Path) -> None:
    assert run_real_recordings(tmp_path / "nowhere", 0, tmp_path / "w") is None
    assert run_real_recordings(None, 0, tmp_path / "w") is None

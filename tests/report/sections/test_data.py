"""The dataset sections: summary table, phase plot, and synthetic against real."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from anklegait.data.dataset import Dataset
from anklegait.data.summary import summarize
from anklegait.data.synth import synthesize_cohort
from anklegait.data.synth.validate import validate_cohort
from anklegait.report import Report
from anklegait.report.sections.data import (
    VALIDATION_HEADER,
    add_dataset_section,
    add_real_recordings_section,
    add_synthetic_vs_real_section,
    plot_phase,
    summary_rows,
)


def test_phase_plot_and_summary_rows(tmp_path: Path, tiny_frame: pd.DataFrame) -> None:
    png = plot_phase(Dataset(tiny_frame), tmp_path / "p.png")
    assert png.read_bytes()[:4] == b"\x89PNG" and png.stat().st_size > 10_000
    rows = dict(summary_rows(summarize(Dataset(tiny_frame))))
    assert rows["subjects"] == "2" and rows["walk / run share"] == "50% / 50%"


def test_dataset_section(tmp_path: Path, tiny_frame: pd.DataFrame) -> None:
    report = Report(tmp_path / "rep")
    add_dataset_section(report, "tiny set", Dataset(tiny_frame), "a note")
    page = report.write().read_text()
    assert "Dataset: tiny set" in page and "data_tiny_phase.png" in page and "Look for" in page
    assert (tmp_path / "rep" / "data_tiny_phase.png").exists()


def test_missing_recordings_give_a_warning(tmp_path: Path) -> None:
    report = Report(tmp_path / "rep")
    add_real_recordings_section(report, tmp_path / "nowhere", None)
    assert "No real recordings found" in report.write().read_text()


def test_synthetic_vs_real_section(tmp_path: Path) -> None:
    """Another seed's cohort plays the real data."""
    stand_in = synthesize_cohort(n_subjects=4, speeds_mps=(1.0, 1.4, 3.0), ramps=False, seed=11)
    synth = synthesize_cohort(n_subjects=3, speeds_mps=(0.8, 1.5, 3.0), seed=7)
    report = Report(tmp_path / "rep")
    val = validate_cohort(stand_in, synth)
    add_synthetic_vs_real_section(report, val)
    out = val.summary()
    assert out["n_rows"] == len(out["rows"]) == 6
    assert (tmp_path / "rep" / "synth_vs_real.png").stat().st_size > 10_000
    assert report.sections[-1].title == "Synthetic cohort versus real recordings"
    page = report.write().read_text()
    assert all(h in page for h in VALIDATION_HEADER[:5])

"""Fixtures for the synthetic-cohort tests: a small cohort and the imported real data."""

from __future__ import annotations

from pathlib import Path

import pytest

from anklegait.data.dataset import Dataset
from anklegait.data.synth import synthesize_cohort

SHARED_OPENSIM = Path(__file__).resolve().parents[3].parent / "shared" / "data" / "opensim"


@pytest.fixture(scope="module")
def small_cohort() -> Dataset:
    """Three subjects, three speeds and the default ramps, seed 7."""
    return synthesize_cohort(n_subjects=3, speeds_mps=(0.8, 1.5, 3.0), seed=7)


@pytest.fixture(scope="session")
def real_dataset() -> Dataset:
    """The shared recordings imported with the built-in engine; skips when absent."""
    if not (SHARED_OPENSIM / "MANIFEST.tsv").exists():
        pytest.skip(f"shared OpenSim recordings not found at {SHARED_OPENSIM}")
    try:
        from anklegait.data.opensim import import_manifest
    except ImportError as exc:  # the importer is another module of the package
        pytest.skip(f"anklegait.data.opensim is not available ({exc})")
    return import_manifest(SHARED_OPENSIM, engine="builtin").dataset

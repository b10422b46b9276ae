"""Shared fixture: the shared recordings imported once (built-in engine) per test session."""

from __future__ import annotations

import warnings

import pytest

from anklegait.data.opensim import ImportResult, import_manifest
from tests.data.opensim._opensim_synth import SHARED


@pytest.fixture(scope="session")
def shared_import() -> ImportResult:
    """All shared trials imported with the built-in engine (skip when the data is absent)."""
    if not SHARED.is_dir():
        pytest.skip(f"shared data not found at {SHARED}")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return import_manifest(SHARED, engine="builtin")

"""Fixtures of the runtime tests: small fitted networks of both architectures (fixed seeds)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from anklegait.data.dataset import Dataset
from tests.models.models_toydata import toy_cohort


@pytest.fixture(scope="session")
def toy() -> Dataset:
    """Four toy subjects at 1 and 3 m/s (seed 0)."""
    return toy_cohort()


def fit_small(arch: str, ds: Dataset) -> Any:
    """A quickly fitted ``arch`` network (width 32, 2 epochs, seed 0)."""
    from anklegait.models.estimator import network_estimator

    extra = {"epoch_samples": 4000} if arch == "ours" else {}
    return network_estimator(arch, seed=0, epochs=2, width=32, **extra).fit(ds)


@pytest.fixture(scope="session")
def ours_est(toy: Dataset) -> Any:
    """A small fitted ``ours`` estimator."""
    return fit_small("ours", toy)


@pytest.fixture(scope="session")
def paper_est(toy: Dataset) -> Any:
    """A small fitted ``paper`` estimator."""
    return fit_small("paper", toy)


@pytest.fixture(scope="session")
def ours_dir(ours_est: Any, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """``ours_est`` saved as a model folder."""
    from anklegait.models.io import save_model

    return save_model(ours_est, tmp_path_factory.mktemp("models") / "ours")

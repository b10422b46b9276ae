"""Shared fixtures of the hardware tests: a short synthetic trial, a clock."""

from __future__ import annotations

import pytest

from anklegait.hardware.simulated.trial import ImuTrial, synthetic_trial


@pytest.fixture(scope="session")
def trial() -> ImuTrial:
    """Six seconds of synthetic walking at 1.2 m/s (seed 0)."""
    return synthetic_trial(1.2, 6.0, seed=0)

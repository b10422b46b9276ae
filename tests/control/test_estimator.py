"""The one estimator contract: the label replay's health, wrap and delay; both estimators fit."""

from __future__ import annotations

import math

import numpy as np
import pytest

from anklegait.control.estimator import GaitEstimator, Health, LabelReplayEstimator


def _labels(n: int = 50) -> np.ndarray:
    k = np.arange(n, dtype=float)
    return np.column_stack([k * 2.0, np.full(n, 1.2), np.sin(k / 5), np.cos(k / 5)])


def _quiet(**kw: object) -> LabelReplayEstimator:
    return LabelReplayEstimator(
        _labels(), delay_s=0.0, angle_noise_deg=0.0, velocity_noise_dps=0.0, **kw
    )


def test_a_bad_sample_holds_the_values_and_degrades() -> None:
    est = _quiet()
    good = est.step(0.10, [1.0] * 6)
    assert good.health is Health.OK and good.phase_pct == pytest.approx(20.0)
    bad = est.step(0.11, [math.nan, 0, 0, 0, 0, 0])
    assert bad.health is Health.DEGRADED
    np.testing.assert_array_equal(bad.values, good.values)
    assert est.health_at(0.12) is Health.DEGRADED
    assert est.health_at(0.10 + est.stale_after_s + 0.01) is Health.STALE


def test_stale_before_the_first_sample_and_after_reset() -> None:
    est = _quiet()
    assert est.health_at(0.0) is Health.STALE
    est.step(0.0, [0.0] * 6)
    est.reset()
    assert est.health_at(0.0) is Health.STALE


def test_wrap_starts_over_and_hold_keeps_the_last() -> None:
    assert _quiet(wrap=True).step(0.52, [0.0] * 6).phase_pct == pytest.approx(4.0)
    assert _quiet().step(0.52, [0.0] * 6).phase_pct == pytest.approx(98.0)
    t0 = _quiet(t0_s=0.1).step(0.15, [0.0] * 6)
    assert t0.phase_pct == pytest.approx(10.0)  # sample 5 after t0


def test_both_estimators_meet_the_contract() -> None:
    from anklegait.control.estimator import load_streaming_estimator
    from tests.runtime.export.export_models import random_model

    estimators: list[GaitEstimator] = [
        _quiet(),
        load_streaming_estimator(random_model(width=8, arch="paper", seed=0)),
    ]
    for est in estimators:
        est.reset()
        e = est.step(0.0, [0.0] * 6)
        assert isinstance(e.health, Health) and len(e.values) == 4
        assert isinstance(est.name, str) and est.health_at(0.0) in tuple(Health)

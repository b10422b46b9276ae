"""Replaying datasets: equals batch prediction when clean; faults never break the stream."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from anklegait.data.dataset import Dataset
from anklegait.evaluation.metrics import compute_metrics
from anklegait.runtime import RuntimeModel
from anklegait.runtime.effect import filter_effect, step_delays_ms
from anklegait.runtime.inject import Injection
from anklegait.runtime.replay import fit_filter_params, replay
from anklegait.streaming.smoothing import smooth_predictions


def test_clean_replay_without_filter_equals_the_smoothed_batch_model(
    ours_est: Any, toy: Dataset
) -> None:
    rm = RuntimeModel.from_estimator(ours_est)
    res = replay(rm, toy, post_filter=False)
    pred = smooth_predictions(toy.frame, ours_est.predict(toy))  # what evaluate scores
    d = np.abs(res.pred.to_numpy() - pred.to_numpy())
    d[:, 0] = np.abs(np.mod(res.pred["phase_pct"] - pred["phase_pct"] + 50.0, 100.0) - 50.0)
    clamped = (pred["ankle_velocity_dps"].abs() > 323.0).to_numpy()
    assert d[~clamped].max() < 1e-5
    assert res.rejected_samples == 0 and res.dropped_samples == 0
    assert res.n_steps == len(toy.frame) and res.max_step_us > 0


def test_faulty_replay_stays_finite_and_counts(ours_est: Any, toy: Dataset) -> None:
    rm = RuntimeModel.from_estimator(ours_est)
    params = fit_filter_params(rm, toy)
    inj = Injection.parse("noise,spikes,drops,nans")
    res = replay(rm, toy, post_filter=params, inject=inj, seed=3)
    assert np.isfinite(res.pred.to_numpy()).all()
    assert res.dropped_samples > 0 and res.flagged_samples > 0 and res.rejected_samples > 0
    assert sum(res.health.values()) == len(toy.frame)
    assert res.health["stale"] > 0  # dropouts longer than 50 ms
    assert res.pred["ankle_angle_deg"].abs().max() <= 50.0
    again = replay(rm, toy, post_filter=params, inject=inj, seed=3)
    assert again.pred.equals(res.pred)  # seeded


def test_the_filter_lowers_the_error_of_spikes(ours_est: Any, toy: Dataset) -> None:
    rm = RuntimeModel.from_estimator(ours_est)
    params = fit_filter_params(rm, toy)
    rows = filter_effect(rm, params, toy, conditions={"spikes": "spikes"})
    (row,) = rows
    assert row["rmse_filtered"]["phase_pct"] < row["rmse_unfiltered"]["phase_pct"]
    assert set(row["delay_ms"]) == set(row["rmse_filtered"])
    assert compute_metrics(toy.frame, replay(rm, toy, post_filter=False).pred)["n_samples"] > 0
    delays = step_delays_ms(params)
    assert abs(delays["phase_pct"]) < 1.0  # alpha-beta: no lag on a constant-rate ramp
    # the speed average (tau 1.5 s): 50 % of a step after tau ln 2 = 1.04 s
    assert delays["speed_mps"] == pytest.approx(1000.0 * 1.5 * np.log(2.0), abs=15.0)
    assert 0.0 <= step_delays_ms(params, speed_tau_s=0.0)["speed_mps"] <= 500.0  # the tracker


def test_held_raw_equals_a_replay_without_the_filter(ours_est: Any, toy: Dataset) -> None:
    rm = RuntimeModel.from_estimator(ours_est)
    params = fit_filter_params(rm, toy)
    inj = Injection.parse("noise,spikes,drops,nans")
    filt = replay(rm, toy, post_filter=params, inject=inj, seed=5)
    plain = replay(rm, toy, post_filter=False, inject=inj, seed=5, speed_tau_s=0.0)
    assert np.array_equal(filt.held_raw(toy).to_numpy(), plain.pred.to_numpy())

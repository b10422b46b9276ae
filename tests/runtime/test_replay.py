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
from tests._float import NETWORK_ULPS, assert_ulps


@pytest.mark.float_compare
def test_clean_replay_without_filter_equals_the_smoothed_batch_model(
    ours_est: Any, toy: Dataset
) -> None:
    rm = RuntimeModel.from_estimator(ours_est)
    res = replay(rm, toy, post_filter=False)
    pred = smooth_predictions(toy.frame, ours_est.predict(toy))  # what evaluate scores
    assert_ulps(
        {c: res.pred[c].to_numpy() for c in pred.columns},
        {c: pred[c].to_numpy() for c in pred.columns},
        NETWORK_ULPS,
    )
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


@pytest.mark.float_compare
@pytest.mark.parametrize(
    ("arch", "velocity_mode"),
    [("ours", "mean"), ("ours", "direct"), ("ours", "chain"), ("paper", "mean")],
)
def test_the_device_streams_what_evaluate_scores_on_train_defaults_and_real_runs(
    arch: str, velocity_mode: str, real_dataset: Dataset
) -> None:
    """The model ``train`` makes (the documented defaults: width 192, its velocity mode),
    trained briefly on the shared recordings, streamed with the runtime's default limits:
    the device outputs what ``evaluate`` scores, to float32 rounding, also where runners'
    ankles move faster than the actuator (the estimate is the wearer's, the middle level
    limits what the motor is asked)."""
    from anklegait.models.estimator import NetworkEstimator
    from anklegait.models.networks import default_config

    mode = {"velocity_mode": velocity_mode} if arch == "ours" else {}
    config = default_config(arch, epochs=1, epoch_samples=20_000, **mode)
    est = NetworkEstimator(config=config, seed=0).fit(real_dataset)
    fast = real_dataset.select((real_dataset.frame["speed_mps"] >= 3.0).to_numpy())
    res = replay(RuntimeModel.from_estimator(est), fast, post_filter=False)
    pred = smooth_predictions(fast.frame, est.predict(fast))  # what evaluate scores
    if arch == "ours":  # the paper's net, one epoch in physical units, is still near 0
        assert (pred["ankle_velocity_dps"].abs() > 400.0).mean() > 0.01  # beyond the actuator
    assert_ulps(
        {c: res.pred[c].to_numpy() for c in pred.columns},
        {c: pred[c].to_numpy() for c in pred.columns},
        NETWORK_ULPS,
    )

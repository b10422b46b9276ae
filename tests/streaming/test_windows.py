"""Causal history windows: past samples of the same trial only, spaced by each trial's rate."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from anklegait.data.schema import IMU_COLUMNS
from anklegait.streaming.windows import WindowSpec, window_inputs
from tests.models.models_toydata import toy_trial


def _two_trials() -> pd.DataFrame:
    return pd.concat([toy_trial("a", 1.0), toy_trial("b", 3.0)], ignore_index=True)


def test_window_taps_are_past_samples_of_the_same_trial() -> None:
    frame = _two_trials()
    x = window_inputs(frame, WindowSpec(0.4, 0.1)).reshape(len(frame), 5, 6)
    sig = frame[list(IMU_COLUMNS)].to_numpy(np.float32)
    assert np.array_equal(x[:, 0], sig)
    # row 50 of trial a: tap k is the sample 10 k earlier
    for k in range(5):
        assert np.array_equal(x[50, k], sig[50 - 10 * k])
    # first sample of trial b: all taps repeat it (no leak from trial a)
    first_b = int(np.flatnonzero(frame["subject"].eq("b"))[0])
    assert np.array_equal(x[first_b], np.repeat(sig[first_b][None], 5, axis=0))


def test_window_is_causal_and_row_order_free() -> None:
    frame = _two_trials()
    spec = WindowSpec(0.4, 0.04)
    x = window_inputs(frame, spec)
    changed = frame.copy()
    changed.loc[300:, IMU_COLUMNS[0]] += 100.0  # the future of row 299 (same trial)
    assert np.array_equal(window_inputs(changed, spec)[:300], x[:300])
    perm = np.random.default_rng(0).permutation(len(frame))
    shuffled = frame.iloc[perm].reset_index(drop=True)
    assert np.array_equal(window_inputs(shuffled, spec), x[perm])


def test_window_spacing_follows_each_trials_rate() -> None:
    frame = toy_trial("a", 1.0, rate_hz=120.0)
    x = window_inputs(frame, WindowSpec(0.1, 0.1)).reshape(len(frame), 2, 6)
    sig = frame[list(IMU_COLUMNS)].to_numpy(np.float32)
    assert np.array_equal(x[100, 1], sig[100 - 12])


def test_instantaneous_window_is_the_six_signals() -> None:
    assert WindowSpec().n_inputs == 6
    assert WindowSpec(0.4, 0.04).n_inputs == 66
    with pytest.raises(ValueError, match="history_s"):
        WindowSpec(-1.0)


def test_shank_mean_input_is_a_causal_exponential_mean_per_trial() -> None:
    frame = _two_trials()
    spec = WindowSpec(0.4, 0.04, ("shank_angle_sagittal_deg",), mean_tau_s=0.5)
    assert spec.n_inputs == 12
    x = window_inputs(frame, spec)
    shank = frame["shank_angle_sagittal_deg"].to_numpy(float)
    first_b = int(np.flatnonzero(frame["subject"].eq("b"))[0])
    k = np.exp(-1.0 / (100.0 * 0.5))
    expected = np.empty(first_b)
    expected[0] = shank[0]
    for i in range(1, first_b):
        expected[i] = k * expected[i - 1] + (1 - k) * shank[i]
    assert np.allclose(x[:first_b, -1], expected, atol=1e-4)
    assert x[first_b, -1] == np.float32(shank[first_b])  # restarts with trial b
    changed = frame.copy()
    changed.loc[300:, "shank_angle_sagittal_deg"] += 50.0  # the future of row 299
    assert np.array_equal(window_inputs(changed, spec)[:300], x[:300])
    perm = np.random.default_rng(1).permutation(len(frame))
    assert np.array_equal(window_inputs(frame.iloc[perm], spec), x[perm])
    with pytest.raises(ValueError, match="mean_tau_s"):
        WindowSpec(mean_tau_s=-1.0)

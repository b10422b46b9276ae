"""The causal smoother lowers speed scatter, keeps a constant speed, never looks ahead."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from anklegait.streaming.smoothing import (
    CausalSmoother,
    SmootherConfig,
    SpeedAverage,
    smooth_predictions,
)
from tests.models.models_toydata import toy_trial


def _noisy(frame: pd.DataFrame, seed: int = 0) -> pd.DataFrame:
    rng = np.random.default_rng(seed)
    n = len(frame)
    return pd.DataFrame(
        {
            "phase_pct": np.mod(frame["phase_pct"].to_numpy() + rng.normal(0, 2.0, n), 100.0),
            "speed_mps": frame["speed_mps"].to_numpy() + rng.normal(0, 0.4, n),
            "ankle_angle_deg": frame["ankle_angle_deg"].to_numpy(),
        },
        index=frame.index,
    )


def test_speed_scatter_drops_and_ankle_is_untouched() -> None:
    frame = pd.concat([toy_trial("a", 1.0), toy_trial("a", 3.0)], ignore_index=True)
    raw = _noisy(frame)
    out = smooth_predictions(frame, raw, SmootherConfig(speed_tau_s=1.0))
    late = frame.groupby("trial")["time_s"].transform(lambda t: t > 2.0).to_numpy()
    err_raw = (raw["speed_mps"] - frame["speed_mps"])[late]
    err_out = (out["speed_mps"] - frame["speed_mps"])[late]
    assert np.sqrt(np.mean(err_out**2)) < 0.25 * np.sqrt(np.mean(err_raw**2))
    pd.testing.assert_series_equal(out["ankle_angle_deg"], raw["ankle_angle_deg"])
    # each trial restarts: the first sample is the raw estimate
    first = frame.groupby("trial").head(1).index
    np.testing.assert_allclose(out.loc[first, "speed_mps"], raw.loc[first, "speed_mps"])


def test_causal_and_row_order_free() -> None:
    frame = toy_trial("a", 1.0, duration_s=3.0)
    raw = _noisy(frame, seed=1)
    full = smooth_predictions(frame, raw)
    head = smooth_predictions(frame.iloc[:150], raw.iloc[:150])
    np.testing.assert_allclose(full.iloc[:150].to_numpy(), head.to_numpy())  # no look-ahead
    perm = np.random.default_rng(0).permutation(len(frame))
    shuffled = smooth_predictions(frame.iloc[perm], raw.iloc[perm])
    pd.testing.assert_frame_equal(shuffled.loc[full.index], full)


def test_phase_tracker_wraps_and_coasts_over_nan() -> None:
    sm = CausalSmoother(SmootherConfig(phase_gain=0.2, phase_rate_gain=0.02, warmup_s=0.1))
    t = np.arange(0.0, 2.0, 0.01)
    truth = np.mod(100.0 * t, 100.0)  # 100 %/s
    out = []
    for ti, p in zip(t, truth, strict=True):
        z = np.nan if 1.0 <= ti < 1.05 else p
        out.append(sm.step(float(ti), float(z), 1.0)[0])
    err = (np.asarray(out) - truth + 50.0) % 100.0 - 50.0
    assert np.abs(err[20:]).max() < 1.0  # continuous across 100 -> 0 and through the gap


def test_bad_config_is_rejected() -> None:
    with pytest.raises(ValueError, match="speed_tau_s"):
        SmootherConfig(speed_tau_s=-1.0)
    with pytest.raises(ValueError, match="phase_gain"):
        SmootherConfig(phase_gain=0.0)


def test_speed_average_warms_up_then_averages_then_decays() -> None:
    avg = SpeedAverage(speed_tau_s=1.0, warmup_s=0.4)
    t = np.arange(1, 301) / 100.0  # a 100 Hz clock from 0.01 s: t[40] - t[0] < 0.4 in floats
    assert t[40] - t[0] < 0.4
    z = np.where(t < 2.0, 2.0, 3.0) + np.where(np.arange(300) % 2 == 0, 0.1, -0.1)
    out = np.array([avg.step(float(ti), float(zi)) for ti, zi in zip(t, z, strict=True)])
    np.testing.assert_array_equal(out[:40], z[:40])  # the warm-up passes (0.01 .. 0.40 s)
    # 0.41 s is past the warm-up all the same: it starts the running mean
    np.testing.assert_allclose(out[41], z[40:42].mean())
    assert abs(out[199] - 2.0) < 0.01  # the alternating +-0.1 averages out
    # after the step to 3 m/s at 2 s: an exponential average with tau 1 s (about 63 % at +1 s)
    assert 2.55 < out[299] < 2.7
    held = avg.step(3.01, float("nan"))
    assert held == out[299] and avg.value == out[299]  # a NaN holds


def test_speed_average_is_the_smoothers_speed() -> None:
    frame = toy_trial("a", 1.5, duration_s=3.0)
    raw = _noisy(frame, seed=2)
    out = smooth_predictions(frame, raw)
    avg = SpeedAverage()
    mine = [
        avg.step(float(t), float(v)) for t, v in zip(frame["time_s"], raw["speed_mps"], strict=True)
    ]
    np.testing.assert_array_equal(out["speed_mps"].to_numpy(), mine)

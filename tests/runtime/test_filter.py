"""The post-filter: Lipschitz bounds from labels, the z-test's false rejections, the phase wrap."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from anklegait.runtime.filter import (
    CLIP_AT_LEVEL,
    HORIZON_S,
    FilterParams,
    FilterParamsError,
    PostFilter,
    PostFilterFit,
    kalata_alpha,
)
from tests.models.models_toydata import toy_cohort

RATE = 100.0


def params(**kw: object) -> FilterParams:
    base = {
        "lipschitz": (150.0, 0.5, 400.0, 8000.0),
        "jump_sd": (0.5, 0.02, 0.5, 10.0),
        "noise_sd": (0.35, 0.014, 0.35, 7.0),
        "process_sd": (30.0, 0.5, 3000.0, 1e5),
    }
    return FilterParams(**{**base, **kw})  # type: ignore[arg-type]


def test_bounds_are_fitted_from_the_labels() -> None:
    frame = toy_cohort(n_subjects=2).frame
    fit = PostFilterFit(quantile=0.999, jitter_scale=1.0).fit(frame, frame)  # perfect estimator
    p = fit.params_
    # toy phase rate (0.7 + 0.25 v) cycles/s, fastest v = 3 m/s: 145 %/s
    assert p.lipschitz[0] == pytest.approx(145.0, rel=0.01)
    assert p.lipschitz[1] == pytest.approx(0.0, abs=1e-9)  # constant speed per trial
    assert p.jump_sd == pytest.approx((1e-6,) * 4)  # no estimate jitter (floored)
    # with no jitter only the true jumps above the 99.9 % quantile fail: <= 4 x 0.1 %
    assert p.false_rejection_rate is not None and 0 < p.false_rejection_rate <= 0.004
    assert p.n_pairs > 1000


def test_jitter_is_the_rms_error_jump() -> None:
    frame = toy_cohort(n_subjects=2).frame
    pred = frame.copy()
    rng = np.random.default_rng(0)
    pred["ankle_angle_deg"] += rng.normal(0.0, 1.0, len(pred))
    p = PostFilterFit(jitter_scale=1.0).fit(frame, pred).params_
    assert p.jump_sd[2] == pytest.approx(math.sqrt(2.0), rel=0.05)  # var(e1 - e0) = 2
    # Gaussian jitter: the measured false-rejection rate stays near the nominal bound
    assert p.false_rejection_rate is not None and p.false_rejection_rate <= 2 * p.alpha


def test_the_test_jitter_is_scaled_not_the_trackers() -> None:
    """``jitter_scale`` widens the test (``jump_sd``), not the smoothing (``noise_sd``)."""
    frame = toy_cohort(n_subjects=2).frame
    pred = frame.copy()
    pred["ankle_angle_deg"] += np.random.default_rng(0).normal(0.0, 1.0, len(pred))
    one = PostFilterFit(jitter_scale=1.0).fit(frame, pred).params_
    three = PostFilterFit().fit(frame, pred).params_  # the default, 3
    assert three.jitter_scale == 3.0 and one.jitter_scale == 1.0
    assert three.jump_sd == pytest.approx(tuple(3 * v for v in one.jump_sd))
    assert three.noise_sd == one.noise_sd and three.lipschitz == one.lipschitz
    assert FilterParams.from_dict(three.to_dict()) == three
    with pytest.raises(FilterParamsError, match="jitter_scale"):
        PostFilterFit(jitter_scale=0.5).fit(frame, pred)


def test_false_rejection_rate_on_gaussian_jitter() -> None:
    p = params(alpha=0.01)
    rng = np.random.default_rng(1)
    n = 20_000
    t = np.arange(n) / RATE
    truth = 10.0 * np.sin(2 * np.pi * 0.5 * t)  # |slope| <= 31 deg/s, far below 400
    raw = np.zeros((n, 4))
    raw[:, 0] = np.mod(100.0 * t, 100.0)
    raw[:, 1] = 1.0
    raw[:, 3] = 0.0
    # white estimate noise whose jumps have sd = jump_sd: e ~ N(0, jump_sd^2 / 2)
    raw[:, 2] = truth + rng.normal(0.0, p.jump_sd[2] / math.sqrt(2.0), n)
    _, rejected = PostFilter(p, RATE).run(t, raw)
    # per output alpha / 4 (two-sided bound on |N|); the test compares to the last accepted
    assert rejected.mean() <= p.alpha / 4 * 1.5


def test_a_spike_is_rejected_and_the_output_coasts() -> None:
    p = params()
    n = 200
    t = np.arange(n) / RATE
    raw = np.zeros((n, 4))
    raw[:, 0] = np.mod(120.0 * t, 100.0)
    raw[:, 1] = 1.5
    raw[:, 2] = 5.0 * np.sin(2 * np.pi * t)
    raw[100, 2] += 30.0
    raw[100, 0] = np.mod(raw[100, 0] + 40.0, 100.0)
    out, rejected = PostFilter(p, RATE).run(t, raw, phase_rate_pct_s=np.full(n, 120.0))
    assert rejected[100] and rejected.sum() == 1
    # the rejected angle is clipped to the test's band: its influence is bounded by the band
    band = p.lipschitz[2] / RATE + p.z_crit * p.jump_sd[2]
    assert abs(out[100, 2] - 5.0 * np.sin(2 * np.pi * t[100])) < band + 0.5
    after = np.abs(out[103:110, 2] - 5.0 * np.sin(2 * np.pi * t[103:110]))
    assert after.max() < 1.0  # and gone a few samples on
    assert abs(np.mod(out[100, 0] - 120.0 * t[100] + 50.0, 100.0) - 50.0) < 1.0


def test_phase_stays_continuous_across_the_wrap() -> None:
    p = params()
    n = 500
    t = np.arange(n) / RATE
    rng = np.random.default_rng(2)
    raw = np.zeros((n, 4))
    raw[:, 0] = np.mod(110.0 * t + rng.normal(0, 0.3, n), 100.0)
    raw[:, 1] = 1.2
    out, _ = PostFilter(p, RATE).run(t, raw, phase_rate_pct_s=np.full(n, 110.0))
    step = np.mod(np.diff(out[:, 0]) + 50.0, 100.0) - 50.0
    assert np.all(step > 0) and np.all(step < 3.0)  # advances by ~1.1 % per sample
    assert (np.diff(out[:, 0]) < -50).sum() >= 4  # it did wrap 100 -> 0 (5 strides)


def test_missing_estimates_advance_the_phase_at_its_rate() -> None:
    f = PostFilter(params(), RATE)
    for i in range(100):
        f.step(i / RATE, np.array([np.mod(100.0 * i / RATE, 100.0), 1.0, 0.0, 0.0]), 100.0)
    value = f.coast(1.29)  # 300 ms after the last estimate
    assert value[0] == pytest.approx(np.mod(129.0, 100.0), abs=0.5)
    assert value[1] == pytest.approx(1.0)


def test_a_real_change_is_reacquired() -> None:
    p = params(reacquire_s=0.25)
    n = 300
    t = np.arange(n) / RATE
    raw = np.zeros((n, 4))
    raw[:, 0] = np.mod(100.0 * t, 100.0)
    raw[:, 1] = np.where(np.arange(n) < 100, 1.0, 3.0)  # speed "jumps" 1 -> 3 m/s
    out, rejected = PostFilter(p, RATE).run(t, raw)
    assert rejected[100:120].all()  # rejected at first ...
    assert not rejected[200:].any() and out[-1, 1] == pytest.approx(3.0, abs=0.05)  # then taken


def test_offline_run_equals_the_sample_loop() -> None:
    p = params()
    rng = np.random.default_rng(3)
    n = 300
    t = np.arange(n) / RATE
    raw = np.column_stack(
        [np.mod(90 * t, 100), 1 + rng.normal(0, 0.05, n), rng.normal(0, 5, n), rng.normal(0, 50, n)]
    )
    starts = np.zeros(n, bool)
    starts[[0, 150]] = True
    out, rej = PostFilter(p, RATE).run(t, raw, starts, warmup_samples=5)
    f = PostFilter(p, RATE)
    for i in range(n):
        if starts[i]:
            f.reset()
            since = 0
        assert f.step(t[i], raw[i], math.nan, since < 5) == rej[i]
        since += 1
        assert np.array_equal(f.value, out[i])


def test_params_validate_and_roundtrip() -> None:
    p = params(false_rejection_rate=0.002)
    assert FilterParams.from_dict(p.to_dict()) == p
    assert p.z_crit == pytest.approx(3.662, abs=1e-3)  # alpha 0.001 over 4 outputs, two-sided
    with pytest.raises(FilterParamsError, match="alpha"):
        params(alpha=0.0)
    with pytest.raises(FilterParamsError, match="jump_sd"):
        params(jump_sd=(0.0, 1.0, 1.0, 1.0))
    with pytest.raises(FilterParamsError, match="lipschitz"):
        params(lipschitz=(1.0, 2.0))
    assert kalata_alpha(0.0) == 0.0 and kalata_alpha(math.inf) == 1.0
    assert 0.0 < kalata_alpha(0.1) < 1.0


def test_fit_needs_labelled_pairs() -> None:
    frame = toy_cohort(n_subjects=1).frame.iloc[:5]
    with pytest.raises(FilterParamsError, match="pairs"):
        PostFilterFit().fit(frame, pd.DataFrame(frame))


def _steady_after_a_dropout(n_gap: int) -> tuple[np.ndarray, np.ndarray, int]:
    """A velocity ramping at 20,000 deg/s² (the tracker's rate state, were it one, large),
    then ``n_gap`` samples missing, then a steady 100 deg/s; the other outputs steady."""
    n0, n1 = 60, 40
    t = np.concatenate([np.arange(n0), np.arange(n0 + n_gap, n0 + n_gap + n1)]) / RATE
    raw = np.zeros((len(t), 4))
    raw[:, 0] = np.mod(100.0 * t, 100.0)
    raw[:, 1] = 1.2
    raw[:n0, 3] = -200.0 + 20_000.0 * t[:n0] / 10.0  # +20 deg/s per sample
    raw[n0:, 3] = 100.0
    return t, raw, n0


@pytest.mark.parametrize("n_gap", [2, 8, 30])
def test_after_a_dropout_the_velocity_reaches_the_signal_within_two_samples(n_gap: int) -> None:
    """The velocity tracker holds through the dropout and re-seeds at the first estimate after
    it (it used to extrapolate the ramp's rate across the gap and then settle for 10+
    samples): within two samples of the gap's end the output is the steady signal."""
    t, raw, n0 = _steady_after_a_dropout(n_gap)
    pf = PostFilter(params(lipschitz=(150.0, 0.5, 400.0, 30_000.0)), RATE)
    out, rejected = pf.run(t, raw)
    assert not rejected.any()
    assert np.all(np.abs(out[n0 + 1 :, 3] - 100.0) < 1.0), out[n0 : n0 + 5, 3]
    # while coasting through the gap the velocity holds its last value (no rate state)
    pf.reset()
    for i in range(n0):
        pf.step(float(t[i]), raw[i])
    held = pf.value[3]
    assert pf.coast(float(t[n0 - 1]) + 0.5 * n_gap / RATE)[3] == held


def test_on_clean_uniform_data_the_filter_is_the_fixed_gain_tracker() -> None:
    """Gap-free, nothing rejected (fixed seed): the gap rule and the clipping never act, the
    output is the fixed-gain alpha-beta / exponential recursion of ``FilterParams.gains``."""
    p = params()
    rng = np.random.default_rng(7)
    n = 400
    t = np.arange(n) / RATE
    raw = np.zeros((n, 4))
    raw[:, 0] = np.mod(90.0 * t + rng.normal(0, 0.2, n), 100.0)
    raw[:, 1] = 1.3 + rng.normal(0, 0.005, n)
    raw[:, 2] = 10.0 * np.sin(2 * np.pi * t) + rng.normal(0, 0.2, n)
    raw[:, 3] = 60.0 * np.cos(2 * np.pi * t) + rng.normal(0, 3.0, n)
    out, rejected = PostFilter(p, RATE).run(t, raw)
    assert not rejected.any()
    dt = 1.0 / RATE
    for k, (g, h) in zip((1, 2, 3), p.gains(dt)[1:], strict=True):
        h = h if k == 2 else 0.0  # speed and velocity: level only
        x, v, ref = raw[0, k], 0.0, [raw[0, k]]
        for i in range(1, n):
            pred = x + v * dt
            r = raw[i, k] - pred
            x, v = pred + g * r, v + h * r / dt
            ref.append(x)
        np.testing.assert_allclose(out[:, k], ref, rtol=0, atol=1e-9)


def test_the_phase_tracker_predicts_with_the_networks_rate() -> None:
    """An exact phase estimate whose rate changes mid-trial (120 -> 60 %/s, a change of
    cadence), the network's rate given each sample: the tracker predicts with that rate, so
    its output is the estimate, no lag. (The constant-rate alpha-beta tracker it replaces
    lagged after the change, by up to 0.9 % of the stride.) A rejected
    phase estimate with a wrong rate leaves the tracker coasting at the last accepted rate."""
    p = params()
    n = 300
    t = np.arange(n) / RATE
    rate = np.where(np.arange(n) < 150, 120.0, 60.0)
    phase = np.mod(np.concatenate([[0.0], np.cumsum(rate[1:]) / RATE]), 100.0)
    raw = np.zeros((n, 4))
    raw[:, 0] = phase
    raw[:, 1] = 1.2
    out, rejected = PostFilter(p, RATE).run(t, raw, phase_rate_pct_s=rate)
    assert not rejected.any()
    lag = np.mod(out[:, 0] - phase + 50.0, 100.0) - 50.0
    assert np.abs(lag).max() < 1e-9
    f = PostFilter(p, RATE)
    for i in range(200):
        f.step(float(t[i]), raw[i], float(rate[i]))
    spike = raw[200].copy()
    spike[0] = np.mod(spike[0] + 40.0, 100.0)
    assert f.step(float(t[200]), spike, 900.0) and f.rejected[0]
    assert f.phase_rate_pct_s() == 60.0
    assert f.value[0] == pytest.approx(phase[200], abs=1e-9)


def test_a_coasting_angle_extrapolates_two_samples_at_most() -> None:
    """Without estimates the ankle angle follows its rate for ``horizon_s`` (default
    :data:`HORIZON_S`, 0.02 s) and then holds: after a ramp at 1,000 deg/s the angle 0.3 s
    on is 20 deg past the last estimate, not 50 (the old 0.05 s ran it to its clamp)."""
    assert FilterParams((1,) * 4, (1,) * 4, (1,) * 4, (1,) * 4).horizon_s == HORIZON_S == 0.02
    p = params(lipschitz=(150.0, 0.5, 2000.0, 8000.0))
    f = PostFilter(p, RATE)
    for i in range(50):
        f.step(i / RATE, np.array([np.mod(100.0 * i / RATE, 100.0), 1.0, 1000.0 * i / RATE, 0.0]))
    last = f.value[2]
    rate = (f.coast(0.49 + 0.005)[2] - last) / 0.005
    assert rate == pytest.approx(1000.0, rel=0.02)
    assert f.coast(0.49 + 0.3)[2] - last == pytest.approx(rate * HORIZON_S, rel=1e-9)


def test_a_rejected_speed_is_clipped_around_its_level_with_a_relative_band() -> None:
    """A rejected speed is clipped to the test's band around the speed tracker's level (not
    the last accepted estimate, as the angle and velocity are), the band widened in
    proportion above 1.5 m/s (:data:`CLIP_AT_LEVEL`): the speed estimate of runners jitters
    in proportion to their speed."""
    assert CLIP_AT_LEVEL == {"speed_mps": 1.5}
    p = params()
    band = p.lipschitz[1] / RATE + p.z_crit * p.jump_sd[1]
    for level in (1.0, 4.5):
        f = PostFilter(p, RATE)
        n = 100
        for i in range(n):
            f.step(i / RATE, np.array([np.mod(100.0 * i / RATE, 100.0), level, 0.0, 0.0]))
        up = level + 0.9 * p.z_crit * p.jump_sd[1]  # accepted: the reference moves, the level less
        f.step(n / RATE, np.array([np.mod(100.0 * n / RATE, 100.0), up, 0.0, 0.0]))
        assert not f.rejected[1]
        x = f._x[1]
        assert level < x < up
        f.step((n + 1) / RATE, np.array([np.mod(100.0 * (n + 1) / RATE, 100.0), 20.0, 0.0, 0.0]))
        assert f.rejected[1]
        assert f.used[1] == pytest.approx(x + band * max(1.0, x / 1.5), rel=1e-12)

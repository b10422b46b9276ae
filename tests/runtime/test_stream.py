"""StreamingEstimator: equals the torch model sample by sample; bad samples never raise."""

from __future__ import annotations

import math
import subprocess
import sys
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from anklegait.data.schema import IMU_COLUMNS
from anklegait.runtime import RuntimeModel
from anklegait.runtime.health import Health, MotionLimits, SampleFlag
from anklegait.runtime.stream import StreamingEstimator
from anklegait.streaming.smoothing import smooth_predictions
from tests._float import NETWORK_ULPS, assert_ulps, by_name
from tests.models.models_toydata import toy_cohort

REPO = Path(__file__).resolve().parents[2]
WIDE = MotionLimits((-1e6, 1e6), (-1e6, 1e6), (-1e6, 1e6))


@pytest.mark.float_compare
@pytest.mark.parametrize("arch", ["ours", "paper"])
def test_stream_equals_smoothed_torch_over_10000_samples(
    arch: str, request: pytest.FixtureRequest
) -> None:
    est = request.getfixturevalue(f"{arch}_est")
    ds = toy_cohort(n_subjects=6, speeds=(1.0, 2.0, 3.0), seed=3)
    assert len(ds.frame) >= 10_000
    pred = smooth_predictions(ds.frame, est.predict(ds))  # what evaluate scores
    # the device's own limits: evaluate (smooth_predictions) clamps the same way
    se = StreamingEstimator(RuntimeModel.from_estimator(est), post_filter=False)
    got, want = [], []
    for _, g in ds.trials():
        se.reset()
        want.append(pred.loc[g.index].to_numpy())
        for i, (t, imu) in enumerate(
            zip(g["time_s"], g[list(IMU_COLUMNS)].to_numpy(), strict=True)
        ):
            e = se.step(t, imu)
            got.append(np.array(e.values))  # a copy: the estimator reuses its buffer
            warm = i < se._ring_len - 1  # the history still repeats the first sample
            assert e.health is (Health.WARMING if warm else Health.OK)
            assert bool(e.flags & SampleFlag.FILLED_HISTORY) == warm
    assert len(got) >= 10_000
    names = tuple(pred.columns)
    assert_ulps(by_name(got, names), by_name(np.concatenate(want), names), NETWORK_ULPS)


def test_importing_the_runtime_never_imports_torch() -> None:
    code = (
        "import sys, anklegait.runtime, anklegait.runtime.stream, anklegait.runtime.filter, "
        "anklegait.runtime.replay, anklegait.runtime.inject, anklegait.runtime.health; "
        "assert 'torch' not in sys.modules"
    )
    res = subprocess.run(
        [sys.executable, "-c", code], env={"PYTHONPATH": str(REPO / "src")}, capture_output=True
    )
    assert res.returncode == 0, res.stderr.decode()


@pytest.fixture
def stream(ours_est: Any) -> StreamingEstimator:
    return StreamingEstimator(RuntimeModel.from_estimator(ours_est), post_filter=False)


def _clean(n: int, rate: float = 100.0) -> tuple[np.ndarray, np.ndarray]:
    g = toy_cohort(n_subjects=1, speeds=(1.0,)).frame.iloc[:n]
    return g["time_s"].to_numpy(), g[list(IMU_COLUMNS)].to_numpy()


def test_before_the_first_sample_the_output_is_safe(stream: StreamingEstimator) -> None:
    e = stream.step(0.0, [math.nan] * 6)
    assert e.health is Health.STALE and np.all(e.values == 0.0)
    assert e.flags & SampleFlag.NONFINITE


@pytest.mark.parametrize(
    ("bad", "flag"),
    [
        (math.nan, SampleFlag.NONFINITE),
        (math.inf, SampleFlag.NONFINITE),
        (5000.0, SampleFlag.OUT_OF_RANGE),
    ],
)
def test_a_bad_sample_is_flagged_and_held(
    stream: StreamingEstimator, bad: float, flag: SampleFlag
) -> None:
    t, x = _clean(60)
    for i in range(50):
        good = stream.step(t[i], x[i]).values.copy()
    sample = x[50].copy()
    sample[3] = bad
    e = stream.step(t[50], sample)
    assert e.flags & flag and e.health is Health.DEGRADED
    assert np.all(np.isfinite(e.values)) and np.array_equal(e.values, good)
    assert np.isnan(e.raw).all()
    e = stream.step(t[51], x[51])  # the history holds the previous sample in the bad one's slot
    assert e.flags & SampleFlag.FILLED_HISTORY and e.health is Health.DEGRADED


def test_a_wrong_length_sample_does_not_raise(stream: StreamingEstimator) -> None:
    t, x = _clean(3)
    stream.step(t[0], x[0])
    e = stream.step(t[1], [1.0, 2.0])
    assert e.flags & SampleFlag.NONFINITE


def test_backwards_time_drops_the_sample(stream: StreamingEstimator, ours_est: Any) -> None:
    t, x = _clean(80)
    ref = StreamingEstimator(RuntimeModel.from_estimator(ours_est), post_filter=False)
    for i in range(60):
        ref.step(t[i], x[i])
        stream.step(t[i], x[i])
    e = stream.step(t[30], x[5] * 3)
    assert e.flags & SampleFlag.TIME_BACKWARDS and e.health is Health.DEGRADED
    assert stream.step(math.nan, x[5]).flags & SampleFlag.TIME_BACKWARDS
    for i in range(60, 80):  # the dropped samples left no trace
        assert np.array_equal(stream.step(t[i], x[i]).values, ref.step(t[i], x[i]).values)


def test_a_gap_fills_the_history_and_turns_stale(stream: StreamingEstimator) -> None:
    t, x = _clean(200)
    for i in range(50):
        stream.step(t[i], x[i])
    assert stream.health_at(t[49] + 0.03) is Health.OK
    assert stream.health_at(t[49] + 0.06) is Health.STALE  # default stale after 50 ms
    values, health = stream.peek(t[49] + 0.06)
    assert health is Health.STALE and np.all(np.isfinite(values))
    e = stream.step(t[57], x[57])  # 7 samples missing
    assert e.flags & SampleFlag.GAP and e.flags & SampleFlag.FILLED_HISTORY
    assert e.health is Health.DEGRADED
    ring = stream._ring_len
    for i in range(58, 57 + ring - 1):
        assert stream.step(t[i], x[i]).health is Health.DEGRADED
    assert stream.step(t[56 + ring], x[56 + ring]).health is Health.OK


def test_stale_after_is_configurable(ours_est: Any) -> None:
    se = StreamingEstimator(
        RuntimeModel.from_estimator(ours_est), post_filter=False, stale_after_s=0.02
    )
    t, x = _clean(10)
    for i in range(5):
        se.step(t[i], x[i])
    for i in range(5, 8):
        e = se.step(t[i], [math.nan] * 6)
    assert e.health is Health.STALE  # 30 ms without a good sample


def test_outputs_are_clamped_to_the_motion_range(ours_est: Any) -> None:
    rm = RuntimeModel.from_estimator(ours_est)
    mean = rm.target_mean.copy()
    mean[2] -= 4.0  # every speed estimate negative: 0 m/s (standing) is a plausible clamp
    se = StreamingEstimator(replace(rm, target_mean=mean), post_filter=False)
    t, x = _clean(60)
    for i in range(60):
        e = se.step(t[i], x[i])
    assert e.speed_mps == 0.0 and e.flags & SampleFlag.CLAMPED and e.health is Health.OK
    assert abs(e.ankle_velocity_dps) <= 1500.0 + 1e-9 and abs(e.ankle_angle_deg) < 50.0


def _angle_offset(ours_est: Any, offset_deg: float) -> StreamingEstimator:
    rm = RuntimeModel.from_estimator(ours_est)
    mean = rm.target_mean.copy()
    mean[4] += offset_deg  # every angle estimate shifted
    return StreamingEstimator(replace(rm, target_mean=mean), post_filter=False)


def test_an_angle_pinned_at_the_clamp_is_implausible(ours_est: Any) -> None:
    """+70 deg: every estimate at the +50 clamp. The first two (of ``pinned_ticks`` 3) pass
    clamped; from the third on the output is implausible: not accepted, so the health is
    not ok (warming: this is right after a reset) and then stale (50 ms), and the held value
    is the last accepted one."""
    se = _angle_offset(ours_est, 70.0)
    t, x = _clean(60)
    for i in range(44):  # the history is full (0.4 s) before this
        se.step(t[i], x[i])
    se.reset()
    health, flags = [], []
    for i in range(10):
        e = se.step(t[i], x[i])
        health.append(e.health)
        flags.append(e.flags)
        assert e.ankle_angle_deg == 50.0 and np.all(np.isfinite(e.values))
    assert not flags[1] & SampleFlag.IMPLAUSIBLE and flags[1] & SampleFlag.CLAMPED
    assert all(f & SampleFlag.IMPLAUSIBLE for f in flags[2:])
    # not accepted (raw NaN); the health is not ok: warming, as the history is still filling
    assert health[2] is Health.WARMING and np.isnan(se.estimate.raw).all()
    assert health[-1] is Health.STALE  # 80 ms since the last accepted estimate


@pytest.mark.parametrize("offset_deg", [500.0, math.inf])
def test_an_estimate_far_outside_or_non_finite_is_never_accepted(
    ours_est: Any, offset_deg: float
) -> None:
    """Beyond a range by more than its width (or non-finite: a weight turned NaN in RAM)
    the output is implausible at once: nothing accepted, health stale, values finite."""
    se = _angle_offset(ours_est, 0.0 if math.isinf(offset_deg) else offset_deg)
    if math.isinf(offset_deg):
        se.model.stage2[-1].bias[0] = np.nan  # the arrays the stream runs
    t, x = _clean(20)
    for i in range(20):
        e = se.step(t[i], x[i])
        assert e.flags & SampleFlag.IMPLAUSIBLE and e.health is Health.STALE
        assert np.all(np.isfinite(e.values)) and np.all(e.values == 0.0)


def test_limits_are_validated() -> None:
    from anklegait.runtime.health import LimitsError

    with pytest.raises(LimitsError, match="ankle_angle_deg"):
        MotionLimits(ankle_angle_deg=(50.0, -50.0))
    with pytest.raises(LimitsError, match="speed_mps"):
        MotionLimits(speed_mps=(0.0, math.inf))


def test_an_unused_signal_may_be_bad(stream: StreamingEstimator) -> None:
    assert stream.model.signals == ("shank_angle_sagittal_deg", "shank_rate_sagittal_dps")
    t, x = _clean(60)
    for i in range(59):
        stream.step(t[i], x[i])
    sample = x[59].copy()
    sample[1] = math.nan  # the coronal angle: not an input of this model
    e = stream.step(t[59], sample)
    assert e.flags == SampleFlag.NONE and e.health is Health.OK


def test_garbage_never_raises(ours_est: Any) -> None:
    rm = RuntimeModel.from_estimator(ours_est)
    from anklegait.runtime.replay import fit_filter_params

    se = StreamingEstimator(rm, post_filter=fit_filter_params(rm, toy_cohort(n_subjects=1)))
    rng = np.random.default_rng(0)
    t, x = _clean(400)
    junk: list[Any] = [None, "imu", [1.0] * 7, [], [math.nan] * 6, [1e300] * 6, {"a": 1}]
    for i in range(400):
        r = rng.random()
        sample: Any = x[i]
        if r < 0.2:
            sample = junk[int(rng.integers(len(junk)))]
        elif r < 0.3:
            sample = x[i] * rng.choice([-1e6, 1e6, math.inf, math.nan])
        when = t[i] if rng.random() > 0.1 else rng.choice([math.nan, -1.0, t[max(i - 5, 0)]])
        e = se.step(when, sample)
        assert np.all(np.isfinite(e.values)) and e.health in tuple(Health)
        assert abs(e.ankle_angle_deg) <= 50.0 and 0.0 <= e.speed_mps <= 5.5
        assert 0.0 <= e.phase_pct < 100.0


def test_output_speed_is_the_average_of_the_accepted_speeds(ours_est: Any, toy: Any) -> None:
    """With a post-filter: the output speed is SpeedAverage over the raw speeds the filter
    accepted and the rejected ones clipped to a band around its speed level (held otherwise);
    speed_tau_s=0 gives the filter's own speed tracker."""
    from anklegait.runtime.filter import PostFilterFit
    from anklegait.streaming.smoothing import SpeedAverage

    params = PostFilterFit(jitter_scale=1.0).fit(toy.frame, ours_est.predict(toy)).params_
    rm = RuntimeModel.from_estimator(ours_est)
    _, g = next(iter(toy.trials()))
    imu = g[list(IMU_COLUMNS)].to_numpy(copy=True)
    imu[150:153, 3] += 400.0  # a spike the filter rejects
    avg_est = StreamingEstimator(rm, post_filter=params, limits=WIDE)
    plain = StreamingEstimator(rm, post_filter=params, limits=WIDE, speed_tau_s=0.0)
    avg = SpeedAverage()
    n_rejected = 0
    for t, x in zip(g["time_s"], imu, strict=True):
        f = avg_est.filter
        level = f._x[1]  # type: ignore[union-attr]  # the speed tracker's level before
        e = avg_est.step(t, x)
        accepted = not f.rejected[1]  # type: ignore[union-attr]
        n_rejected += not accepted
        used = f.used[1]  # type: ignore[union-attr]
        if accepted:
            assert used == e.raw[1]
        elif math.isfinite(used):  # rejected: clipped to a band around the level
            assert min(level, e.raw[1]) <= used <= max(level, e.raw[1])
        expect = avg.step(float(t), float(used))
        assert e.speed_mps == pytest.approx(expect, abs=1e-12)
        p = plain.step(t, x)
        assert p.speed_mps == pytest.approx(plain.filter.value[1], abs=1e-12)  # type: ignore[union-attr]
    assert n_rejected >= 1


def test_a_negative_speed_time_constant_is_rejected(ours_est: Any) -> None:
    with pytest.raises(ValueError, match="speed_tau_s"):
        StreamingEstimator(RuntimeModel.from_estimator(ours_est), speed_tau_s=-1.0)

"""The compiled C step against the Python streaming runtime, sample by sample."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from anklegait.runtime.export.cgen import OUTPUTS, StepOptions, generate_c
from anklegait.runtime.export.host import HostModel, build_host, write_sources
from anklegait.runtime.export.report import python_reference
from anklegait.runtime.filter import PostFilterFit
from anklegait.runtime.spec import RuntimeModel
from anklegait.runtime.stream import StreamingEstimator
from tests._float import STREAM_ULPS, by_name, ulps_by_name
from tests.runtime.export.export_models import (
    inject_faults,
    jittered_times,
    random_model,
    sine_imu,
)


@pytest.fixture(scope="session")
def trained(ours_est: Any, toy: Any) -> RuntimeModel:
    """The small fitted ``ours`` network with a post-filter fitted on its toy predictions."""
    fit = PostFilterFit().fit(toy.frame, ours_est.predict(toy))
    return RuntimeModel.from_estimator(ours_est).with_post_filter(fit.params_.to_dict())


def _compare(
    model: RuntimeModel,
    t: np.ndarray,
    imu: np.ndarray,
    tmp: Path,
    options: StepOptions | None = None,
) -> dict[str, Any]:
    options = options or StepOptions()
    write_sources(generate_c(model, options), tmp)
    out, health = HostModel(build_host(tmp)).run(t, imu)
    t_us = np.rint(t * 1e6) * 1e-6  # what the C sees
    x = imu.astype(np.float32).astype(float)
    ref, ref_health = python_reference(model, t_us, x, options)
    return {
        "ulps": ulps_by_name(by_name(out, OUTPUTS), by_name(ref, OUTPUTS)),
        "health": health,
        "ref_health": ref_health,
        "finite": bool(np.isfinite(out).all()),
    }


@pytest.mark.float_compare
def test_c_step_matches_python_on_recorded_samples(
    trained: RuntimeModel, recorded: tuple[np.ndarray, np.ndarray], tmp_path: Path
) -> None:
    t, imu = recorded
    t = jittered_times(len(t))  # the recorded values on a 100 Hz clock with jitter
    res = _compare(trained, t, imu, tmp_path)
    assert max(res["ulps"].values()) <= STREAM_ULPS, res["ulps"]
    np.testing.assert_array_equal(res["health"], res["ref_health"])


@pytest.mark.float_compare
@pytest.mark.parametrize(("arch", "speed_tau_s"), [("ours", 1.5), ("paper", 1.5), ("ours", 0.0)])
def test_c_step_handles_faults_as_python(arch: str, speed_tau_s: float, tmp_path: Path) -> None:
    """NaN, infinity, out-of-range, spikes, a gap and a repeated timestamp: same outputs,
    same health, never a NaN out (with the speed average and without it)."""
    model = random_model(24, arch=arch, seed=3)
    t, imu = inject_faults(jittered_times(400, seed=2), sine_imu(400, seed=2))
    res = _compare(model, t, imu, tmp_path, StepOptions(speed_tau_s=speed_tau_s))
    assert max(res["ulps"].values()) <= STREAM_ULPS, res["ulps"]
    assert res["finite"]
    np.testing.assert_array_equal(res["health"], res["ref_health"])
    assert {0, 1} <= set(res["health"].tolist())  # faults degrade, clean samples are ok


def test_stale_after_a_long_dropout(tmp_path: Path) -> None:
    model = random_model(16, post_filter=False)
    t = jittered_times(200)
    keep = np.ones(200, bool)
    keep[100:120] = False  # 0.2 s without samples
    res = _compare(model, t[keep], sine_imu(200)[keep], tmp_path)
    np.testing.assert_array_equal(res["health"], res["ref_health"])
    assert res["health"][100] == 1  # the sample after the gap: degraded (filled history)


@pytest.mark.float_compare
@pytest.mark.parametrize("gap_s", [0.3, 1.0, 6.0])
def test_c_speed_average_across_long_gaps(
    trained: RuntimeModel, gap_s: float, tmp_path: Path
) -> None:
    """Gaps long enough for the C's 1 - e^-x to take its halving branch (x = gap / 1.5 s
    above 0.25) and its saturation: the speed still matches Python's exp."""
    n_gap = round(gap_s * 100)
    n = 500 + n_gap  # 200 samples, the gap, 300 samples
    t = jittered_times(n)
    keep = np.ones(n, bool)
    keep[200 : 200 + n_gap] = False
    imu = sine_imu(n, seed=4)
    res = _compare(trained, t[keep], imu[keep], tmp_path)
    assert res["ulps"]["speed_mps"] <= STREAM_ULPS, res["ulps"]
    np.testing.assert_array_equal(res["health"], res["ref_health"])
    # after a gap longer than the 0.4 s history the estimator is warming again (code 3);
    # after a shorter one only degraded (1); both ok (0) once the history is real again
    assert res["health"][200] == (3 if gap_s > 0.4 else 1) and res["health"][-1] == 0


@pytest.mark.float_compare
def test_c_filter_reseeds_after_dropouts_and_clips_as_python(
    trained: RuntimeModel, tmp_path: Path
) -> None:
    """Dropouts of 2, 4 and 8 samples (the ankle trackers re-seed after each) and spikes the
    filter rejects (the angle, velocity and speed then take the clipped estimate): the C's
    outputs and health are Python's."""
    n = 600
    t = jittered_times(n, seed=5)
    imu = sine_imu(n, seed=5)
    imu[[150, 320, 470], 3] += 400.0
    imu[[151, 321], 0] -= 40.0
    keep = np.ones(n, bool)
    for start, length in ((200, 2), (300, 4), (400, 8)):
        keep[start : start + length] = False
    res = _compare(trained, t[keep], imu[keep], tmp_path)
    assert max(res["ulps"].values()) <= STREAM_ULPS, res["ulps"]
    np.testing.assert_array_equal(res["health"], res["ref_health"])
    assert res["finite"]
    est = StreamingEstimator(trained)  # the paths ran: clipped estimates were taken
    clipped = 0
    for when, x in zip(t[keep], imu[keep], strict=True):
        e = est.step(when, x)
        f = est.filter
        assert f is not None
        clipped += sum(f.rejected[k] and np.isfinite(f.used[k]) for k in (1, 2, 3))
        assert np.isfinite(e.values).all()
    assert clipped >= 1


@pytest.mark.float_compare
def test_c_clips_the_speed_around_its_level_as_python(
    trained: RuntimeModel, recorded: tuple[np.ndarray, np.ndarray], tmp_path: Path
) -> None:
    """A speed test set tight (a fifth of the fitted jitter), so that many speeds are
    rejected and clipped around the speed tracker's level, some of them with the band
    widened above 1.5 m/s (``runtime.filter.CLIP_AT_LEVEL``): the C's outputs and health
    are Python's, and the network's phase rate drives the phase tracker in both."""
    from dataclasses import replace

    from anklegait.runtime.filter import FilterParams

    assert trained.post_filter is not None
    p = FilterParams.from_dict(trained.post_filter)
    tight = replace(p, jump_sd=(p.jump_sd[0], 0.2 * p.jump_sd[1], *p.jump_sd[2:]))
    model = trained.with_post_filter(tight.to_dict())
    t, imu = recorded
    t = jittered_times(len(t), seed=3)
    imu = imu.copy()
    imu[::97, 3] += 300.0
    res = _compare(model, t, imu, tmp_path)
    assert max(res["ulps"].values()) <= STREAM_ULPS, res["ulps"]
    np.testing.assert_array_equal(res["health"], res["ref_health"])
    est = StreamingEstimator(model)
    clipped = widened = 0
    for when, x in zip(t, imu, strict=True):
        f = est.filter
        assert f is not None
        level = f._x[1]
        est.step(when, x)
        if f.rejected[1] and np.isfinite(f.used[1]):
            clipped += 1
            widened += abs(level) > 1.5
    assert clipped >= 5 and widened >= 1, (clipped, widened)

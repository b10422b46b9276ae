"""The streaming time-based phase equals the offline estimator's, sample for sample."""

from __future__ import annotations

import numpy as np
import pytest

from anklegait.data.dataset import Dataset
from anklegait.models.baselines._common import ANGLE, RATE, trial_rows
from anklegait.models.baselines.time_based import TimeBasedEstimator
from anklegait.streaming.event_timer import StreamingEventTimer, _RunningRange


def _stream(timer: TimeBasedEstimator, test: Dataset) -> np.ndarray:
    frame = test.frame
    out = np.full(len(frame), np.nan)
    stream = StreamingEventTimer(timer, rate_hz=100.0)
    t, a, r = (frame[c].to_numpy(float) for c in ("time_s", ANGLE, RATE))
    for rows in trial_rows(frame):
        stream.reset()
        for i in rows:
            out[i] = stream.step(t[i], a[i], r[i])
    return out


@pytest.mark.parametrize("use_prior", [False, True])
@pytest.mark.parametrize("event", ["max", "min"])
def test_stream_matches_offline_predict(
    gait_train: Dataset, gait_test: Dataset, event: str, use_prior: bool
) -> None:
    timer = TimeBasedEstimator(event=event, use_prior=use_prior).fit(gait_train)  # type: ignore[arg-type]
    offline = timer.predict(gait_test)["phase_pct"].to_numpy()
    online = _stream(timer, gait_test)
    assert np.array_equal(np.isnan(offline), np.isnan(online))
    assert np.isfinite(online).mean() > 0.8  # it does estimate most samples
    np.testing.assert_allclose(
        online[np.isfinite(online)], offline[np.isfinite(offline)], atol=1e-9
    )


def test_running_range_equals_the_rolling_window() -> None:
    from anklegait.models.baselines._common import running_range

    values = np.random.default_rng(3).normal(size=500).cumsum()
    rr = _RunningRange(37)
    online = np.array([rr.push(v) for v in values])
    centre, half = running_range(values, 37, 1)
    np.testing.assert_allclose(online[:, 0], centre)
    np.testing.assert_allclose(online[:, 1], half)


def test_stream_needs_a_fitted_timer_and_a_rate() -> None:
    with pytest.raises(ValueError, match="fitted"):
        StreamingEventTimer(TimeBasedEstimator())
    timer = TimeBasedEstimator()
    timer.event_kind_, timer.event_phase_pct_, timer.prior_stride_s_ = "max", 95.0, 1.0
    with pytest.raises(ValueError, match="rate_hz"):
        StreamingEventTimer(timer, rate_hz=0.0)

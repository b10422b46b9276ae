"""The event-timed phase blended into the network's one sample at a time."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from anklegait.streaming.event_phase import PhaseFusionConfig


@pytest.mark.parametrize("weight", [-0.1, 1.5, float("nan")])
def test_the_weight_is_validated(weight: float) -> None:
    with pytest.raises(ValueError, match="weight"):
        PhaseFusionConfig(weight=weight)


def test_streaming_fusion_equals_the_offline_blend() -> None:
    from anklegait.models.baselines._common import ANGLE, RATE
    from anklegait.models.baselines.time_based import TimeBasedEstimator
    from anklegait.models.phase_fusion import fuse_event_phase
    from anklegait.streaming.event_phase import StreamingPhaseFusion
    from tests.models.baselines.gaitdata import SPEEDS, gait_cohort

    timer = TimeBasedEstimator().fit(gait_cohort(["a", "b"], SPEEDS, seed=1))
    test = gait_cohort(["x"], SPEEDS[:1], seed=2)
    frame = test.frame
    rng = np.random.default_rng(0)
    net = np.mod(
        np.nan_to_num(frame["phase_pct"].to_numpy(), nan=50.0) + 3 + rng.normal(0, 1, len(frame)),
        100,
    )
    pred = pd.DataFrame({"phase_pct": net})
    offline = fuse_event_phase(pred, timer.predict(test)["phase_pct"])["phase_pct"].to_numpy()
    fusion = StreamingPhaseFusion(timer)
    cols = [frame[c].to_numpy(float) for c in ("time_s", ANGLE, RATE)]
    online = np.array([fusion.step(t, a, r, p) for t, a, r, p in zip(*cols, net, strict=True)])
    np.testing.assert_allclose(online, offline, atol=1e-9)
    assert (online != net).mean() > 0.5  # the timer is in use on most samples
    assert np.isnan(fusion.step(99.0, 0.0, 0.0, float("nan")))  # no network phase: none out


def test_the_json_form_drives_the_same_timer_as_the_fitted_estimator() -> None:
    """``streaming_fusion`` of ``event_phase_params`` (no estimator object) steps as the
    fusion of the fitted estimator itself; ``models.phase_fusion.event_timer`` gives that
    estimator back."""
    from anklegait.models.baselines._common import ANGLE, RATE
    from anklegait.models.baselines.time_based import TimeBasedEstimator
    from anklegait.models.phase_fusion import event_timer
    from anklegait.streaming.event_phase import (
        StreamingPhaseFusion,
        event_phase_params,
        streaming_fusion,
    )
    from tests.models.baselines.gaitdata import SPEEDS, gait_cohort

    timer = TimeBasedEstimator(use_prior=True).fit(gait_cohort(["a", "b"], SPEEDS, seed=1))
    params = event_phase_params(timer, PhaseFusionConfig(weight=0.6))
    frame = gait_cohort(["x"], SPEEDS[:1], seed=2).frame
    cols = [frame[c].to_numpy(float) for c in ("time_s", ANGLE, RATE)]
    direct = StreamingPhaseFusion(timer, PhaseFusionConfig(weight=0.6))
    from_json = streaming_fusion(params)
    a = [direct.step(t, x, r, 50.0) for t, x, r in zip(*cols, strict=True)]
    b = [from_json.step(t, x, r, 50.0) for t, x, r in zip(*cols, strict=True)]
    np.testing.assert_array_equal(a, b)
    assert event_phase_params(event_timer(params), PhaseFusionConfig(weight=0.6)) == params
    with pytest.raises(ValueError, match="missing field"):
        streaming_fusion({k: v for k, v in params.items() if k != "depth"})

"""The network's phase blended with the event-timed phase on the circle."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from anklegait.models.phase_fusion import circular_blend_pct, fuse_event_phase
from anklegait.streaming.event_phase import PhaseFusionConfig
from tests.models.baselines.gaitdata import SPEEDS, gait_cohort


def test_blend_lies_on_the_short_arc_and_weights_its_ends() -> None:
    assert circular_blend_pct(10.0, 20.0, 0.5) == pytest.approx(15.0)
    assert circular_blend_pct(95.0, 5.0, 0.5) % 100 == pytest.approx(0.0, abs=1e-9)
    a, b = np.array([12.0, 99.0]), np.array([40.0, 3.0])
    assert circular_blend_pct(a, b, 1.0) == pytest.approx(a)
    assert circular_blend_pct(a, b, 0.0) == pytest.approx(b)
    # between its ends, nearer the heavier one
    assert 10.0 < circular_blend_pct(10.0, 20.0, 0.7) < 15.0


def test_fusion_changes_only_the_phase_and_only_where_the_timer_estimates() -> None:
    pred = pd.DataFrame(
        {"phase_pct": [10.0, 50.0, 98.0], "speed_mps": [1.0, 2.0, 3.0], "ankle_angle_deg": 1.0}
    )
    timed = np.array([np.nan, 60.0, 2.0])
    out = fuse_event_phase(pred, timed, PhaseFusionConfig(weight=0.5))
    assert out["phase_pct"].tolist() == pytest.approx([10.0, 55.0, 0.0], abs=1e-9)
    pd.testing.assert_frame_equal(out.drop(columns="phase_pct"), pred.drop(columns="phase_pct"))
    assert pred["phase_pct"].tolist() == [10.0, 50.0, 98.0]  # the input is not changed
    with pytest.raises(ValueError, match="shape"):
        fuse_event_phase(pred, timed[:2])


def test_a_biased_network_phase_loses_the_timers_share_of_its_bias() -> None:
    truth = np.mod(np.arange(0.0, 500.0, 0.7), 100.0)
    pred = pd.DataFrame({"phase_pct": np.mod(truth + 5.0, 100.0)})  # a 5 % per-trial bias
    out = fuse_event_phase(pred, truth, PhaseFusionConfig(weight=0.7))
    err = (out["phase_pct"].to_numpy() - truth + 50.0) % 100.0 - 50.0
    assert np.abs(err).max() < 0.3 * 5.0 + 0.05 and np.abs(err).min() > 1.4


def test_fit_event_phase_uses_the_recordings_only() -> None:
    """With synthetic rows beside recordings, the timer is fitted on the recordings (as the
    strict protocol fits it); with no recordings, on everything."""
    from anklegait.data.dataset import Dataset
    from anklegait.models.phase_fusion import fit_event_phase

    real = gait_cohort(["a", "b"], SPEEDS, seed=1)
    fake = gait_cohort(["c"], SPEEDS[:2], seed=5)
    real_f, fake_f = real.frame.copy(), fake.frame.copy()
    real_f["source"], fake_f["source"] = "opensim", "synthetic"
    fake_f["phase_pct"] = (fake_f["phase_pct"] + 30.0) % 100.0  # a different event phase
    mixed = Dataset(pd.concat([real_f, fake_f], ignore_index=True))
    alone = fit_event_phase(Dataset(real_f))
    assert fit_event_phase(mixed) == alone
    assert fit_event_phase(Dataset(fake_f))["event_phase_pct"] != alone["event_phase_pct"]

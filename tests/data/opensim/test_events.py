"""Tests of heel-strike detection (plates, kinematics) and of the phase."""

from __future__ import annotations

import numpy as np
import pytest

from anklegait.data.opensim import events as ev


def _grf(t: np.ndarray, strikes: list[float], contact_s: float = 0.6) -> np.ndarray:
    f = np.zeros_like(t)
    for s in strikes:
        inside = (t >= s) & (t < s + contact_s)
        f[inside] = 700 * np.sin(np.pi * (t[inside] - s) / contact_s)
    return f


def test_grf_hysteresis_finds_onsets_and_ignores_bounces() -> None:
    t = np.arange(0, 4, 0.001)
    f = _grf(t, [0.5, 1.6, 2.7])
    rng = np.random.default_rng(1)
    f += rng.normal(0, 3, t.size)  # noise around the thresholds must not add strikes
    f[(t > 3.5) & (t < 3.52)] = 35  # a blip between the thresholds is no contact
    strikes = ev.grf_heel_strikes(t, f)
    assert strikes.size == 3
    # 20 N is reached 4.5 ms after the true onset of this force shape
    np.testing.assert_allclose(strikes, [0.5, 1.6, 2.7], atol=0.01)


def test_foot_already_on_plate_is_not_a_strike() -> None:
    t = np.arange(0, 2, 0.001)
    f = _grf(t, [-0.2, 1.0])
    assert ev.grf_heel_strikes(t, f) == pytest.approx([1.0], abs=0.01)


def test_thresholds_validated() -> None:
    with pytest.raises(ValueError, match="off_n < on_n"):
        ev.GrfThresholds(on_n=10, off_n=20)


def test_kinematic_strikes_at_heel_forward_peaks() -> None:
    t = np.arange(0, 5, 0.01)
    ahead = 0.3 * np.cos(2 * np.pi * (t - 0.733))  # peaks at 0.733 + k s
    strikes = ev.kinematic_heel_strikes(t, ahead)
    np.testing.assert_allclose(strikes, 0.733 + np.arange(5)[: strikes.size], atol=0.002)
    assert strikes.size == 5


def test_phase_linear_partial_strides_not_invented() -> None:
    t = np.arange(0, 3.5, 0.01)
    ph = ev.phase_from_strikes(t, np.array([0.5, 1.5, 2.5]))
    assert ph.heel_strike.sum() == 3
    assert np.isnan(ph.phase_pct[t < 0.495]).all() and not ph.stride_valid[t > 2.505].any()
    assert ph.phase_pct[50] == 0.0 and ph.phase_pct[100] == pytest.approx(50.0)
    assert ph.stride_index.max() == 1 and np.nanmax(ph.phase_pct) < 100.0


def test_stride_with_missed_strike_is_invalid() -> None:
    t = np.arange(0, 4, 0.01)
    ph = ev.phase_from_strikes(
        t, np.array([0.5, 2.5, 3.5]), contralateral_s=np.array([1.0, 2.0, 3.0])
    )
    assert not ph.stride_valid[(t > 0.5) & (t < 2.5)].any()
    assert ph.stride_valid[(t > 2.5) & (t < 3.49)].all()


def test_merge_keeps_plates_and_fills_with_shifted_kinematics() -> None:
    merged = ev.merge_strikes(np.array([1.0]), np.array([0.0, 0.96, 2.0]), 0.15, bias_s=-0.04)
    np.testing.assert_allclose(merged, [0.04, 1.0, 2.04])


def test_heel_landing_after_forward_peak() -> None:
    t = np.arange(0, 3, 0.01)
    ahead = 0.3 * np.cos(2 * np.pi * (t - 0.5))  # forward peaks at 0.5, 1.5, 2.5 s
    phase = (t - 0.5) % 1.0
    # the heel descends at 0.5 m/s for 60 ms after each peak, then rests
    height = 0.05 - 0.5 * np.clip(phase, 0.0, 0.06) + 0.5 * np.clip(phase - 0.6, 0.0, 0.06)
    strikes = ev.heel_landing_strikes(t, ahead, height)
    np.testing.assert_allclose(strikes[:2], [0.56, 1.56], atol=0.011)
    params = ev.KinematicEventParams(method="heel_forward")
    np.testing.assert_allclose(
        ev.heel_landing_strikes(t, ahead, height, params)[:2], [0.5, 1.5], atol=0.002
    )
    with pytest.raises(ValueError, match="method must be"):
        ev.KinematicEventParams(method="toe")


def test_kinematic_vs_plate_timing_on_shared_data(shared_import: object) -> None:
    """Kinematic (heel landing) strikes against plate strikes: bound the error in frames."""
    errors: dict[str, list[float]] = {"run": [], "walk": []}
    for report in shared_import.reports:  # type: ignore[attr-defined]
        for side in ("right", "left"):
            errors[report["task"]] += report[side].get("kinematic_minus_plate_frames", [])
    run, walk = np.asarray(errors["run"]), np.asarray(errors["walk"])
    assert run.size > 100 and walk.size >= 10
    # measured: walk +1.3 +- 1.0 frames (max 3.7), run +5.0 +- 0.6 (later: forefoot landing)
    assert abs(walk.mean()) < 3.0 and np.abs(walk).max() < 6.0 and walk.std() < 2.0
    assert 0.0 < run.mean() < 8.0 and run.std() < 1.5

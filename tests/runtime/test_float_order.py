"""The float comparisons hold when the summation order changes, and still catch real defects.

Two float32 implementations of one network differ in the order they add a dot product's
terms (SIMD width, blocking, threads). These tests change that order on purpose (reversed and
blocked reductions in numpy, torch with one and with two threads) and require the outcome to
stay within the suite's tolerance (``tests/_float.py``); then they show the same tolerance
rejecting a defect far smaller than any that matters to the ankle.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
import torch

from anklegait.data.dataset import Dataset
from anklegait.runtime import RuntimeModel
from anklegait.runtime.spec import Dense
from anklegait.streaming.windows import window_inputs
from tests._float import EPS32, NETWORK_ULPS, assert_ulps, ulps, ulps_by_name

pytestmark = pytest.mark.float_compare


def _dense_blocked(layer: Dense, h: np.ndarray, block: int, reverse: bool) -> np.ndarray:
    """``layer(h)`` with the dot products summed block by block (float32), optionally with
    the blocks (and the terms inside each block) in reverse order."""
    w = layer.weight.T.astype(np.float32)
    starts = list(range(0, w.shape[0], block))
    acc = np.zeros((h.shape[0], w.shape[1]), np.float32)
    for s in reversed(starts) if reverse else starts:
        idx = np.arange(s, min(s + block, w.shape[0]))
        idx = idx[::-1] if reverse else idx
        for i in idx:  # one term at a time: a sequential sum in this order
            acc = (acc + np.outer(h[:, i], w[i]).astype(np.float32)).astype(np.float32)
    y = (acc + layer.bias).astype(np.float32)
    return np.maximum(y, np.float32(0.0)) if layer.relu else y


def _predict_blocked(
    rm: RuntimeModel, x: np.ndarray, block: int, reverse: bool
) -> dict[str, np.ndarray]:
    """:meth:`RuntimeModel.predict_windows` with :func:`_dense_blocked` layers."""
    xn = rm.normalize(x)
    h = xn
    for layer in rm.stage1:
        h = _dense_blocked(layer, h, block, reverse)
    mid = h
    h = np.concatenate([xn, mid], axis=-1) if rm.stage2_takes_input else mid
    for layer in rm.stage2:
        h = _dense_blocked(layer, h, block, reverse)
    return rm.decode(mid, h)


@pytest.mark.parametrize("arch", ["ours", "paper"])
@pytest.mark.parametrize(("block", "reverse"), [(1, True), (8, False), (8, True), (64, True)])
def test_reordered_sums_stay_within_the_network_tolerance(
    arch: str, block: int, reverse: bool, toy: Dataset, request: pytest.FixtureRequest
) -> None:
    est = request.getfixturevalue(f"{arch}_est")
    rm = RuntimeModel.from_estimator(est)
    x = window_inputs(toy.frame, est.config_.window)[::7]
    reordered = _predict_blocked(rm, x, block, reverse)
    got = assert_ulps(reordered, rm.predict_windows(x), NETWORK_ULPS)
    assert max(got.values()) > 0.0  # the order did change the last bits


@pytest.mark.parametrize("arch", ["ours", "paper"])
def test_torch_with_one_and_two_threads_stays_within_the_tolerance(
    arch: str, toy: Dataset, request: pytest.FixtureRequest
) -> None:
    est = request.getfixturevalue(f"{arch}_est")
    rm = RuntimeModel.from_estimator(est)
    runtime = rm.predict_windows(window_inputs(toy.frame, est.config_.window))
    before = torch.get_num_threads()
    try:
        for threads in (1, 2):
            torch.set_num_threads(threads)
            pred = est.predict(toy)
            assert_ulps(runtime, {c: pred[c].to_numpy() for c in pred.columns}, NETWORK_ULPS)
    finally:
        torch.set_num_threads(before)


def test_the_tolerance_rejects_a_hundredth_of_a_degree_per_second(
    ours_est: Any, toy: Dataset
) -> None:
    """A 0.01 deg/s slip on one sample of the velocity, or 1e-3 % of phase, fails; the
    issue's 373 deg/s departure of the device's velocity fails by millions of ulps."""
    rm = RuntimeModel.from_estimator(ours_est)
    ref = rm.predict_windows(window_inputs(toy.frame, ours_est.config_.window))
    for name, slip in (("ankle_velocity_dps", 0.01), ("phase_pct", 1e-3)):
        bad = {k: v.copy() for k, v in ref.items()}
        bad[name][len(bad[name]) // 2] += slip
        assert ulps_by_name(bad, ref)[name] > NETWORK_ULPS, name
    far = ref["ankle_velocity_dps"] + 373.0
    assert ulps(far, ref["ankle_velocity_dps"]) > 1e6


def test_ulps_are_of_the_largest_magnitude_and_the_circle() -> None:
    ref = np.array([300.0, 2.0, -0.5])
    one = 300.0 * EPS32
    assert ulps(ref + np.array([0.0, one, 0.0]), ref) == pytest.approx(1.0)  # scale: 300, not 2
    assert ulps([0.5], [0.25]) == pytest.approx(0.25 / EPS32)  # below 1: absolute
    assert ulps([99.99999], [0.0], period=100.0) < 2.0  # across the wrap of the phase
    assert ulps([np.nan, 1.0], [np.nan, 1.0]) == 0.0
    assert ulps([np.nan], [1.0]) == np.inf

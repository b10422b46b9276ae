"""Fault injection: seeded, at the documented rates and sizes."""

from __future__ import annotations

import numpy as np
import pytest

from anklegait.runtime.inject import Injection, InjectionError


def _imu(n: int = 20_000) -> np.ndarray:
    t = np.arange(n) / 100.0
    return np.column_stack([np.sin(t * (k + 1)) * (10 + k) for k in range(6)])


def test_same_seed_same_faults_other_seed_other_faults() -> None:
    inj = Injection.parse("noise,spikes,drops,nans")
    a, ka = inj.apply(_imu(), seed=1, trial=0)
    b, kb = inj.apply(_imu(), seed=1, trial=0)
    c, _ = inj.apply(_imu(), seed=2, trial=0)
    assert np.array_equal(a, b, equal_nan=True) and np.array_equal(ka, kb)
    assert not np.array_equal(a, c, equal_nan=True)


def test_rates_and_sizes() -> None:
    x = _imu()
    sd = x.std(axis=0)
    noisy, keep = Injection(kinds=("noise",)).apply(x, 0, 0)
    assert keep.all()
    assert np.std(noisy - x, axis=0) == pytest.approx(0.1 * sd, rel=0.05)
    spiky, _ = Injection(kinds=("spikes",)).apply(x, 0, 0)
    hit = np.abs(spiky - x) > 1e-9
    rows = hit.any(axis=1)
    assert rows.mean() == pytest.approx(0.01, rel=0.25)
    assert set(hit[rows].sum(axis=1)) == {3}  # one packet: three angles or three rates
    assert np.allclose(np.abs(spiky - x)[hit], (8.0 * np.broadcast_to(sd, x.shape))[hit])
    _, keep = Injection(kinds=("drops",), drop_max=10).apply(x, 0, 0)
    runs = np.diff(np.flatnonzero(np.diff(np.r_[1, keep.astype(int), 1]) != 0))[::2]
    assert 0.005 < 1 - keep.mean() < 0.05 and runs.max() <= 20  # overlapping runs may merge
    nans, _ = Injection(kinds=("nans",)).apply(x, 0, 0)
    assert np.isnan(nans).all(axis=1).mean() == pytest.approx(0.002, rel=0.4)


def test_bad_parameters_are_named() -> None:
    with pytest.raises(InjectionError, match="--inject"):
        Injection.parse("noise,glitches")
    with pytest.raises(InjectionError, match="spike_rate"):
        Injection(kinds=("spikes",), spike_rate=1.5)
    assert Injection.parse("").kinds == ()

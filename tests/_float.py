"""Comparisons of two float implementations, in float32 ulps of each output's magnitude.

Why the output's largest magnitude and not each value: a float32 network output is a dot
product ``sum_i w_i h_i + b`` whose rounding error is bounded by about ``n * eps * sum_i |w_i
h_i|`` (Higham, *Accuracy and Stability of Numerical Algorithms*, 2002, §3.1). That bound does
not shrink when the sum crosses zero, so an ankle velocity of 2 deg/s carries the rounding of
the 300 deg/s it swings through. The unit is therefore one float32 ulp of the largest |value|
the reference takes over the series (at least 1, so that values below 1 are compared
absolutely): ``eps32 * max(1, max |reference|)``. Another CPU's kernels (AVX-512, AVX2, SSE),
another thread count or another summation order move the last bits, not this scale.

A phase is compared on its circle; its magnitude is its period.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from numpy.typing import ArrayLike

#: One float32 ulp of 1.0 (2**-23).
EPS32 = float(np.finfo(np.float32).eps)
#: Two float32 evaluations of one network (torch, numpy, onnxruntime, the generated C's
#: forward pass): at most 3.4 ulps measured (AMD EPYC; ATEN_CPU_CAPABILITY default and avx2;
#: one and two torch threads; reversed and blocked sums in tests/runtime/test_float_order.py).
#: Sixteen leaves room for other kernels; a 0.01 deg/s slip of a 127 deg/s velocity is 660.
NETWORK_ULPS = 16.0
#: The same generated C on two FPUs (x86-64 host build and the emulated Cortex-M4F): the
#: compilers contract and order float32 operations differently; at most 9.1 ulps measured.
C_ULPS = 32.0
#: The float32 C step against the Python stream (float32 network, float64 post-processing):
#: at most 11 ulps on the four values, 56 on the phase rate's running average after a 6 s
#: gap (its float32 state carries a rounding per step).
STREAM_ULPS = 64.0
#: Outputs compared on a circle, with their period.
PERIODS: dict[str, float] = {"phase_pct": 100.0}


def ulps(actual: ArrayLike, expected: ArrayLike, period: float | None = None) -> float:
    """Largest ``|actual - expected|`` in float32 ulps of ``max(1, max |expected|)`` (or of
    ``period`` for a circular value). Both NaN counts as equal, one NaN as infinitely far."""
    a = np.asarray(actual, dtype=np.float64).ravel()
    e = np.asarray(expected, dtype=np.float64).ravel()
    if a.shape != e.shape:
        raise ValueError(f"shapes differ: {a.shape} vs {e.shape}")
    d = a - e
    if period is not None:
        d = np.mod(d + 0.5 * period, period) - 0.5 * period
    both_nan = np.isnan(a) & np.isnan(e)
    d = np.where(both_nan, 0.0, np.where(np.isnan(d), np.inf, np.abs(d)))
    finite = e[np.isfinite(e)]
    scale = period if period is not None else max(1.0, float(np.abs(finite).max(initial=0.0)))
    return float(d.max(initial=0.0)) / (EPS32 * scale)


def by_name(values: ArrayLike, names: tuple[str, ...]) -> dict[str, np.ndarray]:
    """The columns of an ``(n, len(names))`` array (e.g. the generated C's outputs) by name."""
    arr = np.asarray(values, dtype=np.float64)
    return {name: arr[:, k] for k, name in enumerate(names)}


def ulps_by_name(
    actual: Mapping[str, ArrayLike], expected: Mapping[str, ArrayLike]
) -> dict[str, float]:
    """:func:`ulps` of every output ``expected`` names (phase on its circle)."""
    return {k: ulps(actual[k], expected[k], PERIODS.get(k)) for k in expected}


def assert_ulps(
    actual: Mapping[str, ArrayLike], expected: Mapping[str, ArrayLike], max_ulps: float
) -> dict[str, float]:
    """Assert every output is within ``max_ulps`` (see the module docstring); return them."""
    got = ulps_by_name(actual, expected)
    assert max(got.values()) <= max_ulps, {k: round(v, 2) for k, v in got.items()}
    return got

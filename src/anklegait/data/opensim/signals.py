"""Signal helpers for the importer: zero-lag low-pass, resampling, smoothed derivatives."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.interpolate import CubicSpline
from scipy.signal import butter, filtfilt, savgol_filter

Array = NDArray[np.float64]


def lowpass(x: Array, rate_hz: float, cutoff_hz: float | None, order: int = 4) -> Array:
    """Zero-lag Butterworth low-pass along axis 0 (no filtering when ``cutoff_hz`` is None
    or not below the Nyquist frequency)."""
    if cutoff_hz is None or cutoff_hz >= 0.5 * rate_hz or x.shape[0] < 16:
        return np.asarray(x, dtype=float)
    b, a = butter(order // 2, cutoff_hz / (0.5 * rate_hz))
    return np.asarray(
        filtfilt(b, a, x, axis=0, padlen=min(x.shape[0] - 1, 3 * max(len(a), len(b))))
    )


def resample(time_s: Array, x: Array, new_time_s: Array) -> Array:
    """Cubic-spline interpolation of ``x`` (N, ...) sampled at ``time_s`` onto ``new_time_s``."""
    return np.asarray(CubicSpline(time_s, x, axis=0)(new_time_s))


def uniform_grid(time_s: Array, rate_hz: float) -> Array:
    """A grid at ``rate_hz`` from the first to the last sample (inclusive when it fits)."""
    n = int(np.floor((time_s[-1] - time_s[0]) * rate_hz + 1e-6)) + 1
    return np.asarray(time_s[0] + np.arange(n) / rate_hz)


def derivative(x: Array, rate_hz: float, window_s: float = 0.09) -> Array:
    """Smoothed time derivative (units/s): Savitzky-Golay, cubic, ``window_s`` long."""
    n = x.shape[0]
    window = max(5, round(window_s * rate_hz) | 1)
    if n < window:
        return np.gradient(x, 1.0 / rate_hz, axis=0)
    return np.asarray(savgol_filter(x, window, 3, deriv=1, delta=1.0 / rate_hz, axis=0))

"""What the post-filter buys: RMSE with and without it under injected faults, and its delay.

For each condition (clean, or an :class:`Injection`) the faulty stream (the same seed) is
replayed with the filter and without it (both with the runtime's speed average, so the
difference is the filter's); the RMSE of each output (``anklegait.evaluation.metrics``) and the
number of rejected samples are compared. The delay the filter adds is the lag (ms) that
maximises the cross-correlation between the filtered and the unfiltered estimate of each
output (phase as the unit vector ``(cos, sin)``), pooled over trials, with parabolic
sub-sample interpolation. Cross-correlation finds the lag of the signal the two share; for an
output whose estimate varies mostly by noise (speed on constant-speed trials) it says little,
so :func:`step_delays_ms` also gives each output's 50 % step-response time.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from anklegait.data.dataset import Dataset
from anklegait.runtime.filter import FilterParams
from anklegait.runtime.inject import Injection
from anklegait.runtime.replay import replay, trial_rate_hz
from anklegait.runtime.spec import RuntimeModel
from anklegait.runtime.stream import STREAM_OUTPUTS
from anklegait.streaming.smoothing import SmootherConfig, SpeedAverage

#: The demo's conditions: name -> ``--inject`` value.
CONDITIONS: dict[str, str] = {
    "clean": "",
    "noise": "noise",
    "spikes": "spikes",
    "drops": "drops",
    "noise+spikes+drops+nans": "noise,spikes,drops,nans",
}
MAX_LAG_S = 0.3


def filter_effect(
    model: RuntimeModel,
    params: FilterParams,
    test: Dataset,
    seed: int = 0,
    conditions: dict[str, str] | None = None,
) -> list[dict[str, Any]]:
    """One row per condition: RMSE per output without/with the filter, delay (ms) per output,
    rejected samples (with the filter) and the share of samples flagged or dropped."""
    from anklegait.evaluation.metrics import compute_metrics

    rows = []
    for name, kinds in (conditions or CONDITIONS).items():
        inj = Injection.parse(kinds)
        filt = replay(model, test, post_filter=params, inject=inj, seed=seed)
        unfiltered = replay(model, test, post_filter=False, inject=inj, seed=seed).pred
        m_raw = compute_metrics(test.frame, unfiltered)
        m_filt = compute_metrics(test.frame, filt.pred)
        rows.append(
            {
                "condition": name,
                "inject": kinds,
                "n_samples": int(m_raw["n_samples"]),
                "rmse_unfiltered": dict(m_raw["rmse"]),
                "rmse_filtered": dict(m_filt["rmse"]),
                "delay_ms": delays_ms(test, unfiltered, filt.pred),
                "rejected_samples": filt.rejected_samples,
                "rejected_share": filt.rejected_samples / max(filt.n_steps, 1),
                "rejected_by_output": filt.rejected_by_output,
                "flagged_share": filt.flagged_samples / max(filt.n_steps, 1),
                "dropped_samples": filt.dropped_samples,
                "median_step_us": filt.median_step_us,
                "max_step_us": filt.max_step_us,
            }
        )
    return rows


def step_delays_ms(
    params: FilterParams,
    rate_hz: float = 100.0,
    speed_tau_s: float = SmootherConfig().speed_tau_s,
) -> dict[str, float]:
    """Time (ms) each non-phase output takes to cover 50 % of a small step (one ``jump_sd``,
    which the test accepts): the post-filter's tracker, and for speed the runtime's speed
    average (``speed_tau_s``; 0: the tracker); phase: the lag behind a constant-rate ramp."""
    from anklegait.runtime.filter import PostFilter

    n = int(2.0 * rate_hz)
    t = np.arange(2 * n) / rate_hz
    out = {}
    for k, col in enumerate(STREAM_OUTPUTS):
        raw = np.zeros((2 * n, len(STREAM_OUTPUTS)))
        raw[:, 0] = np.mod(100.0 * t, 100.0)  # a 1 s stride
        if k == 0:
            filt, _ = PostFilter(params, rate_hz).run(
                t, raw, phase_rate_pct_s=np.full(2 * n, 100.0)
            )
            lag_pct = np.mod(raw[n:, 0] - filt[n:, 0] + 50.0, 100.0) - 50.0
            out[col] = float(1000.0 * np.mean(lag_pct) / 100.0)
            continue
        step = params.jump_sd[k]
        raw[n:, k] = step
        filt, _ = PostFilter(params, rate_hz).run(t, raw)
        if col == "speed_mps" and speed_tau_s > 0:
            avg = SpeedAverage(speed_tau_s, SmootherConfig().warmup_s)
            filt[:, k] = [avg.step(float(ti), float(z)) for ti, z in zip(t, raw[:, k], strict=True)]
        half = np.flatnonzero(filt[n:, k] >= 0.5 * step)
        out[col] = float(1000.0 * (half[0] if len(half) else n) / rate_hz)
    return out


def delays_ms(test: Dataset, unfiltered: pd.DataFrame, filtered: pd.DataFrame) -> dict[str, float]:
    """Lag (ms) of ``filtered`` behind ``unfiltered`` per output (positive: filtered later)."""
    out = {}
    for k, col in enumerate(STREAM_OUTPUTS):
        cov: np.ndarray | None = None
        rates = []
        for _, g in test.trials():
            rate = trial_rate_hz(g["time_s"].to_numpy())
            rates.append(rate)
            n_lag = max(1, int(MAX_LAG_S * rate))
            a = unfiltered.loc[g.index, col].to_numpy(dtype=float)
            b = filtered.loc[g.index, col].to_numpy(dtype=float)
            c = _xcov(a, b, n_lag, phase=k == 0)
            cov = c if cov is None else cov[: len(c)] + c[: len(cov)]
        if cov is None or not np.isfinite(cov).any():
            out[col] = float("nan")
            continue
        out[col] = 1000.0 * _peak(cov) / float(np.median(rates))
    return out


def _xcov(a: np.ndarray, b: np.ndarray, n_lag: int, phase: bool) -> np.ndarray:
    """Sum over t of a(t - lag) · b(t) (mean removed, finite pairs), lags -n_lag..n_lag."""
    if phase:
        ang_a, ang_b = 2 * np.pi * a / 100.0, 2 * np.pi * b / 100.0
        return _xcov(np.cos(ang_a), np.cos(ang_b), n_lag, False) + _xcov(
            np.sin(ang_a), np.sin(ang_b), n_lag, False
        )
    ok = np.isfinite(a) & np.isfinite(b)
    if ok.sum() < 3 * n_lag:
        return np.zeros(2 * n_lag + 1)
    a = np.where(ok, a - a[ok].mean(), 0.0)
    b = np.where(ok, b - b[ok].mean(), 0.0)
    n = len(a)

    def dot(lag: int) -> float:
        return float(np.dot(a[: n - lag], b[lag:]) if lag >= 0 else np.dot(a[-lag:], b[: n + lag]))

    return np.array([dot(lag) for lag in range(-n_lag, n_lag + 1)])


def _peak(c: np.ndarray) -> float:
    """Arg-max of ``c`` (lags ``-n..n``) with parabolic interpolation, in samples."""
    i = int(np.argmax(c))
    n = (len(c) - 1) // 2
    if 0 < i < len(c) - 1:
        den = c[i - 1] - 2 * c[i] + c[i + 1]
        if den < 0:
            return i - n + 0.5 * (c[i - 1] - c[i + 1]) / den
    return float(i - n)

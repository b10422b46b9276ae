"""The post-filter of seed §IV.B: Lipschitz bound + hypothesis test, then smoothing.

The paper: "because the inputs and outputs of the system follow the Lipschitz condition ...
the restriction on adjacent outputs filters out big accidental errors". Here, per output ``k``
(phase %, speed m/s, ankle angle deg, ankle velocity deg/s):

**Bound** (:class:`PostFilterFit`). ``L_k`` = the ``quantile`` (default 0.999) of
``|y_i - y_{i-1}| / (t_i - t_{i-1})`` over consecutive labelled samples of the training
trials (phase differences on the circle). ``sigma_k`` = the RMS of the estimate's error jump
``(ŷ_i - ŷ_{i-1}) - (y_i - y_{i-1})`` over the same pairs (the jitter of the estimator),
times ``jitter_scale`` (:data:`JITTER_SCALE` = 3): fitted on the network's own training rows
the jitter is about a third of what it is on people it never saw, and a test set by it
rejects 5 % of their clean samples.

**Test.** Against the last accepted estimate ``ŷ_ref`` (at ``t_ref``): the excess jump
``e = |ŷ_t - ŷ_ref| - L_k (t - t_ref)``. Under H0 (the estimate is valid) the true change is
within ``L_k (t - t_ref)``, so ``e <= |error jump| ~ |N(0, sigma_k²)|``: a one-sided z-test
rejects when ``e / sigma_k > z_crit`` with ``z_crit = Φ⁻¹(1 - alpha / (2 · 4))``, which bounds
the false-rejection rate by ``alpha / 4`` per output and (Bonferroni) ``alpha`` per sample
(default 0.001). The bound holds for the jitter; true changes above the ``quantile`` add
at most ``1 - quantile`` per output. The rate measured on the fit data is stored as
``false_rejection_rate`` (heavier tails than Gaussian make it larger than ``alpha``). A
rejected phase is not used: its tracker coasts at its rate. A rejected speed, ankle angle or
velocity is clipped to the test's band, ``ŷ_ref ± (L_k (t - t_ref) + z_crit sigma_k)``, and
the tracker (and the speed average) takes the clipped value; the reference stays (a bounded
influence, as a Huber M-estimator: on the strict folds ignoring them cost the ankle 0.9 % and
the speed 1.9 % under sensor noise, where most rejections are the wearer's larger jitter,
not corrupt estimates). The speed (:data:`CLIP_AT_LEVEL`) is clipped around its tracker's
level instead, the smoothed speed before this sample, to the band times
``max(1, |level| / 1.5 m/s)``: its estimate on runners jitters in proportion to the speed,
and clipped towards the last accepted estimate (one noisy sample) it lost 1.2 % under sensor
noise on the strict folds (around the level with the plain band 0.6 %, nearly all of it on
the runners); now +0.004 %, and under spikes -10 % instead of -7 % (docs/runtime.md).
After ``reacquire_s`` without an accepted value the next estimate is accepted again (it
becomes the new reference and updates the smoother), so a real change is never locked out.
While the estimator's history is still filling after a reset (``warmup``), estimates pass
untested and restart the smoothers.

**Smoothing.** Each output runs an alpha-beta tracker (value and rate; speed and ankle
velocity: value only (:data:`LEVEL_ONLY`), i.e. exponential smoothing with gain ``g``: the
speed changes slowly, and the velocity's rate is the ankle's angular acceleration, which
the differences of its estimate give too noisily to extrapolate; measured, extrapolating it
through a dropout cost 3 % on the velocity); the phase tracker
works on the circle, so the phase stays continuous across 100 % → 0 % and, while estimates
are rejected or missing, advances at the estimated phase rate. Where the network estimates
the phase rate (``phase_rate_pct_s``; the default architecture does) the phase tracker
predicts each sample with that rate instead of a rate state of its own (``x + r_net dt``,
then the gain weighs in the estimate: a complementary filter, the rate carrying the changes
of cadence and within the stride that a constant-rate prediction lagged behind) and coasts at
the last accepted one; without it (the paper's architecture) it is the alpha-beta tracker.
On the demo's split the constant-rate tracker cost the clean phase 3.2 %, now it gains
0.8 %; on the strict folds clean +0.7 % -> +1.0 %, spikes -30 % -> -33 %. The gains are
the steady-state Kalman gains of a constant-rate model (Kalata's tracking index
``λ = σ_w T² / σ_v``) with ``σ_v`` = ``sigma_k / √2`` (white estimate noise) and ``σ_w`` =
the RMS second difference of the labels / T² (the signal's acceleration), floored at
``min_gain`` (:data:`MIN_GAIN`).
Non-phase outputs extrapolate at most ``horizon_s`` (:data:`HORIZON_S`, 0.02 s) when
coasting, then hold (of those, only the ankle angle has a rate).

**Gaps.** The steady-state gains weigh one interval's prediction; across a gap of ``n``
missing samples the prediction's variance grows with ``n`` (the process noise over the gap),
so the Kalman gain of the first estimate after it tends to 1. The trackers of the fast outputs
(:data:`GAP_RESEED`: the ankle angle and velocity) take that limit: an update more than
:data:`GAP_SAMPLES` (1.5) intervals after the previous one re-seeds the value at the estimate
(accepted or clipped) and keeps the rate; the phase keeps advancing at its rate and the speed
changes too slowly for a gap to matter. Before (a constant-rate prediction over the whole gap
and the one-interval gain), the velocity under dropouts was 3 % worse with the filter than
without.

:class:`PostFilter` runs sample by sample (:meth:`PostFilter.step`) or offline over arrays
(:meth:`PostFilter.run`), so the evaluation can apply exactly the runtime's filter.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from statistics import NormalDist
from typing import Any, Self

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from anklegait.data.schema import LABEL_COLUMNS
from anklegait.errors import AnkleGaitError

F64 = NDArray[np.float64]
#: Filtered outputs, in order; index 0 (phase, %) lives on the circle of 100 %.
OUTPUTS: tuple[str, ...] = LABEL_COLUMNS
N_OUT = len(OUTPUTS)


#: Smallest smoother gain per output: phase 0.3 (its estimate errors are slow, not white, so
#: heavier smoothing only adds lag; on the strict folds 0.3 and 0.6 cost the clean phase
#: alike and 0.3 does better under noise, spikes and drops: docs/runtime.md), speed 0.05,
#: ankle angle and velocity 0.9: their errors on people the network never saw are slow too
#: (the fitted gains, 0.66 and 0.79, cost the clean angle 0.6 % in lag and gained nothing
#: under dropouts; at 0.9 the filter costs the clean angle 0.1 % and gains on the velocity).
MIN_GAIN: tuple[float, ...] = (0.3, 0.05, 0.9, 0.9)

#: The test's jitter over the jitter measured on the training rows: on people the network
#: never saw its estimates jump about 3 times as much (a held-out split of the shared
#: recordings: at 1 x, 5.3 % of their clean samples were rejected; at 3 x, none), so the
#: test is set by the wearer's jitter, not the training fit's (docs/runtime.md).
JITTER_SCALE = 3.0


#: Outputs smoothed without a rate state (exponential smoothing, coasting by holding).
LEVEL_ONLY: tuple[str, ...] = ("speed_mps", "ankle_velocity_dps")

#: A tracker update more than this many nominal sample intervals after the previous one
#: follows a gap (at least one missing sample): the :data:`GAP_RESEED` trackers re-seed
#: their value at the estimate.
GAP_SAMPLES = 1.5

#: Outputs whose tracker re-seeds after a gap: the fast ones (the ankle), whose change over
#: the gap is far beyond the tracker's uncertainty of one interval.
GAP_RESEED: tuple[str, ...] = ("ankle_angle_deg", "ankle_velocity_dps")

#: Outputs whose rejected estimate is clipped to a band and taken by the tracker; the others
#: (and always the phase) ignore a rejected estimate: the tracker coasts.
CLIP_REJECTED: tuple[str, ...] = ("speed_mps", "ankle_angle_deg", "ankle_velocity_dps")

#: Outputs whose rejected estimate is clipped around the tracker's level (its smoothed value
#: before this sample) instead of around the last accepted estimate, with the band scaled by
#: ``max(1, |level| / ref)``: the speed, ref 1.5 m/s. On the strict folds the speed under
#: sensor noise lost 1.2 % with the filter clipped towards one noisy past estimate, and 0.6 %
#: clipped around the level with the plain band, nearly all of that on the runners
#: (>= 3.5 m/s), whose speed estimate jitters in proportion to the speed; see the module.
CLIP_AT_LEVEL: dict[str, float] = {"speed_mps": 1.5}

#: How long a coasting non-phase output extrapolates at its rate before it holds (s), the
#: default of :attr:`FilterParams.horizon_s`: two samples at 100 Hz (it was 0.05 s: through a
#: dropout the ankle angle ran off at a stale rate, to its clamp at -50 deg, and under all
#: faults together the angle was 1.6 % worse with the filter on the demo's split).
HORIZON_S = 0.02


class FilterParamsError(AnkleGaitError):
    """Invalid post-filter parameters (the message names the field)."""


def wrap_pct(d: Any) -> Any:
    """A phase difference (percentage points) wrapped into [-50, 50)."""
    return np.mod(np.asarray(d) + 50.0, 100.0) - 50.0


@dataclass(frozen=True)
class FilterParams:
    """Fitted post-filter parameters, per output in :data:`OUTPUTS` order (stored with a model).

    ``lipschitz`` (units/s), ``jump_sd`` (units: the test's jitter, ``jitter_scale`` times
    the fitted one), ``noise_sd`` (units: the trackers' white-noise sd, from the fitted
    jitter), ``process_sd`` (units/s²); ``alpha`` is the per-sample false-rejection bound.
    """

    lipschitz: tuple[float, ...]
    jump_sd: tuple[float, ...]
    noise_sd: tuple[float, ...]
    process_sd: tuple[float, ...]
    alpha: float = 0.001
    quantile: float = 0.999
    reacquire_s: float = 0.1
    min_gain: tuple[float, ...] = MIN_GAIN
    horizon_s: float = HORIZON_S
    false_rejection_rate: float | None = None
    n_pairs: int = 0
    jitter_scale: float = 1.0

    def __post_init__(self) -> None:
        for name in ("lipschitz", "jump_sd", "noise_sd", "process_sd"):
            values = getattr(self, name)
            if len(values) != N_OUT or not all(math.isfinite(v) and v >= 0 for v in values):
                raise FilterParamsError(f"FilterParams.{name}: need {N_OUT} finite values >= 0")
        if not all(v > 0 for v in self.jump_sd):
            raise FilterParamsError("FilterParams.jump_sd: values must be > 0")
        if not 0 < self.alpha < 1:
            raise FilterParamsError(f"FilterParams.alpha: need (0, 1), got {self.alpha}")
        if len(self.min_gain) != N_OUT or not all(0 < g <= 1 for g in self.min_gain):
            raise FilterParamsError(f"FilterParams.min_gain: need {N_OUT} values in (0, 1]")
        if self.reacquire_s <= 0 or self.horizon_s < 0:
            raise FilterParamsError("FilterParams: reacquire_s must be > 0, horizon_s >= 0")

    @property
    def z_crit(self) -> float:
        """Critical z of the per-output test (Bonferroni over the outputs)."""
        return NormalDist().inv_cdf(1.0 - self.alpha / (2.0 * N_OUT))

    def gains(self, dt_s: float) -> list[tuple[float, float]]:
        """Alpha-beta gains ``(g, h)`` per output at sample interval ``dt_s``."""
        out = []
        for sv, sw, floor in zip(self.noise_sd, self.process_sd, self.min_gain, strict=True):
            lam = sw * dt_s * dt_s / sv if sv > 0 else math.inf
            g = min(1.0, max(kalata_alpha(lam), floor))
            out.append((g, 2.0 * (2.0 - g) - 4.0 * math.sqrt(1.0 - g)))
        return out

    def to_dict(self) -> dict[str, Any]:
        """JSON form (stored in the runtime model)."""
        return {**asdict(self), "outputs": list(OUTPUTS)}

    @staticmethod
    def from_dict(d: dict[str, Any]) -> FilterParams:
        """Inverse of :meth:`to_dict`."""
        try:
            kw = {k: v for k, v in d.items() if k != "outputs"}
            for name in ("lipschitz", "jump_sd", "noise_sd", "process_sd", "min_gain"):
                if name in kw:
                    kw[name] = tuple(float(v) for v in kw[name])
            return FilterParams(**kw)
        except (KeyError, TypeError) as exc:
            raise FilterParamsError(
                f"post-filter parameters: missing or bad field ({exc})"
            ) from exc


def kalata_alpha(lam: float) -> float:
    """Steady-state alpha of the alpha-beta filter for tracking index ``lam`` (Kalata 1984)."""
    if not math.isfinite(lam):
        return 1.0
    r = (4.0 + lam - math.sqrt(8.0 * lam + lam * lam)) / 4.0
    return 1.0 - r * r


# --------------------------------------------------------------------------- fitting


class PostFilterFit:
    """Fits :class:`FilterParams` from labelled trials and an estimator's predictions."""

    def __init__(
        self,
        *,
        quantile: float = 0.999,
        alpha: float = 0.001,
        reacquire_s: float = 0.1,
        jitter_scale: float = JITTER_SCALE,
    ) -> None:
        self.quantile = quantile
        self.alpha = alpha
        self.reacquire_s = reacquire_s
        self.jitter_scale = jitter_scale

    def fit(self, truth: pd.DataFrame, pred: pd.DataFrame) -> Self:
        """Bounds from ``truth``'s labels, jitter from ``pred`` (same row order); ``self``."""
        if not 0.5 < self.quantile < 1.0:
            raise FilterParamsError(f"quantile: need (0.5, 1), got {self.quantile}")
        if not 1.0 <= self.jitter_scale <= 20.0:
            raise FilterParamsError(f"jitter_scale: need [1, 20], got {self.jitter_scale}")
        pairs = consecutive_pairs(truth)
        y = truth[list(OUTPUTS)].to_numpy(dtype=float)
        yh = pred[list(OUTPUTS)].to_numpy(dtype=float)
        i0, i1, dt = pairs
        ok = np.isfinite(y[i0]).all(1) & np.isfinite(y[i1]).all(1)
        ok &= np.isfinite(yh[i0]).all(1) & np.isfinite(yh[i1]).all(1)
        i0, i1, dt = i0[ok], i1[ok], dt[ok]
        if len(i0) < 10:
            raise FilterParamsError("post-filter fit: fewer than 10 labelled sample pairs")
        dy, dyh = y[i1] - y[i0], yh[i1] - yh[i0]
        dy[:, 0], dyh[:, 0] = wrap_pct(dy[:, 0]), wrap_pct(dyh[:, 0])
        jump = dyh - dy
        jump[:, 0] = wrap_pct(jump[:, 0])
        lip = np.quantile(np.abs(dy) / dt[:, None], self.quantile, axis=0)
        fitted_sd = np.maximum(np.sqrt(np.mean(jump**2, axis=0)), 1e-6)
        jump_sd = self.jitter_scale * fitted_sd
        process = _process_sd(y, i0, i1, dt)
        params = FilterParams(
            lipschitz=tuple(float(v) for v in lip),
            jump_sd=tuple(float(v) for v in jump_sd),
            noise_sd=tuple(float(v) for v in fitted_sd / math.sqrt(2.0)),
            process_sd=tuple(float(v) for v in process),
            alpha=self.alpha,
            quantile=self.quantile,
            reacquire_s=self.reacquire_s,
            n_pairs=len(i0),
            jitter_scale=self.jitter_scale,
        )
        excess = np.abs(dyh) - lip[None, :] * dt[:, None]
        rejected = (excess / jump_sd[None, :] > params.z_crit).any(axis=1)
        self.params_ = FilterParams(
            **{**asdict(params), "false_rejection_rate": float(rejected.mean())}
        )
        return self


def consecutive_pairs(
    frame: pd.DataFrame,
) -> tuple[NDArray[np.int64], NDArray[np.int64], F64]:
    """Row positions ``(prev, next)`` of consecutive samples of one trial, both in valid
    strides, and their time step (s)."""
    from anklegait.streaming.windows import trial_order

    order, start, _ = trial_order(frame)
    t = frame["time_s"].to_numpy(dtype=float)[order]
    valid = frame["stride_valid"].to_numpy(dtype=bool)[order]
    pos = np.arange(1, len(order))
    same = (start[pos] == start[pos - 1]) & valid[pos] & valid[pos - 1]
    dt = t[pos] - t[pos - 1]
    same &= dt > 0
    return order[pos - 1][same], order[pos][same], dt[same]


def _process_sd(y: F64, i0: NDArray[np.int64], i1: NDArray[np.int64], dt: F64) -> F64:
    """RMS second difference / dt² of the labels over chained pairs (units/s²)."""
    pair_of = np.full(len(y), -1, dtype=np.int64)
    pair_of[i0] = np.arange(len(i0))  # the pair that starts at each row
    b_all = pair_of[i1]
    a = np.flatnonzero(b_all >= 0)
    b = b_all[a]
    if len(a) == 0:
        return np.zeros(N_OUT)
    v1 = (y[i1[a]] - y[i0[a]]) / dt[a, None]
    v2 = (y[i1[b]] - y[i0[b]]) / dt[b, None]
    v1[:, 0] = wrap_pct(v1[:, 0] * dt[a]) / dt[a]
    v2[:, 0] = wrap_pct(v2[:, 0] * dt[b]) / dt[b]
    acc = (v2 - v1) / (0.5 * (dt[a] + dt[b]))[:, None]
    return np.asarray(np.sqrt(np.mean(acc**2, axis=0)), dtype=float)


# --------------------------------------------------------------------------- filtering


class PostFilter:
    """Lipschitz test + alpha-beta smoothing of the four outputs (see the module docstring).

    ``rate_hz`` sets the nominal sample interval of the gains. Use :meth:`step` per sample,
    :meth:`coast` to ask for the state at a time without a new estimate, :meth:`run` offline.
    """

    def __init__(self, params: FilterParams, rate_hz: float = 100.0) -> None:
        self.params = params
        self.rate_hz = float(rate_hz)
        self._gains = params.gains(1.0 / self.rate_hz)
        self._lip = params.lipschitz
        self._sd = params.jump_sd
        self._z = params.z_crit
        #: Outputs smoothed without a rate state (:data:`LEVEL_ONLY`): speed changes slowly
        #: and a rate state makes it overshoot after a start or a change; see the module.
        self.level_only = frozenset(OUTPUTS.index(c) for c in LEVEL_ONLY)
        #: Outputs whose tracker re-seeds its value after a gap (an update further than
        #: ``GAP_SAMPLES`` intervals from the last one).
        self.reseed = frozenset(OUTPUTS.index(c) for c in GAP_RESEED)
        self._gap_s = GAP_SAMPLES / self.rate_hz
        #: Outputs whose rejected estimate is clipped (:data:`CLIP_REJECTED`), and those
        #: clipped around their level with a relative band: index -> ref (:data:`CLIP_AT_LEVEL`).
        self.clip = frozenset(OUTPUTS.index(c) for c in CLIP_REJECTED if c != OUTPUTS[0])
        self.clip_level = {OUTPUTS.index(c): ref for c, ref in CLIP_AT_LEVEL.items()}
        self.value = np.zeros(N_OUT)
        self.reset()

    def reset(self) -> None:
        """Forget all state (a new trial)."""
        self._x = [math.nan] * N_OUT  # tracker value
        self._v = [0.0] * N_OUT  # tracker rate (units/s)
        self._t = [math.nan] * N_OUT  # tracker time
        self._ref = [math.nan] * N_OUT  # last accepted raw estimate
        self._t_ref = [math.nan] * N_OUT
        self.rejected = [False] * N_OUT
        self.used = [math.nan] * N_OUT
        self.value[:] = math.nan

    @property
    def started(self) -> bool:
        """Whether any estimate was accepted since :meth:`reset`."""
        return not math.isnan(self._x[0])

    def phase_rate_pct_s(self) -> float:
        """The tracker's phase rate (%/s)."""
        return self._v[0]

    def step(
        self,
        time_s: float,
        raw: NDArray[np.floating],
        phase_rate_pct_s: float = math.nan,
        warmup: bool = False,
    ) -> bool:
        """Test and smooth one estimate (``raw``: the four outputs); ``self.value`` holds the
        result and ``self.used`` what each tracker took (the estimate, its clipped value when
        rejected, NaN when none). Returns whether any output was rejected.
        ``phase_rate_pct_s`` (the network's, if it has one) starts the phase tracker's rate.
        ``warmup``: the estimator's history is not yet full (after a reset): the estimate
        passes untested and the smoothers restart at it."""
        any_rej = False
        for k in range(N_OUT):
            z = float(raw[k])
            self.used[k] = z
            if warmup and math.isfinite(z):
                self._x[k] = math.nan
                self._update(k, time_s, z, phase_rate_pct_s)
                self._ref[k] = math.nan  # a warm-up estimate is no reference for the test
                self.rejected[k] = False
            elif self._accept(k, time_s, z):
                self._update(k, time_s, z, phase_rate_pct_s)
                self.rejected[k] = False
            else:
                self.rejected[k] = True
                any_rej = True
                self.used[k] = self._clipped(k, time_s, z)
                if not math.isnan(self.used[k]):
                    ref, t_ref = self._ref[k], self._t_ref[k]
                    self._update(k, time_s, self.used[k], phase_rate_pct_s)
                    self._ref[k], self._t_ref[k] = ref, t_ref  # the reference stays
            self.value[k] = self._predict(k, time_s)
        return any_rej

    def _clipped(self, k: int, t: float, z: float) -> float:
        """A rejected estimate of a :data:`CLIP_REJECTED` output clipped to the test's band,
        ``L_k (t - t_ref) + z_crit sigma_k``, around the reference, or for a
        :data:`CLIP_AT_LEVEL` output to that band times ``max(1, |level| / ref)`` around the
        tracker's level (NaN for the phase, a non-finite estimate or a tracker not started)."""
        if k not in self.clip or not math.isfinite(z) or math.isnan(self._x[k]):
            return math.nan
        centre = self._ref[k]
        band = self._lip[k] * (t - self._t_ref[k]) + self._z * self._sd[k]
        if k in self.clip_level:
            centre = self._x[k]
            band *= max(1.0, abs(centre) / self.clip_level[k])
        lo, hi = centre - band, centre + band
        return lo if z < lo else hi if z > hi else z

    def coast(self, time_s: float) -> NDArray[np.float64]:
        """The smoothed outputs extrapolated to ``time_s`` (no new estimate; state unchanged)."""
        for k in range(N_OUT):
            self.value[k] = self._predict(k, time_s)
        return self.value

    def _accept(self, k: int, t: float, z: float) -> bool:
        if not math.isfinite(z):
            return False
        ref = self._ref[k]
        if math.isnan(ref):  # no reference (start, or right after warm-up): restart here
            self._x[k] = math.nan
            return True
        age = t - self._t_ref[k]
        if age > self.params.reacquire_s + 1e-9:  # stamps at 100 Hz tie at 0.25 s
            return True  # re-acquire: a real change is never locked out
        d = z - ref
        if k == 0:
            d = (d + 50.0) % 100.0 - 50.0
        excess = abs(d) - self._lip[k] * age
        return excess <= self._z * self._sd[k]

    def _update(self, k: int, t: float, z: float, rate0: float) -> None:
        self._ref[k], self._t_ref[k] = z, t
        if math.isnan(self._x[k]):
            self._x[k], self._t[k] = z, t
            self._v[k] = rate0 if (k == 0 and math.isfinite(rate0)) else 0.0
            return
        dt = t - self._t[k]
        if dt <= 0:
            return
        if k in self.reseed and dt > self._gap_s:  # after a gap: re-seed, keep the rate
            self._x[k], self._t[k] = z, t
            return
        g, h = self._gains[k]
        if k in self.level_only:
            h = 0.0
        if k == 0 and math.isfinite(rate0):  # the phase predicts with the network's rate
            self._v[0], h = rate0, 0.0
        pred = self._x[k] + self._v[k] * dt
        r = z - pred
        if k == 0:
            r = (r + 50.0) % 100.0 - 50.0
        x = pred + g * r
        self._x[k] = x % 100.0 if k == 0 else x
        self._v[k] += h * r / dt
        self._t[k] = t

    def _predict(self, k: int, t: float) -> float:
        x = self._x[k]
        if math.isnan(x):
            return math.nan
        dt = t - self._t[k]
        if k == 0:
            return (x + self._v[0] * dt) % 100.0
        return x + self._v[k] * min(dt, self.params.horizon_s)

    def run(
        self,
        time_s: NDArray[np.floating],
        raw: NDArray[np.floating],
        starts: NDArray[np.bool_] | None = None,
        phase_rate_pct_s: NDArray[np.floating] | None = None,
        warmup_samples: int = 0,
    ) -> tuple[F64, NDArray[np.bool_]]:
        """Filter ``raw`` ``(n, 4)`` offline in time order; reset where ``starts`` is true
        (each trial's first sample), the first ``warmup_samples`` of each trial pass as in
        :meth:`step`'s ``warmup``. Returns the filtered ``(n, 4)`` and the rejected rows."""
        raw = np.asarray(raw, dtype=float)
        out = np.empty_like(raw)
        rej = np.zeros(len(raw), dtype=bool)
        starts = np.zeros(len(raw), bool) if starts is None else np.asarray(starts, bool)
        rate = np.full(len(raw), math.nan) if phase_rate_pct_s is None else phase_rate_pct_s
        self.reset()
        since = 0
        for i in range(len(raw)):
            if starts[i]:
                self.reset()
                since = 0
            rej[i] = self.step(float(time_s[i]), raw[i], float(rate[i]), since < warmup_samples)
            since += 1
            out[i] = self.value
        return out, rej

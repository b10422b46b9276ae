"""``StreamingEstimator``: one IMU sample in, phase, speed and the ankle out; numpy only.

The history the network needs lives in a fixed ring buffer (``max lag + 1`` samples); every
buffer is allocated once, so a step does a gather, the float32 matrix-vector products and a
few scalar operations. Bad input never raises inside :meth:`StreamingEstimator.step`:

- a NaN/infinite or out-of-range value (:class:`SensorLimits`) in a signal the model uses
  (the others are ignored): the sample is flagged, the
  last good sample is written to the history in its place, and the output coasts (held, the
  phase advancing at the estimated rate);
- a timestamp gap (missing samples): the missing slots are filled with the last good sample
  so the taps stay aligned in time, and the gap is flagged;
- a timestamp that is not after the previous one (or not finite): the sample is dropped;
- the network's estimate failing the post-filter's test: the output coasts;
- the network's output implausible (non-finite; the ankle angle or velocity beyond its
  :class:`MotionLimits` range by more than the range's width; or the ankle angle, which the
  motor is commanded, pinned at a clamp bound for ``pinned_ticks`` estimates in a row, as a
  corrupt model does; the speed is clamped, not gated): flagged ``IMPLAUSIBLE``, not
  accepted (the output coasts, health ``degraded`` then ``stale``), so the loop's supervisor
  goes to its safe state.

The output speed is the network's speed (where the post-filter accepts it) through
:class:`~anklegait.streaming.smoothing.SpeedAverage` (``speed_tau_s``, default 1.5 s: the
warm-up passes, then a running mean, then an exponential average), the same average
``anklegait evaluate`` scores; ``speed_tau_s=0`` outputs the post-filter's speed tracker
(or the raw speed without a filter) instead.

With :attr:`RuntimeModel.event_phase` the output phase is blended with the time since the
shank's last forward peak (``streaming.event_phase``; the timer sees the raw sagittal angle
and rate, and only advances in time on a bad sample); the post-filter's own state stays the
network's. The generated C stream does the same (``runtime.export.cevents``).

With ``stage2="normative"`` (opt-in; the default ``"network"`` is what the strict folds
chose, ``docs/models.md``) the ankle angle and velocity come from the model's
:class:`~anklegait.runtime.normative.NormativeTable` read at the output phase and speed:
everything above (the implausibility gate, the post-filter, the health, the phase and the
speed) still runs on the network's own outputs, so flags and health are the network
stream's; then the table's ankle replaces the network's (clamped to :class:`MotionLimits`
without a flag; the outputs stay 0 before the first accepted estimate). The generated C
does the same (``anklegait export --stage2 normative``).

Outputs are clamped to :class:`MotionLimits`. :class:`Health` says whether a controller can
use the estimate (``ok``), should be careful (``degraded``: the estimate is held/extrapolated
or the history holds filled-in samples), or must not use it (``stale``: nothing accepted for
``stale_after_s``; also before the first good sample, when the outputs are 0).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from anklegait.data.schema import IMU_COLUMNS
from anklegait.errors import ParameterError
from anklegait.runtime.filter import FilterParams, PostFilter
from anklegait.runtime.health import Health, MotionLimits, SampleFlag, SensorLimits
from anklegait.runtime.normative import (
    NORMATIVE_FILE,
    NormativeTable,
    NormativeTableError,
    check_stage2,
    missing_message,
)
from anklegait.runtime.spec import RuntimeModel
from anklegait.streaming.event_phase import streaming_fusion
from anklegait.streaming.smoothing import SmootherConfig, SpeedAverage

# The flags as plain ints inside the loop (IntFlag arithmetic is slow).
_NONFINITE = int(SampleFlag.NONFINITE)
_OUT_OF_RANGE = int(SampleFlag.OUT_OF_RANGE)
_GAP = int(SampleFlag.GAP)
_TIME_BACKWARDS = int(SampleFlag.TIME_BACKWARDS)
_REJECTED = int(SampleFlag.REJECTED)
_CLAMPED = int(SampleFlag.CLAMPED)
_FILLED_HISTORY = int(SampleFlag.FILLED_HISTORY)
_IMPLAUSIBLE = int(SampleFlag.IMPLAUSIBLE)

_FLAGS = tuple(SampleFlag(i) for i in range(256))

#: Estimates in a row at a clamp bound after which the output counts as implausible (3 at
#: 100 Hz: 30 ms; a sound model does not sit at ±50° or ±1500 deg/s for even one).
PINNED_TICKS = 3

#: Values of :attr:`Estimate.values`, in order.
STREAM_OUTPUTS: tuple[str, ...] = (
    "phase_pct",
    "speed_mps",
    "ankle_angle_deg",
    "ankle_velocity_dps",
)


@dataclass
class Estimate:
    """The latest estimate (one object per estimator, overwritten by every step; copy it to
    keep it). ``values`` are the outputs of :data:`STREAM_OUTPUTS`, ``raw`` the network's
    clamped estimate before the post-filter (NaN when the network did not run)."""

    time_s: float
    values: NDArray[np.float64]
    raw: NDArray[np.float64]
    phase_rate_pct_s: float
    health: Health
    flags: SampleFlag

    @property
    def phase_pct(self) -> float:
        """Gait phase (%, 0 at heel strike)."""
        return float(self.values[0])

    @property
    def speed_mps(self) -> float:
        """Speed (m/s)."""
        return float(self.values[1])

    @property
    def ankle_angle_deg(self) -> float:
        """Ankle angle (deg, dorsiflexion positive)."""
        return float(self.values[2])

    @property
    def ankle_velocity_dps(self) -> float:
        """Ankle angular velocity (deg/s)."""
        return float(self.values[3])

    @property
    def rejected(self) -> bool:
        """Whether the post-filter rejected the network's estimate of this sample."""
        return bool(self.flags & SampleFlag.REJECTED)


class _Forward:
    """The network on one window, in preallocated float32 buffers."""

    def __init__(self, model: RuntimeModel) -> None:
        self.model = model
        n_in, n_mid = model.n_inputs, model.stage1[-1].n_out
        n2 = n_in + n_mid if model.stage2_takes_input else n_mid
        self.s2in = np.zeros(n2, np.float32)
        # x (normalised) is the head of stage 2's input when stage 2 sees it: no copy.
        self.xn = self.s2in[:n_in] if model.stage2_takes_input else np.zeros(n_in, np.float32)
        self.mean, self.scale = model.input_mean, model.input_scale
        self.plan1 = self._plan(model.stage1, self.s2in[n2 - n_mid :])
        self.plan2 = self._plan(model.stage2, None)
        self.mid = self.s2in[n2 - n_mid :]
        self.fin = self.plan2[-1][2]

    @staticmethod
    def _plan(
        layers: Sequence[object], last_out: NDArray[np.float32] | None
    ) -> list[tuple[NDArray[np.float32], NDArray[np.float32], NDArray[np.float32], bool]]:
        plan = []
        for i, layer in enumerate(layers):
            w_t = np.ascontiguousarray(layer.weight.T)  # type: ignore[attr-defined]
            out = np.zeros(w_t.shape[1], np.float32)
            if i == len(layers) - 1 and last_out is not None:
                out = last_out
            plan.append((w_t, layer.bias, out, bool(layer.relu)))  # type: ignore[attr-defined]
        return plan

    def __call__(self, x: NDArray[np.float32]) -> None:
        np.subtract(x, self.mean, out=self.xn)
        np.divide(self.xn, self.scale, out=self.xn)
        h = self.xn
        for w_t, b, out, relu in self.plan1:
            np.matmul(h, w_t, out=out)
            np.add(out, b, out=out)
            if relu:
                np.maximum(out, 0.0, out=out)
            h = out
        h = self.s2in if self.model.stage2_takes_input else self.mid
        for w_t, b, out, relu in self.plan2:
            np.matmul(h, w_t, out=out)
            np.add(out, b, out=out)
            if relu:
                np.maximum(out, 0.0, out=out)
            h = out


class StreamingEstimator:
    """Runs a :class:`RuntimeModel` one IMU sample at a time (``rate_hz`` nominal).

    ``post_filter``: fitted :class:`FilterParams` (default: the model's own, if stored), or
    ``False`` for none. ``stale_after_s``: health turns ``stale`` when no estimate has been
    accepted for this long (default 0.05 s, five samples at 100 Hz). ``speed_tau_s``: time
    constant (s) of the output speed's average (:class:`SpeedAverage`; 0: off).
    ``pinned_ticks``: estimates in a row at a clamp bound that make the output implausible.
    ``stage2``: ``"network"`` (default) or ``"normative"``: the ankle from the model's
    normative table at the output phase and speed (:class:`NormativeTableError` when the
    model has none).
    """

    #: What the field test and the loops call this estimator (``GaitEstimator.name``).
    name = "runtime streaming estimator"

    def __init__(
        self,
        model: RuntimeModel,
        *,
        rate_hz: float = 100.0,
        post_filter: FilterParams | bool = True,
        limits: MotionLimits | None = None,
        sensor: SensorLimits | None = None,
        stale_after_s: float = 0.05,
        speed_tau_s: float = SmootherConfig().speed_tau_s,
        pinned_ticks: int = PINNED_TICKS,
        stage2: str = "network",
    ) -> None:
        self.stage2 = check_stage2(stage2)
        self._table = normative_table(model) if stage2 == "normative" else None
        if pinned_ticks < 1:
            raise ParameterError(f"pinned_ticks: need >= 1, got {pinned_ticks}")
        self.pinned_ticks = int(pinned_ticks)
        if not (math.isfinite(rate_hz) and rate_hz > 0):
            raise ParameterError(f"rate_hz: need > 0, got {rate_hz}")
        if not stale_after_s > 0:
            raise ParameterError(f"stale_after_s: need > 0, got {stale_after_s}")
        self.model = model
        self.rate_hz = float(rate_hz)
        self.limits = limits or MotionLimits()
        self.sensor = sensor or SensorLimits()
        self.stale_after_s = float(stale_after_s)
        self.filter = self._make_filter(post_filter)
        self.speed_tau_s = float(speed_tau_s)
        self._speed = SpeedAverage(self.speed_tau_s, SmootherConfig().warmup_s)
        self._fusion = (
            streaming_fusion(model.event_phase, self.rate_hz) if model.event_phase else None
        )
        self._event_bounds = (self.sensor.bound(IMU_COLUMNS[0]), self.sensor.bound(IMU_COLUMNS[3]))
        self._forward = _Forward(model)
        self._tm, self._ts = model.target_mean.tolist(), model.target_scale.tolist()
        self._tm32 = model.target_mean.astype(np.float32)
        self._ts32 = model.target_scale.astype(np.float32)
        lags = model.lag_samples(self.rate_hz)
        self._ring_len = int(lags[-1]) + 1
        self._ring = np.zeros((self._ring_len, model.n_signals), np.float32)
        heads = np.arange(self._ring_len)[:, None]
        self._taps = np.mod(heads - lags[None, :], self._ring_len).astype(np.intp)
        self._x2 = np.zeros((model.n_taps, model.n_signals), np.float32)
        self._x = self._x2.reshape(-1)
        self._sig = np.asarray(model.signal_index, dtype=np.intp)
        self._bound_list = [self.sensor.bound(c) for c in model.signals]
        self._sig_list = [int(i) for i in self._sig]
        self._n_imu = len(IMU_COLUMNS)
        self._out = np.zeros(len(STREAM_OUTPUTS))
        self._lims = [
            (-math.inf, math.inf),
            self.limits.speed_mps,
            self.limits.ankle_angle_deg,
            self.limits.ankle_velocity_dps,
        ]
        self.estimate = Estimate(
            math.nan, np.zeros(4), np.full(4, math.nan), 0.0, Health.STALE, SampleFlag.NONE
        )
        self.reset()

    def _make_filter(self, post_filter: FilterParams | bool) -> PostFilter | None:
        if post_filter is False:
            return None
        if post_filter is True:
            if self.model.post_filter is None:
                return None
            return PostFilter(FilterParams.from_dict(self.model.post_filter), self.rate_hz)
        return PostFilter(post_filter, self.rate_hz)

    # ------------------------------------------------------------------ state
    def reset(self) -> None:
        """Forget the history (a new trial or a restart)."""
        self._head = -1
        self._n_seen = 0
        self._filled = 0  # slots since the last filled-in sample (start: the first repeats)
        self._fill_run = 0  # filled-in samples in a row (a history's worth: a restart)
        self._warming = True  # since the (re)start, the history has not yet been all real
        self._last_t = math.nan
        self._last_good_t = math.nan
        self._good = np.zeros(self.model.n_signals, np.float32)
        self._have_good = False
        self._held = np.zeros(4)
        self._rate = 0.0
        self.n_rejected = 0
        if self.filter is not None:
            self.filter.reset()
        if self._fusion is not None:
            self._fusion.reset()
        self._timed = math.nan
        self._pinned = 0
        self._speed.reset()
        self._speed_out = 0.0
        e = self.estimate
        e.time_s, e.phase_rate_pct_s, e.health, e.flags = math.nan, 0.0, Health.STALE, SampleFlag(0)
        e.values[:] = 0.0
        e.raw[:] = math.nan

    def _push(self, sample: NDArray[np.float32]) -> None:
        self._head = (self._head + 1) % self._ring_len
        if self._n_seen == 0:
            self._ring[:] = sample  # before the first sample, the first sample repeats
        else:
            self._ring[self._head] = sample
        self._n_seen += 1

    # ------------------------------------------------------------------ the loop
    def step(self, time_s: float, imu: Sequence[float] | NDArray[np.floating]) -> Estimate:
        """Feed one sample (``imu``: the six IMU signals in ``IMU_COLUMNS`` order, deg and
        deg/s; ``time_s`` in s); return the (reused) :class:`Estimate`. Never raises on bad
        values."""
        flags = 0
        t = float(time_s)
        if not math.isfinite(t) or (not math.isnan(self._last_t) and t <= self._last_t):
            flags |= _TIME_BACKWARDS
            return self._finish(self._last_t, flags, ran=False)
        if self._fusion is not None:
            self._timed = self._time_events(t, imu)
        # only the signals the model uses are checked (Python scalars: cheaper than ufuncs)
        try:
            used = [float(imu[i]) for i in self._sig_list] if len(imu) == self._n_imu else None
        except (TypeError, ValueError, IndexError):
            used = None
        bad = used is None
        if used is not None:
            for v, bound in zip(used, self._bound_list, strict=True):
                if not abs(v) <= bound:  # NaN compares false
                    bad = True
                    flags |= _OUT_OF_RANGE if math.isfinite(v) else _NONFINITE
                    break
        else:
            flags |= _NONFINITE
        if not math.isnan(self._last_t) and self._have_good:
            missing = round((t - self._last_t) * self.rate_hz) - 1
            if missing >= 1:
                flags |= _GAP
                for _ in range(min(missing, self._ring_len)):
                    self._push(self._good)
                self._filled = 0
                self._filled_in(missing)
        self._last_t = t
        if bad:
            if self._have_good:
                self._push(self._good)
                self._filled = 0
                self._filled_in(1)
            return self._finish(t, flags, ran=False)
        self._good[:] = used
        self._have_good = True
        self._push(self._good)
        self._filled += 1
        self._fill_run = 0
        if self._filled < self._ring_len:
            flags |= _FILLED_HISTORY
        else:
            self._warming = False
        self._ring.take(self._taps[self._head], axis=0, out=self._x2)
        self._forward(self._x)
        self._decode()
        if not self._plausible():
            return self._finish(t, flags | _IMPLAUSIBLE, ran=False)
        return self._finish(t, flags, ran=True)

    def _filled_in(self, n: int) -> None:
        """``n`` more filled-in samples in a row; a history's worth is a restart (warming)."""
        self._fill_run += n
        if self._fill_run >= self._ring_len:
            self._warming = True

    def _plausible(self) -> bool:
        """Whether the decoded output may be used: every output finite; the ankle angle and
        velocity within their range's width of it; the ankle angle (what the motor is
        commanded) not pinned at a clamp bound for :attr:`pinned_ticks` estimates in a row.
        The speed is clamped, not gated (it sits at 0 standing), and so is a velocity at its
        bound (runners reach 1,100 deg/s)."""
        out = self._out
        rate_ok = self.model.arch == "paper" or math.isfinite(self._rate)
        if not (rate_ok and all(math.isfinite(v) for v in out)):
            self._pinned += 1
            return False
        pinned = False
        for k in (2, 3):
            lo, hi = self._lims[k]
            v, width = out[k], hi - lo
            if v < lo - width or v > hi + width:
                self._pinned += 1
                return False
            pinned |= k == 2 and (v >= hi or v <= lo)
        self._pinned = self._pinned + 1 if pinned else 0
        return self._pinned < self.pinned_ticks

    def _time_events(self, t: float, imu: Sequence[float] | NDArray[np.floating]) -> float:
        """The event-timed phase (%) at ``t``: the timer sees the sagittal shank angle and
        rate when both are finite and in range, else it only advances in time."""
        events = self._fusion.events  # type: ignore[union-attr]
        try:
            angle, rate = float(imu[0]), float(imu[3])
        except (TypeError, ValueError, IndexError):
            return events.phase_at(t)
        a_max, r_max = self._event_bounds
        if abs(angle) <= a_max and abs(rate) <= r_max:  # NaN compares false
            return events.step(t, angle, rate)
        return events.phase_at(t)

    def _decode(self) -> None:
        """Network outputs -> the four outputs (as ``RuntimeModel.decode``), clamped."""
        m, f = self._forward.mid.tolist(), self._forward.fin.tolist()
        tm, ts = self._tm, self._ts
        out = self._out
        if self.model.arch == "paper":
            out[0] = (m[0] * ts[0] + tm[0]) % 100.0
            out[1] = m[1] * ts[1] + tm[1]
            out[2] = f[0] * ts[2] + tm[2]
            out[3] = f[1] * ts[3] + tm[3]
            self._rate = math.nan
            return
        c, s = m[0] * ts[0] + tm[0], m[1] * ts[1] + tm[1]
        out[0] = (math.degrees(math.atan2(s, c)) / 3.6) % 100.0
        out[1] = m[2] * ts[2] + tm[2]
        out[2] = f[0] * ts[4] + tm[4]
        direct = f[1] * ts[5] + tm[5]
        m32, s32 = self._tm32, self._ts32  # dα/dφ × rate in float32, as the torch model
        f2, m3 = np.float32(f[2]), np.float32(m[3])
        chain_n = ((f2 * s32[6] + m32[6]) * (m3 * s32[3] + m32[3]) - m32[5]) / s32[5]
        chain = float(chain_n) * ts[5] + tm[5]
        mode = self.model.velocity_mode
        out[3] = (
            direct if mode == "direct" else chain if mode == "chain" else 0.5 * (direct + chain)
        )
        self._rate = m[3] * ts[3] + tm[3]

    def _clamp(self, values: NDArray[np.float64]) -> bool:
        clamped = False
        for k in range(1, 4):
            lo, hi = self._lims[k]
            v = values[k]
            if v < lo or v > hi:
                values[k] = lo if v < lo else hi
                clamped = True
        return clamped

    def _finish(self, t: float, flags: int, ran: bool) -> Estimate:
        e = self.estimate
        accepted = False
        if ran:
            if self._clamp(self._out):
                flags |= _CLAMPED
            e.raw[:] = self._out
            if self.filter is None:
                self._held[:] = self._out
                accepted = True
            else:
                warmup = self._n_seen < self._ring_len
                rejected = self.filter.step(t, self._out, self._rate, warmup)
                if rejected:
                    flags |= _REJECTED
                    self.n_rejected += 1
                accepted = not all(self.filter.rejected)
                self._held[:] = self.filter.value
            if accepted:
                self._last_good_t = t
        else:
            e.raw[:] = math.nan
            if self.filter is not None and self.filter.started and math.isfinite(t):
                self._held[:] = self.filter.coast(t)
        if self.speed_tau_s > 0 and not flags & _TIME_BACKWARDS:
            self._held[1] = self._average_speed(t, ran)
        e.values[:] = self._held
        if self._fusion is not None and not math.isnan(self._last_good_t):
            e.values[0] = self._fusion.blend(self._timed, e.values[0])
        if self._clamp(e.values):
            flags |= _CLAMPED
        if self._table is not None and not math.isnan(self._last_good_t):
            self._read_table(e.values)
        e.time_s = t
        e.flags = _FLAGS[flags]
        e.phase_rate_pct_s = self.filter.phase_rate_pct_s() if self.filter else self._rate
        e.health = self.health_at(t, flags)
        return e

    def _read_table(self, values: NDArray[np.float64]) -> None:
        """The normative stage 2: the ankle from the table at ``values``' phase and speed,
        clamped (no flag: the health is the network's)."""
        angle, velocity = self._table.read_one(values[0], values[1])  # type: ignore[union-attr]
        for k, v in ((2, angle), (3, velocity)):
            lo, hi = self._lims[k]
            values[k] = lo if v < lo else hi if v > hi else v

    def _average_speed(self, t: float, ran: bool) -> float:
        """The output speed (m/s) after this sample: the average of the speeds the
        post-filter took (accepted, or clipped to its band when rejected; held on a sample
        without one; 0 before the first)."""
        if not ran:
            z = math.nan
        else:
            z = self.estimate.raw[1] if self.filter is None else self.filter.used[1]
        v = self._speed.step(t, z)
        if math.isfinite(v):
            self._speed_out = v
        return self._speed_out

    def health_at(self, now_s: float, flags: int = 0) -> Health:
        """Health of the latest estimate at time ``now_s`` (a controller may ask between
        samples: with no new sample it turns ``stale`` after ``stale_after_s``)."""
        if math.isnan(self._last_good_t) or not math.isfinite(now_s):
            return Health.STALE
        if now_s - self._last_good_t > self.stale_after_s + 1e-9:
            return Health.STALE
        if self._warming:
            return Health.WARMING
        serious = flags & ~_CLAMPED
        return Health.DEGRADED if serious else Health.OK

    def peek(self, now_s: float) -> tuple[NDArray[np.float64], Health]:
        """The outputs a controller gets at ``now_s`` without a new sample (coasting, clamped)
        and their health; the state is unchanged."""
        out = np.array(self._held)
        if self.filter is not None and self.filter.started and math.isfinite(now_s):
            out[:] = self.filter.coast(now_s)
            self.filter.value[:] = self._held
            if self.speed_tau_s > 0:
                out[1] = self._held[1]  # the speed average holds between samples
        if self._fusion is not None and not math.isnan(self._last_good_t):
            timed = self._fusion.events.phase_at(now_s) if math.isfinite(now_s) else math.nan
            out[0] = self._fusion.blend(timed, out[0])
        self._clamp(out)
        if self._table is not None and not math.isnan(self._last_good_t):
            self._read_table(out)
        return out, self.health_at(now_s, _GAP)


def normative_table(model: RuntimeModel) -> NormativeTable:
    """The model's normative table, or an error naming the file and the command that
    writes it."""
    if model.normative is None:
        source = model.meta.get("source")
        where = f"{source}/{NORMATIVE_FILE}" if source else NORMATIVE_FILE
        raise NormativeTableError(missing_message(where))
    return model.normative

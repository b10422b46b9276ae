"""Vectorised synthesis of a labelled cohort from a :class:`GaitTemplate`.

All trials are laid end to end in one sample axis and computed with array operations;
Python loops run only over trials (planning, the per-trial virtual IMU) and sample chunks.
Per sample: speed from the trial's profile, cadence from speed (subject-scaled), phase
integrated from the cadence and warped stride by stride, joint angles from the template plus
subject and stride variation, forward kinematics to the tibia, then the shank IMU signals.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from anklegait.data.dataset import Dataset
from anklegait.data.schema import IMU_COLUMNS
from anklegait.data.synth.coupling import couple_ankle_to_shank
from anklegait.data.synth.kinematics import CHAIN_COLUMNS, offset_matrix, tibia_orientation
from anklegait.data.synth.profiles import DEFAULT_RAMPS, DEFAULT_SPEEDS, SpeedProfile, constant
from anklegait.data.synth.template import JOINTS, GaitTemplate, basis_rows, load_template
from anklegait.data.synth.variation import (
    CHANNELS,
    channels_to_joints,
    joints_to_channels,
    stride_blend,
)
from anklegait.data.virtual_imu import VirtualImu
from anklegait.errors import ParameterError

Array = NDArray[np.float64]
FloatArray = NDArray[np.floating[Any]]
IntArray = NDArray[np.int64]

#: Constant-speed trials last this many strides at the nominal cadence by default.
DEFAULT_STRIDES_PER_TRIAL = 16
#: ... but never less than this (s).
MIN_TRIAL_S = 8.0
_CHUNK = 1 << 14  # samples per chunk: small enough to stay in cache
_KNOT_OFFSET = 1.0e4  # separates trials on the concatenated phase axis
ProgressFn = Callable[[int, int], None]


@dataclass(frozen=True)
class _Plan:
    """Per-trial and per-sample layout of the concatenated cohort."""

    subject: IntArray  # per trial
    profiles: tuple[SpeedProfile, ...]  # per trial
    start: IntArray  # first sample of each trial (n_trials + 1 with the end)
    trial_of: IntArray  # per sample
    time_s: Array  # per sample, trial time


def _plan(n_subjects: int, profiles: list[SpeedProfile], rate_hz: float) -> _Plan:
    subj = np.repeat(np.arange(n_subjects), len(profiles))
    profs = tuple(profiles) * n_subjects
    sizes = np.array([max(round(p.duration_s * rate_hz), 2) for p in profs], dtype=np.int64)
    start = np.r_[0, np.cumsum(sizes)].astype(np.int64)
    trial_of = np.repeat(np.arange(len(profs)), sizes).astype(np.int64)
    time_s = (np.arange(start[-1]) - start[trial_of]) / rate_hz
    return _Plan(subj, profs, start, trial_of, time_s)


def _speed(plan: _Plan) -> tuple[Array, Array]:
    """Speed (m/s) and acceleration per sample: constant trials by one repeat, the others
    from their profiles."""
    first = np.array([p.speeds_mps[0] for p in plan.profiles])
    v = np.repeat(first, np.diff(plan.start))
    a = np.zeros_like(v)
    for i, prof in enumerate(plan.profiles):
        if not prof.is_constant:
            sl = slice(plan.start[i], plan.start[i + 1])
            v[sl], a[sl] = prof.evaluate(plan.time_s[sl])
    return v, a


@dataclass(frozen=True)
class _Draws:
    """Random draws (standard normal unless noted) for subjects and strides."""

    subj_offset: Array  # (S, C)
    subj_gain: Array  # (S, C)
    subj_shift: Array  # (S,)
    subj_cadence: Array  # (S,)
    leg_length_m: Array  # (S,) actual value
    start_phase: Array  # (T,) uniform 0-1
    stride_scale: Array  # (T, K) standard normal, duration factors
    stride_offset: Array  # (T, K, C)
    stride_gain: Array  # (T, K, C)
    stride_shift: Array  # (T, K)


def _balanced(z: Array) -> Array:
    """Standardise draws over subjects (axis 0) to mean 0 and sd 1 when there are at least
    3 subjects, so that every cohort is centred on the template and has the calibrated
    spread (a balanced sample rather than a luck-of-the-draw one)."""
    if z.shape[0] < 3:
        return z
    return np.asarray((z - z.mean(axis=0)) / z.std(axis=0, ddof=1))


def _draws(
    rng: np.random.Generator, n_subjects: int, n_trials: int, n_knots: int, tpl: GaitTemplate
) -> _Draws:
    c = len(CHANNELS)
    var = tpl.walk.variation
    return _Draws(
        subj_offset=_balanced(rng.standard_normal((n_subjects, c))),
        subj_gain=_balanced(rng.standard_normal((n_subjects, c))),
        subj_shift=_balanced(rng.standard_normal(n_subjects)),
        subj_cadence=_balanced(rng.standard_normal(n_subjects)),
        leg_length_m=np.clip(
            var.leg_length_mean_m
            + var.leg_length_sd_m * _balanced(rng.standard_normal(n_subjects)),
            0.6 * var.leg_length_mean_m,
            1.4 * var.leg_length_mean_m,
        ),
        start_phase=rng.uniform(0.0, 1.0, n_trials),
        stride_scale=rng.standard_normal((n_trials, n_knots)),
        stride_offset=rng.standard_normal((n_trials, n_knots, c)),
        stride_gain=rng.standard_normal((n_trials, n_knots, c)),
        stride_shift=rng.standard_normal((n_trials, n_knots)),
    )


def _blend(tpl: GaitTemplate, w: Array, name: str) -> Array:
    """A per-sample variation sd (N, C) or (N,) blended between the regimes."""
    walk = np.asarray(getattr(tpl.walk.variation, name), dtype=float)
    run = np.asarray(getattr(tpl.run.variation, name), dtype=float)
    ww = w[:, None] if walk.ndim else w
    return np.asarray((1.0 - ww) * walk + ww * run)


def _cadence_hz(tpl: GaitTemplate, v: Array, w: Array, d: _Draws, subj: IntArray) -> Array:
    """Stride frequency (Hz) per sample with Froude scaling by leg length."""
    scale = np.sqrt(tpl.walk.variation.leg_length_mean_m / d.leg_length_m[subj])
    cv = _blend(tpl, w, "subject_cadence_cv")
    spm = tpl.cadence_spm(v * scale) * scale * (1.0 + cv * d.subj_cadence[subj])
    return np.asarray(np.maximum(spm, 5.0) / 60.0)


def _phase(
    plan: _Plan, f_hz: Array, d: _Draws, cv: Array, rate_hz: float
) -> tuple[Array, Array, IntArray]:
    """Continuous phase (cycles), its rate (cycles/s) and the global stride index."""
    n_trials, n_knots = d.stride_scale.shape
    inc = np.r_[0.0, 0.5 * (f_hz[1:] + f_hz[:-1]) / rate_hz]
    inc[plan.start[:-1]] = 0.0
    cum = np.cumsum(inc)
    phi0 = cum - cum[plan.start[:-1]][plan.trial_of] + d.start_phase[plan.trial_of]
    cv_trial = cv[plan.start[:-1]]
    scale = np.clip(1.0 + cv_trial[:, None] * d.stride_scale, 0.7, 1.3)  # (T, K)
    knots = np.concatenate([np.zeros((n_trials, 1)), np.cumsum(scale, axis=1)], axis=1)
    offs = np.arange(n_trials)[:, None] * _KNOT_OFFSET
    if np.any(phi0 - d.start_phase[plan.trial_of] > _KNOT_OFFSET / 2):
        raise ParameterError("trial too long for the synthesis (more than 5000 strides)")
    xp = (knots + offs).ravel()
    fp = (np.arange(n_knots + 1)[None, :] + offs).ravel().astype(float)
    toff = offs[plan.trial_of, 0]
    phi = np.interp(phi0 + toff, xp, fp) - toff
    k = np.floor(phi).astype(np.int64)
    if np.any(k >= n_knots - 1):
        raise ParameterError("internal: too few stride knots for the trial length")
    rate = f_hz / scale[plan.trial_of, k]
    return phi, rate, plan.trial_of * n_knots + k


def _knot_params(tpl: GaitTemplate, d: _Draws, plan: _Plan, v: Array, gk: IntArray) -> Array:
    """Per stride knot (global index), rows: channel offsets (C, deg), gains (C), the phase
    shift (cycles) and the run weight of the stride's mean speed; subject and stride
    variation combined, the sds blended by that run weight; shape (2C + 2, knots).

    The run weight is per stride so that a walk-run transition happens within one stride's
    late swing (as people switch gait), not within a few samples of a fast speed step."""
    n_trials, n_knots = d.stride_shift.shape
    total = n_trials * n_knots
    count = np.bincount(gk, minlength=total)
    vk = np.bincount(gk, weights=v, minlength=total) / np.maximum(count, 1)
    vk = vk[np.maximum.accumulate(np.where(count > 0, np.arange(total), 0))]
    wk, _ = tpl.run_weight(vk)
    subj = np.repeat(plan.subject, n_knots)
    c = len(CHANNELS)

    def sd(name: str) -> Array:
        walk = np.asarray(getattr(tpl.walk.variation, name), dtype=float)
        run = np.asarray(getattr(tpl.run.variation, name), dtype=float)
        ww = wk[:, None] if walk.ndim else wk
        return np.asarray((1.0 - ww) * walk + ww * run)

    mult = (1.0 - wk) * tpl.walk.variation.stride_multiplier(vk)
    mult += wk * tpl.run.variation.stride_multiplier(vk)
    out = np.empty((total, 2 * c + 2))
    out[:, 2 * c + 1] = wk
    out[:, :c] = sd("subject_offset_sd_deg") * d.subj_offset[subj]
    out[:, :c] += (sd("stride_offset_sd_deg") * mult[:, None]) * d.stride_offset.reshape(total, c)
    out[:, c : 2 * c] = 1.0 + sd("subject_gain_sd") * d.subj_gain[subj]
    out[:, c : 2 * c] += (sd("stride_gain_sd") * mult[:, None]) * d.stride_gain.reshape(total, c)
    out[:, 2 * c] = 0.01 * sd("subject_phase_shift_sd_pct") * d.subj_shift[subj]
    out[:, 2 * c] += 0.01 * sd("stride_phase_shift_sd_pct") * mult * d.stride_shift.ravel()
    return np.ascontiguousarray(out.T)


def _chunks(knots: FloatArray, gk: IntArray) -> list[slice]:
    """Sample ranges of at most :data:`_CHUNK` samples that never mix pure walking, pure
    running and regime blends (so a pure chunk evaluates one regime without indexing)."""
    w_here, w_next = knots[-1][gk], knots[-1][gk + 1]
    kind = np.where((w_here <= 0) & (w_next <= 0), 0, np.where((w_here >= 1) & (w_next >= 1), 1, 2))
    cuts = np.r_[0, np.flatnonzero(np.diff(kind)) + 1, kind.size]
    out: list[slice] = []
    for a, b in itertools.pairwise(cuts):
        out.extend(slice(lo, min(lo + _CHUNK, int(b))) for lo in range(int(a), int(b), _CHUNK))
    return out


def _template_chunk(
    tpl: GaitTemplate, theta: Array, v: Array, w: Array, dw: Array
) -> tuple[Array, Array, Array, Array, Array, Array]:
    """Regime-blended joint angles and cycle means (J, n); for the ankle: d/dphase of the
    curves at fixed weight, d/dphase through the run weight ``w`` (its derivative ``dw``
    per cycle) of the angle and of the mean, and d/dspeed of the angle and of the mean."""
    a_j = JOINTS.index("ankle_angle")
    n = v.size
    basis = basis_rows(theta, tpl.n_harmonics)
    q, mean = np.zeros((len(JOINTS), n), v.dtype), np.zeros((len(JOINTS), n), v.dtype)
    dq, dq_w, dm_w, vq, vm = (np.zeros(n, v.dtype) for _ in range(5))
    for regime, weight, sign in ((tpl.walk, 1.0 - w, -1.0), (tpl.run, w, 1.0)):
        sel = np.flatnonzero(weight > 0.0)
        if sel.size == 0:
            continue
        idx: slice | IntArray = slice(None) if sel.size == n else sel
        rq, rm, rdq, rvq, rvm = regime.evaluate(basis[:, idx], v[idx])
        if sel.size == n and np.all(weight == 1.0) and not dw.any():
            return rq, rm, rdq, np.zeros((2, n), v.dtype), rvq, rvm
        ww, dww = weight[idx], sign * dw[idx]
        q[:, idx] += ww * rq
        mean[:, idx] += ww * rm
        dq[idx] += ww * rdq
        dq_w[idx] += dww * rq[a_j]
        dm_w[idx] += dww * rm[a_j]
        vq[idx] += ww * rvq
        vm[idx] += ww * rvm
    return q, mean, dq, np.stack([dq_w, dm_w]), vq, vm


def _angles_chunk(
    tpl: GaitTemplate, sl: slice, v: Array, acc: Array, phi: Array, rate: Array, gk: IntArray,
    knots: FloatArray,
) -> tuple[FloatArray, FloatArray, FloatArray]:  # fmt: skip
    """Joint angles (8, n) with variation, the ankle velocity and the run weight (n,),
    computed in float32 (angles to ~1e-5 deg; twice the speed of float64)."""
    f32 = np.float32
    v, acc, rate, gk = v[sl].astype(f32), acc[sl].astype(f32), rate[sl].astype(f32), gk[sl]
    c = len(CHANNELS)
    a_ch, a_j = CHANNELS.index("ankle"), JOINTS.index("ankle_angle")
    frac = (phi[sl] - np.floor(phi[sl])).astype(f32)
    h, dh = stride_blend(frac)
    pa, pb = np.take(knots, gk, axis=1), np.take(knots, gk + 1, axis=1)
    diff = pb - pa
    par = pa + h * diff
    dpar = dh * diff[[a_ch, c + a_ch, 2 * c, 2 * c + 1]]  # d/dphase: offset, gain, shift, w
    offset, gain, shift, w = par[:c], par[c : 2 * c], par[2 * c], par[2 * c + 1]
    q, mean, dq, dq_w, vq, vm = _template_chunk(tpl, frac - shift, v, w, dpar[3])
    ch, cm = joints_to_channels(q), joints_to_channels(mean)
    joints = channels_to_joints(cm + gain * (ch - cm) + offset)
    g_a = gain[a_ch]
    dalpha_dphi = (
        g_a * (dq * (1.0 - dpar[2]) + dq_w[0])
        + (1.0 - g_a) * dq_w[1]
        + dpar[1] * (q[a_j] - mean[a_j])
        + dpar[0]
    )
    dalpha_dv = g_a * vq + (1.0 - g_a) * vm
    return joints, dalpha_dphi * rate + dalpha_dv * acc, w


def synthesize_cohort(
    n_subjects: int = 10,
    speeds_mps: tuple[float, ...] | list[float] = DEFAULT_SPEEDS,
    ramps: bool | tuple[SpeedProfile, ...] = True,
    rate_hz: float = 100.0,
    seed: int = 0,
    template: GaitTemplate | None = None,
    imu: VirtualImu | None = None,
    duration_s: float | None = None,
    progress: ProgressFn | None = None,
    ankle_shank_coupling: float = 0.0,
) -> Dataset:
    """A labelled synthetic cohort (one right-leg trial per subject and speed or profile).

    ``duration_s=None`` makes each constant-speed trial last
    :data:`DEFAULT_STRIDES_PER_TRIAL` strides at the template's cadence (at least
    :data:`MIN_TRIAL_S`); speed-change trials keep their profile's length. ``ramps=True``
    adds :data:`DEFAULT_RAMPS`; a tuple of profiles adds those instead. ``progress(done,
    total)`` is called per chunk of samples. ``ankle_shank_coupling`` (deg per deg, 0: off)
    shifts each subject's walking ankle by that multiple of its shank offset
    (:func:`~anklegait.data.synth.coupling.couple_ankle_to_shank`).
    """
    if n_subjects < 1:
        raise ParameterError("n_subjects must be >= 1")
    if not 10.0 <= rate_hz <= 2000.0:
        raise ParameterError(f"rate_hz must be 10-2000 Hz, got {rate_hz}")
    if duration_s is not None and duration_s <= 1.0:
        raise ParameterError(f"duration_s must be > 1 s, got {duration_s}")
    tpl = template if template is not None else load_template()
    imu = imu if imu is not None else VirtualImu()
    profiles = _profiles(tpl, speeds_mps, ramps, duration_s)
    if not profiles:
        raise ParameterError("nothing to synthesise: no speeds and no ramps")
    plan = _plan(n_subjects, profiles, rate_hz)
    max_cycles = max(p.duration_s for p in profiles) * float(tpl.cadence_spm(np.array([8.0]))[0])
    n_knots = int(np.ceil(max(max_cycles, 60.0) / 60.0 * 1.5)) + 4
    rng = np.random.default_rng(seed)
    draws = _draws(rng, n_subjects, len(plan.profiles), n_knots, tpl)
    v, acc = _speed(plan)
    subj = plan.subject[plan.trial_of]
    w_all, _ = tpl.run_weight(v)
    f_hz = _cadence_hz(tpl, v, w_all, draws, subj)
    phi, rate, gk = _phase(plan, f_hz, draws, _blend(tpl, w_all, "stride_duration_cv"), rate_hz)
    n = v.size
    joints, ankle_v = np.empty((8, n)), np.empty(n)
    knots = _knot_params(tpl, draws, plan, v, gk).astype(np.float32)  # chunks run in float32
    w_stride = np.empty(n)
    R = np.empty((n, 3, 3))
    for sl in _chunks(knots, gk):
        joints[:, sl], ankle_v[sl], w_stride[sl] = _angles_chunk(
            tpl, sl, v, acc, phi, rate, gk, knots
        )
        R[sl] = _tibia(tpl, joints[:7, sl].T, w_stride[sl])
        if progress is not None:
            progress(sl.stop // 2, n)
    imu_cols = _measure(imu, R, plan, rng)
    if progress is not None:
        progress(n, n)
    frame = _frame(plan, v, w_stride, phi, gk, joints, ankle_v, imu_cols, rate_hz)
    if ankle_shank_coupling:
        frame = couple_ankle_to_shank(frame, ankle_shank_coupling, tpl)
    provenance = {
        "source": "synthetic",
        "generator": "anklegait.data.synth.synthesize_cohort",
        "seed": seed,
        "n_subjects": n_subjects,
        "speeds_mps": list(speeds_mps),
        "profiles": [p.name for p in profiles],
        "rate_hz": rate_hz,
        "duration_s": duration_s,
        "imu_mount_zxy_deg": list(imu.mount_zxy_deg),
        "imu_noise": dict(imu.noise.__dict__),
        "template_source": tpl.source,
        **({"ankle_shank_coupling": ankle_shank_coupling} if ankle_shank_coupling else {}),
    }
    return Dataset(frame, provenance)


#: Time gap (s) put between trials when an ideal IMU measures them all in one call.
_TRIAL_GAP_S = 1.0e6


def _measure(imu: VirtualImu, R: Array, plan: _Plan, rng: np.random.Generator) -> dict[str, Array]:
    """The six IMU signals of every trial.

    An ideal sensor measures groups of consecutive trials (about :data:`_CHUNK` samples) in
    one call each, on a time axis with a huge gap between trials: the central-difference
    rate at a trial's first (last) sample then averages the one-sided rate with a rate
    across the gap that is ~1e-4 deg/s, so doubling it gives the one-sided rate the trial
    gets on its own. With noise each trial is measured alone with its own generator."""
    n_trials = len(plan.profiles)
    cols = {c: np.empty(R.shape[0]) for c in IMU_COLUMNS}
    if not imu.noise.is_ideal:
        rngs = rng.spawn(n_trials)
        for i in range(n_trials):
            sl = slice(plan.start[i], plan.start[i + 1])
            sig = imu.measure(R[sl], plan.time_s[sl], 0.0, "right", rngs[i])
            for c in IMU_COLUMNS:
                cols[c][sl] = sig[c]
        return cols
    first = 0
    while first < n_trials:
        last = int(np.searchsorted(plan.start, plan.start[first] + _CHUNK, side="right"))
        last = min(max(last - 1, first + 1), n_trials)
        lo, hi = int(plan.start[first]), int(plan.start[last])
        t = plan.time_s[lo:hi] + (plan.trial_of[lo:hi] - first) * _TRIAL_GAP_S
        sig = imu.measure(R[lo:hi], t, 0.0, "right")
        inner = plan.start[first + 1 : last] - lo
        edges = np.r_[inner, inner - 1]
        for c in IMU_COLUMNS:
            if c in IMU_COLUMNS[3:]:
                sig[c][edges] *= 2.0
            cols[c][lo:hi] = sig[c]
        first = last
    for c in IMU_COLUMNS[:3]:  # undo unwrapping carried across trials
        trial_mean = np.bincount(plan.trial_of, weights=cols[c]) / np.diff(plan.start)
        cols[c] -= 360.0 * np.round(trial_mean / 360.0)[plan.trial_of]
    return cols


def _tibia(tpl: GaitTemplate, chain: Array, w: Array) -> Array:
    """Tibia orientations (n, 3, 3) with each regime's constant offset (one matrix product
    over all rows) and the exact blended offset where the run weight is between 0 and 1."""
    R = tibia_orientation(chain)
    flat = R.reshape(-1, 3)
    out = np.empty_like(R)
    walk, run = w <= 0.0, w >= 1.0
    for mask, regime in ((walk, tpl.walk), (run, tpl.run)):
        if mask.all():
            return np.asarray((flat @ offset_matrix(regime.tibia_offset_zxy_deg)).reshape(R.shape))
        if mask.any():
            out[mask] = R[mask] @ offset_matrix(regime.tibia_offset_zxy_deg)
    mixed = ~(walk | run)
    if mixed.any():
        wm = w[mixed][:, None]
        off = (1 - wm) * np.asarray(tpl.walk.tibia_offset_zxy_deg) + wm * np.asarray(
            tpl.run.tibia_offset_zxy_deg
        )
        out[mixed] = tibia_orientation(chain[mixed], off)
    return out


def _profiles(
    tpl: GaitTemplate,
    speeds: tuple[float, ...] | list[float],
    ramps: bool | tuple[SpeedProfile, ...],
    duration_s: float | None,
) -> list[SpeedProfile]:
    out = []
    for s in speeds:
        if not 0.1 <= float(s) <= 8.0:
            raise ParameterError(f"speed {s} m/s outside 0.1-8 m/s")
        if duration_s is None:
            spm = float(tpl.cadence_spm(np.array([float(s)]))[0])
            dur = max(np.ceil(DEFAULT_STRIDES_PER_TRIAL * 60.0 / spm * 10) / 10, MIN_TRIAL_S)
        else:
            dur = duration_s
        out.append(constant(float(s), float(dur)))
    if ramps is True:
        out.extend(DEFAULT_RAMPS)
    elif ramps:
        out.extend(ramps)
    return out


def _cat(codes: IntArray, names: list[str]) -> pd.Categorical[str]:
    return pd.Categorical.from_codes(codes, categories=pd.Index(names))


def _frame(
    plan: _Plan, v: Array, w: Array, phi: Array, gk: IntArray, joints: Array,
    ankle_v: Array, imu_cols: dict[str, Array], rate_hz: float,
) -> pd.DataFrame:  # fmt: skip
    n_trials = len(plan.profiles)
    first, last = gk[plan.start[:-1]], gk[plan.start[1:] - 1]
    valid = (gk > first[plan.trial_of]) & (gk < last[plan.trial_of])
    stride_index = np.where(valid, gk - first[plan.trial_of] - 1, -1)
    heel = np.r_[False, gk[1:] != gk[:-1]]
    heel[plan.start[:-1]] = False
    run_share = np.bincount(plan.trial_of, weights=w, minlength=n_trials) / np.diff(plan.start)
    task_code = (run_share >= 0.5).astype(np.int64)
    n_subj = int(plan.subject.max()) + 1
    subj_names = [f"synth-{i + 1:02d}" for i in range(n_subj)]
    trial_names = sorted({p.name for p in plan.profiles})
    trial_code = np.array([trial_names.index(p.name) for p in plan.profiles], dtype=np.int64)
    cols: dict[str, object] = {
        "subject": _cat(plan.subject[plan.trial_of], subj_names),
        "trial": _cat(trial_code[plan.trial_of], trial_names),
        "task": _cat(task_code[plan.trial_of], ["walk", "run"]),
        "side": _cat(np.zeros(v.size, dtype=np.int64), ["right", "left"]),
        "time_s": plan.time_s,
        **imu_cols,
        "phase_pct": np.minimum((phi - np.floor(phi)) * 100.0, 100.0),
        "speed_mps": v,
        "ankle_angle_deg": joints[7],
        "ankle_velocity_dps": ankle_v,
        "stride_valid": valid,
        "source": _cat(np.zeros(v.size, dtype=np.int64), ["synthetic"]),
        "sample_rate_hz": np.full(v.size, rate_hz),
        "stride_index": stride_index.astype(np.int64),
        "heel_strike": heel,
        "run_weight": w,
    }
    for i, name in enumerate(CHAIN_COLUMNS):
        cols[name] = joints[i]
    return pd.DataFrame(cols, copy=False)  # fresh arrays: skip the block consolidation

"""Fit the gait template to imported recordings (``anklegait data fit-template``).

1. Every complete stride is resampled on 100 phases (:mod:`.curves`).
2. Per regime (the recordings' ``task``) each stride's joint curves are projected on the
   Fourier basis, and the coefficients are fitted as polynomials in speed by weighted least
   squares (each trial and side weighs the same, a small ridge keeps them smooth).
3. Cadence (strides/min from the stride durations) is fitted the same way.
4. The constant tibia offset between the simple FK chain and the recorded shank
   orientation is the rotation that best maps one on the other (SVD projection).
5. Variation: per stride, the phase shift, offset and gain of each channel relative to the
   template; their sd between subjects (within speed bins) and within subject become the
   variation model, then the shank and ankle channels are rescaled so that a speed-matched
   synthetic cohort's spreads match the real ones (:mod:`.validate`), twice.
"""

from __future__ import annotations

import datetime
from collections.abc import Callable
from dataclasses import replace
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from anklegait.data.dataset import Dataset
from anklegait.data.rotations import euler_zxy, rot
from anklegait.data.strides import StrideCurves, stride_curves
from anklegait.data.synth.kinematics import CHAIN_COLUMNS, tibia_orientation
from anklegait.data.synth.template import (
    JOINTS,
    GaitTemplate,
    RegimeTemplate,
    basis_rows,
    fourier_basis,
    load_template,
)
from anklegait.data.synth.validate import bin_labels, validate_against
from anklegait.data.synth.variation import CHANNELS, VariationModel, joints_to_channels
from anklegait.errors import AnkleGaitError

Array = NDArray[np.float64]
JOINT_COLUMNS: tuple[str, ...] = (*CHAIN_COLUMNS, "ankle_angle_deg")
SHANK_COLUMNS = (
    "shank_angle_sagittal_deg",
    "shank_angle_coronal_deg",
    "shank_angle_transverse_deg",
)
ProgressFn = Callable[[float, str], None]
_SHIFTS = np.linspace(-0.08, 0.08, 65)
#: Speeds (m/s) below / above which stride-to-stride variation may grow, per regime.
STRIDE_SPEED_THRESHOLDS_MPS = {"walk": (1.0, 1.75), "run": (3.0, 4.0)}
#: Cap on measured gain sds (a gain of 1 - 3 sd must stay positive).
MAX_GAIN_SD = 0.25


class FitError(AnkleGaitError, ValueError):
    """The recordings cannot calibrate a template (missing columns, too few strides)."""


def _weights(curves: StrideCurves) -> Array:
    """Each (subject, trial, side) weighs the same in total."""
    keys = pd.Series([f"{a}|{b}|{c}" for a, b, c in zip(curves.subject, curves.trial,
                                                        curves.side, strict=True)])  # fmt: skip
    return np.asarray(1.0 / keys.map(keys.value_counts()).to_numpy(float))


def _poly_fit(u: Array, y: Array, w: Array, degree: int, ridge: float = 1e-3) -> Array:
    """Weighted ridge least squares of ``y`` (n, ...) on powers of ``u``; (degree+1, ...)."""
    degree = min(degree, max(len(np.unique(np.round(u, 3))) - 1, 0))
    V = u[:, None] ** np.arange(degree + 1)
    A = V.T @ (w[:, None] * V) + ridge * np.diag(np.r_[0.0, np.ones(degree)]) * w.sum()
    return np.asarray(np.linalg.solve(A, V.T @ (w[:, None] * y.reshape(len(u), -1))))


def fit_regime(
    curves: StrideCurves, name: str, n_harmonics: int, degree: int
) -> tuple[RegimeTemplate, dict[str, float]]:
    """Coefficients and cadence of one regime from its strides."""
    if curves.n_strides < 3:
        raise FitError(f"regime '{name}': need at least 3 complete strides, got {curves.n_strides}")
    lo, hi = float(curves.speed_mps.min()), float(curves.speed_mps.max())
    if hi - lo < 0.2:
        lo, hi = lo - 0.1, hi + 0.1
    lo = max(lo, 0.05)
    center, scale = 0.5 * (lo + hi), 0.5 * (hi - lo)
    u = (curves.speed_mps - center) / scale
    w = _weights(curves)
    B, _ = fourier_basis(curves.phase_frac, n_harmonics)
    proj = np.linalg.pinv(B)  # (M, P)
    coef = np.zeros((len(JOINTS), B.shape[1], degree + 1))
    resid = {}
    for j, col in enumerate(JOINT_COLUMNS):
        a = curves.values[col] @ proj.T  # (n, M)
        c = _poly_fit(u, a, w, degree)  # (D1', M)
        coef[j, :, : c.shape[0]] = c.T
        fitted = (u[:, None] ** np.arange(c.shape[0])) @ c @ B.T
        resid[col] = float(
            np.sqrt(np.average(np.mean((curves.values[col] - fitted) ** 2, 1), weights=w))
        )
    spm = 60.0 / curves.duration_s
    cad = _poly_fit(u, spm, w, min(degree, 2)).ravel()
    regime = RegimeTemplate(name, lo, hi, coef, tuple(cad))
    return regime, resid


def fit_tibia_offset(frame: pd.DataFrame) -> tuple[tuple[float, float, float], Array, Array]:
    """The constant tibia offset (Z-X-Y deg) and the RMS angle discrepancy (deg, sagittal,
    coronal, transverse) between the FK chain and the recorded shank angles, before and
    after applying it."""
    rows = frame.loc[frame["stride_valid"].to_numpy(bool)]
    R = tibia_orientation(rows[list(CHAIN_COLUMNS)].to_numpy(float))
    ang = np.deg2rad(rows[list(SHANK_COLUMNS)].to_numpy(float))
    Rt = rot("z", ang[:, 0]) @ rot("x", ang[:, 1]) @ rot("y", ang[:, 2])
    M = np.einsum("nji,njk->ik", R, Rt)
    U, _, Vt = np.linalg.svd(M)
    off = U @ np.diag([1.0, 1.0, np.linalg.det(U @ Vt)]) @ Vt

    def rms(Rm: Array) -> Array:
        d = (np.rad2deg(euler_zxy(Rm) - ang) + 180.0) % 360.0 - 180.0
        return np.asarray(np.sqrt(np.mean(d**2, axis=0)))

    zxy = np.rad2deg(euler_zxy(off))
    return (float(zxy[0]), float(zxy[1]), float(zxy[2])), rms(R), rms(R @ off)


def _template_channels(regime: RegimeTemplate, curves: StrideCurves, shift: Array) -> Array:
    """Template channel curves (n, C, P) at each stride's speed, shifted by ``shift``."""
    n, P = curves.n_strides, curves.phase_frac.size
    phase = (curves.phase_frac[None, :] - shift[:, None]).ravel()
    speed = np.repeat(curves.speed_mps, P)
    q = regime.evaluate(basis_rows(phase, regime.n_harmonics), speed)[0]  # (J, n*P)
    return joints_to_channels(q).reshape(len(CHANNELS), n, P).transpose(1, 0, 2)


def _stride_parameters(regime: RegimeTemplate, curves: StrideCurves) -> dict[str, Array]:
    """Per-stride phase shift (cycles), channel offsets (deg) and gains vs the template."""
    n = curves.n_strides
    q = np.stack([curves.values[c] for c in JOINT_COLUMNS])  # (J, n, P)
    x = joints_to_channels(q.reshape(len(JOINTS), -1)).reshape(len(CHANNELS), n, -1)
    x = x.transpose(1, 0, 2)  # (n, C, P)
    sag = [CHANNELS.index(c) for c in ("thigh", "shank", "ankle")]
    xc = x - x.mean(axis=2, keepdims=True)
    cost = np.empty((_SHIFTS.size, n))
    for i, s in enumerate(_SHIFTS):
        t = _template_channels(regime, curves, np.full(n, s))
        tc = t - t.mean(axis=2, keepdims=True)
        cost[i] = np.sum((xc[:, sag] - tc[:, sag]) ** 2, axis=(1, 2))
    shift = _SHIFTS[np.argmin(cost, axis=0)]
    t = _template_channels(regime, curves, shift)
    tc = t - t.mean(axis=2, keepdims=True)
    gain = np.sum(xc * tc, axis=2) / np.maximum(np.sum(tc * tc, axis=2), 1e-9)
    offset = x.mean(axis=2) - t.mean(axis=2)
    spm = 60.0 / curves.duration_s
    log_cad = np.log(spm / regime.cadence_spm(curves.speed_mps))
    return {"shift": shift, "offset": offset, "gain": gain, "log_cadence": log_cad}


def _spreads(
    values: Array, subject: NDArray[np.str_], group: NDArray[np.str_]
) -> tuple[Array, Array]:
    """Between-subject (within groups, corrected for stride noise) and within-subject sd of
    ``values`` (n, ...)."""
    v = values.reshape(len(values), -1)
    ss_w, dof_w = np.zeros(v.shape[1]), 0
    ss_b, dof_b, noise = np.zeros(v.shape[1]), 0, 0.0
    for g in np.unique(group):
        in_g = group == g
        means, counts = [], []
        for s in np.unique(subject[in_g]):
            m = in_g & (subject == s)
            means.append(v[m].mean(axis=0))
            counts.append(int(m.sum()))
            if m.sum() > 1:
                ss_w += np.sum((v[m] - v[m].mean(axis=0)) ** 2, axis=0)
                dof_w += int(m.sum()) - 1
        if len(means) > 1:
            mm = np.stack(means)
            ss_b += np.sum((mm - mm.mean(axis=0)) ** 2, axis=0)
            dof_b += len(means) - 1
            noise += float(np.mean(1.0 / np.asarray(counts))) * (len(means) - 1)
    var_w = ss_w / dof_w if dof_w else np.full(v.shape[1], np.nan)
    if dof_b:
        var_b = np.maximum(ss_b / dof_b - np.nan_to_num(var_w) * noise / dof_b, 0.0)
    else:
        var_b = np.full(v.shape[1], np.nan)
    return np.sqrt(var_b), np.sqrt(var_w)


def measure_variation(
    regime: RegimeTemplate, curves: StrideCurves, base: VariationModel
) -> tuple[VariationModel, dict[str, Any]]:
    """Variation sds measured from the strides; unmeasurable ones keep ``base``'s values."""
    p = _stride_parameters(regime, curves)
    group = bin_labels(curves.task, curves.speed_mps)
    out = base.to_dict()
    diag: dict[str, Any] = {}
    for key, field_b, field_w, scale in (
        ("offset", "subject_offset_sd_deg", "stride_offset_sd_deg", 1.0),
        ("gain", "subject_gain_sd", "stride_gain_sd", 1.0),
        ("shift", "subject_phase_shift_sd_pct", "stride_phase_shift_sd_pct", 100.0),
    ):
        b, w = _spreads(p[key], curves.subject, group)
        if key == "gain":  # small-amplitude channels give noisy gains; keep curves upright
            b, w = np.minimum(b, MAX_GAIN_SD), np.minimum(w, MAX_GAIN_SD)
        for fname, val in ((field_b, b * scale), (field_w, w * scale)):
            old = np.asarray(out[fname], dtype=float)
            new = np.where(np.isfinite(val), val, old)
            out[fname] = new.tolist() if old.ndim else float(new.ravel()[0])
            diag[fname] = out[fname]
    b, w = _spreads(p["log_cadence"], curves.subject, group)
    froude = 0.5 * base.leg_length_sd_m / base.leg_length_mean_m
    if np.isfinite(b[0]):
        out["subject_cadence_cv"] = float(np.sqrt(max(b[0] ** 2 - froude**2, 0.0)))
    if np.isfinite(w[0]):
        out["stride_duration_cv"] = float(min(w[0], 0.1))
    diag["subject_cadence_cv"] = out["subject_cadence_cv"]
    diag["stride_duration_cv"] = out["stride_duration_cv"]
    return VariationModel.from_dict(out), diag


_GRID = np.linspace(0.0, 12.0, 61)


def _within_fit(
    var: VariationModel, speeds: Array, ratios: Array, weights: Array
) -> tuple[Array, float, float]:
    """Channel scales (C',) and the slow and fast stride gains that best give the wanted
    stride sds ``sd * m(v) / ratio`` (weighted least squares in log over bins; ``ratios``
    (C', B), ``weights`` (B,), e.g. the bins' degrees of freedom)."""
    want = np.log(var.stride_multiplier(speeds))[None, :] - np.log(ratios)
    xs = np.maximum(0.0, 1.0 - speeds / var.stride_slow_speed_mps)
    xf = np.maximum(0.0, speeds / var.stride_fast_speed_mps - 1.0)
    w = weights / weights.sum()
    best: tuple[float, Array, float, float] = (np.inf, np.zeros(len(ratios)), 0.0, 0.0)
    for gs in _GRID if xs.any() else _GRID[:1]:
        for gf in _GRID if xf.any() else _GRID[:1]:
            resid = want - np.log1p(gs * xs + gf * xf)[None, :]
            scales = resid @ w
            cost = float(np.sum(w * (resid - scales[:, None]) ** 2))
            if cost < best[0] - 1e-12:
                best = (cost, scales, float(gs), float(gf))
    return np.exp(best[1]), best[2], best[3]


def _rescale(tpl: GaitTemplate, rows: list[dict[str, Any]]) -> GaitTemplate:
    """Scale the shank and ankle channel sds of each regime by real/synthetic spread: the
    subject sds by the mean ratio over bins, the stride sds and the slow and fast stride
    gains by :func:`_within_fit`; the subject and stride phase-shift sds (which move every
    channel) by the geometric mean of the two channels' factors."""
    cols = {"shank_angle_sagittal_deg": "shank", "ankle_angle_deg": "ankle"}
    regimes = {}
    for regime in (tpl.walk, tpl.run):
        var = regime.variation.to_dict()
        mine = [r for r in rows if r["bin"].startswith(regime.name) and r["column"] in cols]
        factors = []
        for col, ch in cols.items():
            k = CHANNELS.index(ch)
            ratios = [r["between_ratio"] for r in mine if r["column"] == col]
            good = [x for x in ratios if np.isfinite(x) and x > 0]
            if good:
                factor = float(np.clip(np.exp(-np.mean(np.log(good))), 0.33, 3.0))
                factors.append(factor)
                for f in ("subject_offset_sd_deg", "subject_gain_sd"):
                    var[f][k] *= factor
        if factors:  # the phase shift moves every channel: scale it by the mean factor
            var["subject_phase_shift_sd_pct"] *= float(np.exp(np.mean(np.log(factors))))
        bins = sorted({r["bin"] for r in mine})
        table = {(r["bin"], r["column"]): r for r in mine}
        usable = [b for b in bins if all(
            (b, c) in table and np.isfinite(table[(b, c)]["within_ratio"])
            and table[(b, c)]["within_ratio"] > 0 for c in cols)]  # fmt: skip
        if usable:
            speeds = np.array([table[(b, next(iter(cols)))]["real_speed_mps"] for b in usable])
            within = np.array([[table[(b, c)]["within_ratio"] for b in usable] for c in cols])
            dof = np.array([max(table[(b, next(iter(cols)))]["real_strides"]
                                - table[(b, next(iter(cols)))]["real_subjects"], 1)
                            for b in usable], dtype=float)  # fmt: skip
            scales, g_slow, g_fast = _within_fit(regime.variation, speeds, within, dof)
            scales = np.clip(scales, 0.33, 3.0)
            for (_, ch), scale in zip(cols.items(), scales, strict=True):
                k = CHANNELS.index(ch)
                for f in ("stride_offset_sd_deg", "stride_gain_sd"):
                    var[f][k] *= float(scale)
            var["stride_phase_shift_sd_pct"] *= float(np.exp(np.mean(np.log(scales))))
            var["stride_slow_gain"], var["stride_fast_gain"] = g_slow, g_fast
        regimes[regime.name] = replace(regime, variation=VariationModel.from_dict(var))
    return replace(tpl, walk=regimes["walk"], run=regimes["run"])


def fit_template_to(
    data: Dataset,
    command: str = "anklegait.data.synth.fit.fit_template_to",
    seed: int = 0,
    progress: ProgressFn | None = None,
    n_harmonics: int = 8,
    degree: int = 2,
    calibrate_iterations: int = 4,
) -> tuple[GaitTemplate, list[str]]:
    """Fit a template to imported recordings; returns it and a human-readable report."""
    missing = [c for c in (*JOINT_COLUMNS, *SHANK_COLUMNS) if c not in data.frame.columns]
    if missing:
        raise FitError(
            f"the recordings lack column(s) {', '.join(missing)} (import them with "
            "`anklegait data import-opensim`, which writes the joint-angle columns)"
        )
    say = progress or (lambda f, what: None)
    say(0.05, "stride curves")
    curves = stride_curves(data.frame, (*JOINT_COLUMNS, *SHANK_COLUMNS))
    base = load_template()
    report: list[str] = []
    regimes = {}
    for name in ("walk", "run"):
        say(0.1 if name == "walk" else 0.2, f"fitting {name}")
        sub = curves.select(curves.task == name)
        regime, resid = fit_regime(sub, name, n_harmonics, degree)
        frame = data.frame.loc[data.frame["task"].astype(str) == name]
        offset, before, after = fit_tibia_offset(frame)
        thresholds = STRIDE_SPEED_THRESHOLDS_MPS[name]
        start = replace(
            getattr(base, name).variation,
            stride_slow_speed_mps=thresholds[0], stride_fast_speed_mps=thresholds[1],
            stride_slow_gain=0.0, stride_fast_gain=0.0,
        )  # fmt: skip
        var, _ = measure_variation(regime, sub, start)
        regimes[name] = replace(regime, tibia_offset_zxy_deg=offset, variation=var)
        report.append(
            f"{name}: {sub.n_strides} strides of {len(set(sub.subject))} subjects, "
            f"{regime.speed_min_mps:.2f}-{regime.speed_max_mps:.2f} m/s; fit RMS (deg) "
            + ", ".join(f"{k.removesuffix('_deg')} {v:.2f}" for k, v in resid.items())
        )
        report.append(
            f"{name}: FK chain vs recorded shank angles RMS (sag, cor, trans) "
            f"{np.round(before, 2).tolist()} deg -> {np.round(after, 2).tolist()} deg after "
            f"a constant tibia offset of {np.round(offset, 2).tolist()} deg (Z-X-Y)"
        )
    recordings = sorted({f"{s}/{t}" for s, t in zip(curves.subject, curves.trial, strict=True)})
    parts = data.provenance.get("pooled", [data.provenance])
    imports = [
        {k: p[k] for k in ("importer", "root") if k in p}
        | ({"engine": p["options"].get("engine")} if isinstance(p.get("options"), dict) else {})
        for p in parts
        if isinstance(p, dict)
    ]
    source = {
        "kind": "fitted to recordings",
        "recordings": recordings,
        "datasets": sorted({str(s) for s in data.frame.get("source", pd.Series(["?"])).unique()}),
        "imported_with": imports,
        "command": command,
        "date": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d"),
        "n_harmonics": n_harmonics,
        "speed_degree": degree,
    }
    tpl = GaitTemplate(regimes["walk"], regimes["run"], source=source)
    for it in range(calibrate_iterations):
        say(0.4 + 0.5 * it / max(calibrate_iterations, 1), f"calibrating spreads ({it + 1})")
        rows, _, _ = validate_against(data, tpl, seed=seed)
        tpl = _rescale(tpl, rows)
    say(1.0, "done")
    return tpl, report

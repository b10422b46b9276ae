"""Fit the ankle-load template (``anklegait data ankle-moment``) to kinetic strides.

Per regime (the recordings' task, walk or run), in the style of the kinematic template's
fit (:mod:`anklegait.data.synth.fit`):

1. each stride's stance moment (on the stance fraction) is projected on ``sin(kπs)``,
   ``k = 1..n_stance``, its swing moment on ``sin(kπs')``, ``k = 1..n_swing``, its ankle
   angle on the Fourier basis with ``n_angle`` harmonics;
2. every coefficient, the toe-off fraction and the cadence (strides/min) are fitted as
   polynomials of degree ``degree`` in ``u = (v - center) / scale`` by weighted ridge least
   squares (each trial and side weighs the same in total).

The result is a JSON-ready dict in the format :mod:`anklegait.sim.ankle_load` reads (the
plant simulation stands alone, so this module writes the format rather than importing it).
"""

from __future__ import annotations

import datetime
from typing import Any

import numpy as np
from numpy.typing import NDArray

from anklegait.data.opensim.ankle_strides import KineticStrides, bin_centres
from anklegait.errors import AnkleGaitError
from anklegait.sim.ankle_load import CONVENTIONS, FORMAT

Array = NDArray[np.float64]


class KineticsFitError(AnkleGaitError, ValueError):
    """The strides cannot calibrate an ankle-load template."""


def sine_basis(s: Array, n_terms: int) -> Array:
    """``sin(kπs)`` for ``k = 1..n_terms``: (len(s), n_terms)."""
    return np.asarray(np.sin(np.pi * np.outer(s, np.arange(1, n_terms + 1))))


def fourier_rows(p: Array, n_harmonics: int) -> Array:
    """``1, cos 2πkp, sin 2πkp`` for ``k = 1..K``: (len(p), 2K+1)."""
    k = 2.0 * np.pi * np.arange(1, n_harmonics + 1)
    out = np.empty((p.size, 2 * n_harmonics + 1))
    out[:, 0] = 1.0
    out[:, 1::2], out[:, 2::2] = np.cos(np.outer(p, k)), np.sin(np.outer(p, k))
    return out


def _weights(strides: KineticStrides) -> Array:
    """Each (trial, side) weighs the same in total."""
    keys = np.char.add(strides.trial_id.astype(str), strides.side.astype(str))
    _, inverse, counts = np.unique(keys, return_inverse=True, return_counts=True)
    return np.asarray(1.0 / counts[inverse], dtype=float)


def poly_fit(u: Array, y: Array, w: Array, degree: int, ridge: float = 1e-3) -> Array:
    """Weighted ridge least squares of ``y`` (n, m) on ``1, u, …, u^degree``: (m, degree+1)
    (degree lowered when there are fewer distinct speeds)."""
    degree = min(degree, max(len(np.unique(np.round(u, 3))) - 1, 0))
    V = u[:, None] ** np.arange(degree + 1)
    A = V.T @ (w[:, None] * V) + ridge * np.diag(np.r_[0.0, np.ones(degree)]) * w.sum()
    return np.asarray(np.linalg.solve(A, V.T @ (w[:, None] * y.reshape(len(u), -1))).T)


def _project(values: Array, basis: Array) -> Array:
    """Least-squares coefficients (n, terms) of rows ``values`` (n, P) on ``basis`` (P, terms)."""
    return np.asarray(values @ np.linalg.pinv(basis).T)


def fit_regime(
    strides: KineticStrides, name: str, n_stance: int, n_swing: int, n_angle: int, degree: int
) -> tuple[dict[str, Any], dict[str, float]]:
    """One regime's coefficients (sim JSON layout) and fit residuals (RMS over strides)."""
    if strides.n_strides < 3:
        raise KineticsFitError(f"regime '{name}': need >= 3 kinetic strides, got "
                               f"{strides.n_strides}")  # fmt: skip
    lo, hi = float(strides.speed_mps.min()), float(strides.speed_mps.max())
    if hi - lo < 0.2:
        lo, hi = lo - 0.1, hi + 0.1
    lo = max(lo, 0.05)
    u = (strides.speed_mps - 0.5 * (lo + hi)) / (0.5 * (hi - lo))
    w = _weights(strides)
    B_st = sine_basis(bin_centres(strides.stance_moment.shape[1]), n_stance)
    B_sw = sine_basis(bin_centres(strides.swing_moment.shape[1]), n_swing)
    B_an = fourier_rows(np.arange(strides.angle_deg.shape[1]) / strides.angle_deg.shape[1],
                        n_angle)  # fmt: skip
    out: dict[str, Any] = {"name": name, "speed_min_mps": lo, "speed_max_mps": hi}
    resid: dict[str, float] = {}
    for key, values, basis in (("stance_moment", strides.stance_moment, B_st),
                               ("swing_moment", strides.swing_moment, B_sw),
                               ("angle", strides.angle_deg, B_an)):  # fmt: skip
        coef = poly_fit(u, _project(values, basis), w, degree)  # (terms, D1)
        fitted = (u[:, None] ** np.arange(coef.shape[1])) @ coef.T @ basis.T
        resid[key] = float(np.sqrt(np.average(np.mean((values - fitted) ** 2, 1), weights=w)))
        out[key] = coef
    out["toe_off_poly"] = poly_fit(u, strides.toe_off_frac[:, None], w, min(degree, 2)).ravel()
    out["cadence_poly"] = poly_fit(u, 60.0 / strides.duration_s[:, None], w, min(degree, 2))
    out["cadence_poly"] = out["cadence_poly"].ravel()
    to_fit = np.polynomial.polynomial.polyval(u, out["toe_off_poly"])
    resid["toe_off_pct"] = float(100 * np.sqrt(np.average((strides.toe_off_frac - to_fit) ** 2,
                                                          weights=w)))  # fmt: skip
    return out, resid


def _json_regime(regime: dict[str, Any]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in regime.items():
        if isinstance(value, np.ndarray):
            out[key] = np.round(value, 6).tolist()
        else:
            out[key] = value
    return out


def fit_ankle_load(
    strides: KineticStrides,
    source: dict[str, Any],
    n_stance: int = 10,
    n_swing: int = 4,
    n_angle: int = 8,
    degree: int = 2,
    transition_speed_mps: float = 1.95,
    transition_width_mps: float = 0.1,
) -> tuple[dict[str, Any], list[str]]:
    """The ankle-load JSON dict (format of :mod:`anklegait.sim.ankle_load`) and a report."""
    report: list[str] = []
    regimes = {}
    for name in ("walk", "run"):
        sub = strides.select(strides.task == name)
        regime, resid = fit_regime(sub, name, n_stance, n_swing, n_angle, degree)
        regimes[name] = _json_regime(regime)
        report.append(
            f"{name}: {sub.n_strides} strides of {len(set(sub.subject))} subjects, "
            f"{regime['speed_min_mps']:.2f}-{regime['speed_max_mps']:.2f} m/s; fit RMS "
            f"stance {resid['stance_moment']:.3f} Nm/kg, swing {resid['swing_moment']:.3f} "
            f"Nm/kg, angle {resid['angle']:.2f} deg, toe-off {resid['toe_off_pct']:.2f} %"
        )
    src = dict(source)
    src.setdefault("date", datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d"))
    src.update(n_stance_terms=n_stance, n_swing_terms=n_swing, n_angle_harmonics=n_angle,
               speed_degree=degree, provisional=False)  # fmt: skip
    data = {
        "format": FORMAT,
        "version": 1,
        "conventions": dict(CONVENTIONS),
        "transition_speed_mps": transition_speed_mps,
        "transition_width_mps": transition_width_mps,
        "source": src,
        "walk": regimes["walk"],
        "run": regimes["run"],
    }
    return data, report


def speed_bin_label(task: str, speed_mps: float) -> str:
    """Speed bin of a stride: walking in 0.2 m/s bins from 0.2, running per 1 m/s."""
    if task == "run":
        return f"run {round(speed_mps):.0f}"
    lo = 0.2 * np.floor(speed_mps / 0.2 + 1e-9)
    return f"walk {lo:.1f}-{lo + 0.2:.1f}"


def peak_table(strides: KineticStrides) -> list[dict[str, Any]]:
    """Per speed bin: strides, subjects, mean speed, mean ± sd of the per-stride peak
    plantarflexion moment (Nm/kg) and mean toe-off (%)."""
    labels = np.array([speed_bin_label(t, v) for t, v in zip(strides.task, strides.speed_mps,
                                                             strict=True)])  # fmt: skip
    rows = []
    for label in sorted(set(labels), key=lambda s: (s.split()[0] == "run", s)):
        m = labels == label
        peaks = strides.peak_moment_nm_per_kg[m]
        rows.append({
            "bin": label,
            "strides": int(m.sum()),
            "subjects": len(set(strides.subject[m])),
            "speed_mps": float(strides.speed_mps[m].mean()),
            "peak_moment_nm_per_kg": float(peaks.mean()),
            "peak_moment_sd": float(peaks.std(ddof=1)) if m.sum() > 1 else float("nan"),
            "toe_off_pct": float(100 * strides.toe_off_frac[m].mean()),
        })  # fmt: skip
    return rows

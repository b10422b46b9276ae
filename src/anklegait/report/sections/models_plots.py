"""Figures of the gait-recognition results: the paper's Fig. 5 as colour maps, error histograms.

Fig. 5 of the seed paper shows the ankle angle and angular velocity as surfaces over gait
phase and speed, measured and predicted. :func:`plot_fig5` draws them as colour maps of the
phase-binned, speed-binned means; the predicted maps bin each sample's *prediction* at its
*true* phase and speed (what the estimator output when the wearer was there). Figures are
drawn with :class:`matplotlib.figure.Figure` (no pyplot state, any backend).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from anklegait.evaluation.metrics import OUTPUTS, UNITS, output_error

# --- Fig. 5 ---------------------------------------------------------------------------------


def phase_speed_means(
    phase_pct: np.ndarray,
    speed_mps: np.ndarray,
    values: np.ndarray,
    phase_bins: int = 50,
    speed_edges_mps: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Phase edges, speed edges and the mean of ``values`` per (speed, phase) cell (NaN where
    empty); speed edges default to 0.25 m/s steps over the data's range."""
    ok = np.isfinite(phase_pct) & np.isfinite(speed_mps) & np.isfinite(values)
    p, v, x = phase_pct[ok], speed_mps[ok], values[ok]
    p_edges = np.linspace(0.0, 100.0, phase_bins + 1)
    if speed_edges_mps is None:
        lo, hi = (np.floor(v.min() * 4) / 4, np.ceil(v.max() * 4) / 4 + 0.25) if v.size else (0, 1)
        speed_edges_mps = np.arange(lo, hi + 1e-9, 0.25)
    s_edges = np.asarray(speed_edges_mps, dtype=float)
    pi = np.clip(np.digitize(p, p_edges) - 1, 0, phase_bins - 1)
    si = np.clip(np.digitize(v, s_edges) - 1, 0, s_edges.size - 2)
    shape = (s_edges.size - 1, phase_bins)
    flat = si * phase_bins + pi
    sums = np.bincount(flat, weights=x, minlength=shape[0] * shape[1]).reshape(shape)
    counts = np.bincount(flat, minlength=shape[0] * shape[1]).reshape(shape)
    means = np.divide(sums, counts, out=np.full(shape, np.nan), where=counts > 0)
    return p_edges, s_edges, means


def fill_speed_gaps(s_edges: np.ndarray, means: np.ndarray) -> np.ndarray:
    """Fill empty speed rows by linear interpolation (per phase column) between the nearest
    filled rows below and above; rows outside the filled range stay empty."""
    centres = (s_edges[:-1] + s_edges[1:]) / 2.0
    out = means.copy()
    for j in range(means.shape[1]):
        ok = np.isfinite(means[:, j])
        if ok.sum() < 2:
            continue
        inside = (centres >= centres[ok][0]) & (centres <= centres[ok][-1]) & ~ok
        out[inside, j] = np.interp(centres[inside], centres[ok], means[ok, j])
    return out


def _valid_truth(truth: pd.DataFrame) -> np.ndarray:
    if "stride_valid" in truth.columns:
        return truth["stride_valid"].to_numpy(dtype=bool)
    return np.ones(len(truth), bool)


def plot_fig5(
    truth: pd.DataFrame,
    pred: pd.DataFrame,
    path: str | Path,
    title: str = "",
    phase_bins: int = 50,
    fill_gaps: bool = True,
) -> Path:
    """Save the 2x2 Fig. 5 picture (measured and predicted ankle angle and velocity over
    phase x speed) to ``path``; a missing predicted output gets an "n/a" panel. With
    ``fill_gaps`` speeds between recorded ones are interpolated (:func:`fill_speed_gaps`)."""
    valid = _valid_truth(truth)
    phase = np.where(valid, truth["phase_pct"].to_numpy(float), np.nan)
    speed = np.where(valid, truth["speed_mps"].to_numpy(float), np.nan)
    fig = Figure(figsize=(11, 8), layout="constrained")
    axes = fig.subplots(2, 2)
    letters = iter("abcd")
    for row, (col, label) in enumerate(
        (("ankle_angle_deg", "ankle angle (deg)"), ("ankle_velocity_dps", "ankle velocity (deg/s)"))
    ):
        _, s_edges, measured = phase_speed_means(
            phase, speed, truth[col].to_numpy(float), phase_bins
        )
        p_edges = np.linspace(0.0, 100.0, phase_bins + 1)
        limits = np.nanpercentile(measured, [1, 99]) if np.isfinite(measured).any() else (0, 1)
        panels: list[tuple[str, np.ndarray | None]] = [("measured", measured)]
        if col in pred.columns:
            _, _, predicted = phase_speed_means(
                phase, speed, pred[col].to_numpy(float), phase_bins, s_edges
            )
            panels.append(("predicted", predicted))
        else:
            panels.append(("predicted", None))
        if fill_gaps:
            panels = [(k, None if g is None else fill_speed_gaps(s_edges, g)) for k, g in panels]
        for ax, (kind, grid) in zip(axes[row], panels, strict=True):
            ax.set_title(f"({next(letters)}) {kind} {label}")
            ax.set_xlabel("gait phase (%)")
            ax.set_ylabel("speed (m/s)")
            if grid is None:
                ax.text(0.5, 0.5, "n/a (not estimated)", ha="center", va="center",
                        transform=ax.transAxes)  # fmt: skip
                continue
            mesh = ax.pcolormesh(p_edges, s_edges, grid, vmin=limits[0], vmax=limits[1],
                                 cmap="viridis", shading="flat")  # fmt: skip
            fig.colorbar(mesh, ax=ax, label=label)
    if title:
        fig.suptitle(title)
    out = Path(path)
    fig.savefig(out, dpi=90)
    return out


def plot_error_histograms(
    truth: pd.DataFrame, pred: pd.DataFrame, path: str | Path, title: str = "", bins: int = 60
) -> Path:
    """Save histograms of the signed error of every predicted output (phase on the circle)."""
    outputs = [o for o in OUTPUTS if o in pred.columns]
    fig = Figure(figsize=(3.2 * max(len(outputs), 1), 3.2), layout="constrained")
    axes = np.atleast_1d(fig.subplots(1, max(len(outputs), 1)))
    valid = _valid_truth(truth)
    for ax, out in zip(axes, outputs, strict=False):
        err = output_error(out, truth[out].to_numpy(float), pred[out].to_numpy(float))
        err = err[valid & np.isfinite(err)]
        if err.size:
            ax.hist(err, bins=bins, color="#3a6ea5")
            rmse = float(np.sqrt(np.mean(err**2)))
            ax.set_title(f"{out}\nRMSE {rmse:.3g} {UNITS[out]}, n={err.size}", fontsize=9)
        else:
            ax.set_title(f"{out}: no samples", fontsize=9)
        ax.set_xlabel(f"predicted - true ({UNITS[out]})")
    if not outputs:
        axes[0].text(0.5, 0.5, "no outputs", ha="center", va="center")
    if title:
        fig.suptitle(title)
    out_path = Path(path)
    fig.savefig(out_path, dpi=90)
    return out_path

"""Dataset summaries (``anklegait data info``) and the phase plot (``anklegait data plot``)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from anklegait.data.dataset import TRIAL_KEY, Dataset
from anklegait.data.strides import mean_sd_by_speed, phase_curves, stride_ids


def summarize(ds: Dataset) -> dict[str, Any]:
    """Counts a user checks first: subjects, trials, speeds, samples, strides, walk/run share."""
    frame = ds.frame
    trials = frame[list(TRIAL_KEY)].drop_duplicates()
    strides = stride_ids(frame)
    task = frame["task"].astype(str)
    speeds = frame.groupby(list(TRIAL_KEY), observed=True)["speed_mps"].mean()
    sources = sorted(frame["source"].astype(str).unique()) if "source" in frame else []
    return {
        "subjects": len(frame["subject"].unique()),
        "trials": len(trials),
        "recordings": len(frame[["subject", "trial"]].drop_duplicates()),
        "samples": len(frame),
        "valid_samples": int(frame["stride_valid"].sum()),
        "strides": int(strides.max() + 1) if strides.size and strides.max() >= 0 else 0,
        "speed_min_mps": float(frame["speed_mps"].min()),
        "speed_max_mps": float(frame["speed_mps"].max()),
        "trial_speeds_mps": sorted({round(float(v), 2) for v in speeds}),
        "walk_share": float((task == "walk").mean()),
        "run_share": float((task == "run").mean()),
        "duration_s": float(
            frame.groupby(list(TRIAL_KEY), observed=True)["time_s"].agg(np.ptp).sum()
        ),
        "sources": sources,
    }


def summary_rows(summary: dict[str, Any]) -> list[tuple[str, str]]:
    """``(quantity, value)`` rows for a printed or HTML table."""
    speeds = summary["trial_speeds_mps"]
    shown = ", ".join(f"{s:g}" for s in speeds[:20]) + (" …" if len(speeds) > 20 else "")
    return [
        ("subjects", str(summary["subjects"])),
        ("trials (recording × side)", str(summary["trials"])),
        ("samples (valid)", f"{summary['samples']} ({summary['valid_samples']})"),
        ("strides", str(summary["strides"])),
        ("speed range (m/s)", f"{summary['speed_min_mps']:.2f}–{summary['speed_max_mps']:.2f}"),
        ("trial mean speeds (m/s)", shown),
        ("walk / run share", f"{summary['walk_share']:.0%} / {summary['run_share']:.0%}"),
        ("recorded time (s)", f"{summary['duration_s']:.1f}"),
        ("sources", ", ".join(summary["sources"]) or "-"),
    ]


PLOT_COLUMNS: tuple[tuple[str, str], ...] = (
    ("shank_angle_sagittal_deg", "shank sagittal angle (deg)"),
    ("shank_rate_sagittal_dps", "shank sagittal rate (deg/s)"),
    ("ankle_angle_deg", "ankle angle (deg, dorsiflexion +)"),
    ("ankle_velocity_dps", "ankle velocity (deg/s)"),
)


def plot_phase(ds: Dataset, out: str | Path, title: str = "") -> Path:
    """Shank and ankle signals against gait phase, one colour per speed (mean ± sd)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(11, 7.5), sharex=True, layout="constrained")
    cmap = matplotlib.colormaps["viridis"]
    vmin, vmax = float(ds.frame["speed_mps"].min()), float(ds.frame["speed_mps"].max())
    norm = matplotlib.colors.Normalize(vmin=vmin, vmax=max(vmax, vmin + 1e-6))
    for ax, (column, label) in zip(axes.ravel(), PLOT_COLUMNS, strict=True):
        curves = phase_curves(ds.frame, column)
        for speed, (mean, sd, n) in sorted(mean_sd_by_speed(curves).items()):
            colour = cmap(norm(speed))
            ax.plot(curves.phase_pct, mean, color=colour, lw=1.5, label=f"{speed:g} m/s ({n})")
            ax.fill_between(curves.phase_pct, mean - sd, mean + sd, color=colour, alpha=0.15)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("gait phase (%)")
    fig.colorbar(matplotlib.cm.ScalarMappable(norm=norm, cmap=cmap), ax=axes, label="speed (m/s)")
    fig.suptitle(title or "mean ± sd over strides, per speed (strides at constant speed)")
    path = Path(out)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path

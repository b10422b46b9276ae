"""The dataset sections of the report: summary table and phase plot of each dataset, and the
synthetic cohort against the real recordings. Also used by ``anklegait data info/plot``.

The numbers come from :mod:`anklegait.data.summary` and :mod:`anklegait.data.synth.validate`;
the demo's datasets from :mod:`anklegait.demo.data`.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from anklegait.data.dataset import Dataset
from anklegait.data.strides import mean_sd_by_speed, stride_curves
from anklegait.data.summary import summarize
from anklegait.data.synth.validate import (
    RMS_LIMIT_DEG,
    SPREAD_FACTOR,
    VALIDATED,
    BinStats,
    CohortValidation,
    passes,
)
from anklegait.report.html import Report

if TYPE_CHECKING:
    from anklegait.demo.data import CohortResult, RealRecordings

PHASE_CAPTION = (
    "{name}: shank and ankle signals against gait phase, mean ± sd over strides, one colour per "
    "speed. Look for smooth curves that shift steadily with speed; a jagged or flat band points "
    "to badly detected strides."
)
VALIDATION_CAPTION = (
    "Real (black) and synthetic (red) mean ± sd per speed bin. Look for red curves on top of "
    "the black ones and bands of similar width; the table below gives the numbers."
)


def add_dataset_section(report: Report, name: str, ds: Dataset, note: str) -> None:
    """Add a section with the summary table and the phase plot of ``ds``."""
    sec = report.section(f"Dataset: {name}")
    sec.text(note)
    sec.table(["quantity", "value"], summary_rows(summarize(ds)))
    png = f"data_{name.split()[0].lower()}_phase.png"
    plot_phase(ds, report.path(png), title=f"{name}: mean ± sd over strides per speed")
    sec.figure(png, PHASE_CAPTION.format(name=name))


def add_missing_dataset_warning(report: Report, name: str, message: str) -> None:
    """Add a section that only says why a dataset is absent."""
    report.section(f"Dataset: {name}").warning(message)


def add_synthetic_vs_real_section(report: Report, val: CohortValidation) -> None:
    """Add the "synthetic vs real" section: figure and table of RMS differences and spread
    ratios of a :func:`anklegait.data.synth.validate.validate_cohort` result."""
    sec = report.section("Synthetic cohort versus real recordings")
    sec.text(
        "Per speed bin, a speed-matched synthetic cohort (same template and seed as the "
        "synthetic dataset) against the imported recordings: group-mean curves (mean of "
        "subject means) with ± sd over strides, RMS of the mean difference, and the ratios "
        "synthetic/real of the between-subject and stride-to-stride spreads (RMS over phase "
        f"of the sds). Acceptance: RMS ≤ {RMS_LIMIT_DEG:g}°, ratios within "
        f"{1 / SPREAD_FACTOR:.2f}-{SPREAD_FACTOR:g} (not judged where the real spread cannot "
        "be measured: one subject, or one stride per subject)."
    )
    fig = "synth_vs_real.png"
    plot_validation(val.real, val.synth, report.path(fig))
    sec.figure(fig, VALIDATION_CAPTION)
    sec.table(VALIDATION_HEADER, validation_rows(val.rows))
    if val.not_compared:
        sec.warning(
            "Not compared (no synthetic strides of that task at those speeds, e.g. walking "
            f"above the template's walk-run transition): {', '.join(val.not_compared)}."
        )


VALIDATION_HEADER: tuple[str, ...] = (
    "bin",
    "signal",
    "real subj.",
    "real strides",
    "RMS mean (deg)",
    "between real/synth (deg)",
    "between ratio",
    "within real/synth (deg)",
    "within ratio",
    "pass",
)


def validation_rows(rows: list[dict[str, Any]]) -> list[list[Any]]:
    """Table rows of :data:`VALIDATION_HEADER` from the validation rows."""
    return [
        [
            r["bin"],
            r["column"].removesuffix("_deg"),
            r["real_subjects"],
            r["real_strides"],
            r["rms_mean_deg"],
            f"{r['between_real_deg']:.2f} / {r['between_synth_deg']:.2f}",
            r["between_ratio"],
            f"{r['within_real_deg']:.2f} / {r['within_synth_deg']:.2f}",
            r["within_ratio"],
            "yes" if passes(r) else "NO",
        ]
        for r in rows
    ]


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
    curves = stride_curves(ds.frame, [c for c, _ in PLOT_COLUMNS])
    phase_pct = 100.0 * curves.phase_frac
    for ax, (column, label) in zip(axes.ravel(), PLOT_COLUMNS, strict=True):
        for speed, (mean, sd, n) in sorted(mean_sd_by_speed(curves, column).items()):
            colour = cmap(norm(speed))
            ax.plot(phase_pct, mean, color=colour, lw=1.5, label=f"{speed:g} m/s ({n})")
            ax.fill_between(phase_pct, mean - sd, mean + sd, color=colour, alpha=0.15)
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


def plot_validation(
    real: dict[str, BinStats], synth: dict[str, BinStats], path: str | Path
) -> Path:
    """Real (black) and synthetic (red) mean ± sd of the validated columns per speed bin."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    labels = [b for b in real if b in synth]
    fig, axes = plt.subplots(
        len(labels), 2, figsize=(9, 1.9 * len(labels) + 0.6), sharex=True, squeeze=False
    )
    names = {"shank_angle_sagittal_deg": "shank sagittal (deg)", "ankle_angle_deg": "ankle (deg)"}
    for i, lab in enumerate(labels):
        for j, col in enumerate(VALIDATED):
            ax = axes[i, j]
            for st, colour, name in ((real[lab], "k", "real"), (synth[lab], "tab:red", "synth")):
                x = np.linspace(0.0, 100.0, st.mean[col].size, endpoint=False)
                ax.plot(x, st.mean[col], color=colour, lw=1.5, label=name)
                ax.fill_between(x, st.mean[col] - st.sd[col], st.mean[col] + st.sd[col],
                                color=colour, alpha=0.15, lw=0)  # fmt: skip
            ax.set_title(f"{lab} m/s ({real[lab].n_subjects} real subj.): {names[col]}",
                         fontsize=8)  # fmt: skip
            ax.tick_params(labelsize=7)
    axes[0, 0].legend(fontsize=7)
    for ax in axes[-1]:
        ax.set_xlabel("gait phase (%)", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return Path(path)


def add_synthetic_cohort_section(report: Report, cohort: CohortResult) -> None:
    """Add the section of the demo's synthetic cohort
    (:func:`anklegait.demo.data.run_synthetic_cohort`)."""
    add_dataset_section(
        report,
        "synthetic cohort",
        cohort.dataset,
        f"`anklegait data synth --seed {cohort.seed}`: {cohort.description}. "
        f"Written to {cohort.path}.",
    )


def add_real_recordings_section(
    report: Report, root: Path | None, real: RealRecordings | None
) -> None:
    """Add the section of the imported recordings
    (:func:`anklegait.demo.data.run_real_recordings`), or a warning when there are none."""
    if real is None:
        add_missing_dataset_warning(
            report,
            "real recordings",
            f"No real recordings found at {root}; the report uses the synthetic cohort only.",
        )
        return
    add_dataset_section(
        report,
        "real recordings",
        real.dataset,
        f"Imported from {real.root} with `anklegait data import-opensim` "
        "(OpenSim IK + GRF; HamnerDelp2013 running, SchreiberMoissenet2019 walking).",
    )
    if real.skipped:
        report.sections[-1].warning(
            "Skipped trials: " + "; ".join(f"{t}: {why}" for t, why in real.skipped)
        )

"""Report section of the streaming runtime: the post-filter's RMSE and delay table (of the
study :mod:`anklegait.demo.runtime` runs)."""

from __future__ import annotations

from typing import Any

from anklegait.report import Report

OUTPUT_LABELS: dict[str, str] = {
    "phase_pct": "phase (%)",
    "speed_mps": "speed (m/s)",
    "ankle_angle_deg": "angle (deg)",
    "ankle_velocity_dps": "velocity (deg/s)",
}


def _fmt(v: Any, digits: int = 3) -> Any:
    return "n/a" if v is None else round(float(v), digits) + 0.0  # + 0.0: no "-0"


def filter_rows(study: dict[str, Any]) -> list[list[Any]]:
    """One row per condition and output: RMSE without/with the filter, change, delay."""
    rows = []
    for r in study["rows"]:
        for col, label in OUTPUT_LABELS.items():
            raw, filt = r["rmse_unfiltered"].get(col), r["rmse_filtered"].get(col)
            change = None if not raw or filt is None else 100.0 * (filt - raw) / raw
            rows.append(
                [
                    r["condition"],
                    label,
                    _fmt(raw),
                    _fmt(filt),
                    "n/a" if change is None else f"{change:+.1f} %",
                    _fmt(r["delay_ms"].get(col), 1),
                    r["rejected_by_output"].get(col, 0),
                ]
            )
    return rows


def add_runtime_section(report: Report, study: dict[str, Any]) -> None:
    """Add the runtime section for a :func:`anklegait.demo.runtime.runtime_study` result."""
    sec = report.section("Streaming runtime and post-filter")
    f = study["filter"]
    sec.text(
        f"A quick {study['network']['arch']} network ({study['network'].get('epochs')} epochs, "
        f"{study['network']['macs']} MACs per sample) trained without the held-out subjects "
        f"{', '.join(study['test_subjects'])} ({study['source']}, {study['n_test_samples']} "
        "samples), replayed sample by sample through the numpy streaming estimator, clean and "
        "with injected faults (anklegait.runtime.inject: noise 0.1 sd, spikes 1 %/sample of "
        "8 sd on one IMU packet, dropouts 0.5 %/sample of 1-10 samples, NaN samples 0.2 %), "
        "without and with the post-filter (Lipschitz bound at the "
        f"{f['quantile']:.3g} quantile of the training labels' |dy|/dt, one-sided z-test at "
        f"alpha {f['alpha']:g} per sample; measured false-rejection rate on the training data "
        f"{100 * (f['false_rejection_rate'] or 0):.2f} %). Both columns include the runtime's "
        "speed average (streaming.smoothing.SpeedAverage, the smoother evaluate scores), so the "
        "change is the filter's. Delay: lag of the filtered behind the unfiltered estimate at "
        "the cross-correlation peak."
    )
    header = [
        "condition",
        "output",
        "RMSE unfiltered",
        "RMSE filtered",
        "change",
        "delay (ms)",
        "rejected",
    ]
    sec.table(header, filter_rows(study), "post-filter on held-out subjects")
    steps = study["step_delay_ms"]
    sec.text(
        "Step response (50 % of a small step; speed: the speed average): "
        + ", ".join(f"{OUTPUT_LABELS[k]} {round(v) + 0:.0f} ms" for k, v in steps.items())
        + f". Streaming step time on this machine: median {study['median_step_us']:.0f} us, "
        f"max {study['max_step_us']:.0f} us (Python, shared CPU)."
    )

"""Demo report section: the control loop on the simulated devices, with one injected fault.

The session runs in :mod:`anklegait.demo.hardware`; this module tabulates its summary and the
fault's timeline, and plots the tick log.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from anklegait.report import Report

if TYPE_CHECKING:
    from anklegait.demo.hardware import HardwareResult


def add_hardware_section(report: Report, result: HardwareResult) -> None:
    """Add the section of a :func:`anklegait.demo.hardware.run_hardware` result."""
    from anklegait.hardware.log_plot import plot_log

    s, seed = result.summary, result.seed
    duration_s, fault = result.settings.duration_s, result.settings.fault
    model_dir = result.model_dir
    sec = report.section("Hardware: the 100 Hz loop on simulated devices")
    sec.text(
        f"`anklegait run --sim --speed 1.2 --duration {duration_s:g} --inject {fault} "
        f"--seed {seed}`: the simulated CMP10A streams a synthetic trial's WIT bytes and the "
        "simulated AK10-9 answers the CubeMars protocol from the prosthesis plant, each on a "
        "pseudo-terminal served by a child process; the loop reads them through pyserial and "
        f"the same parsers as on hardware. Estimator: {s.estimator}"
        + (
            f" of the demo's trained model ({model_dir}, `--model`)."
            if model_dir is not None
            else " (no trained model: the trial's labels are replayed, which measures the "
            "loop, not the estimator)."
        )
    )
    keys = (
        "ticks", "expected_ticks", "overruns", "parse_errors", "resyncs", "tracking_rmse_deg",
        "p99_step_ms", "max_command_deg", "final_state",
    )  # fmt: skip
    sec.table(["quantity", "value"], [[k, getattr(s, k)] for k in keys])
    sec.table(
        ["fault", "injected (s)", "detected (s)", "safe state (s)", "recovered (s)", "check"],
        [
            [f.kind, f.injected_s, f.detected_s, f.safe_state_s, f.recovered_s, f.reason]
            for f in s.faults
        ],
    )
    plot_log(result.log, report.path("hardware_run.png"), title="anklegait run --sim")
    sec.figure(
        "hardware_run.png",
        "Command vs encoder angle (and the trial's label), motor current, supervisor state and "
        "estimator health, loop step time and start lag; injected fault: " + fault + ". Look "
        "for the supervisor entering the safe state within 100 ms of the fault and the current "
        "going to its safe value, and for step times well under the 10 ms period.",
    )
    sec.text(
        "Timing is that of the machine the demo ran on (shared CPUs inflate p99 and overruns); "
        "docs/hardware.md gives the benchmark and its load."
    )

"""Demo report section: the control loop on the simulated devices, with one injected fault.

Runs ``anklegait run --sim --duration 20 --inject imu-silence@10`` (about 25 s of wall time),
tabulates the summary and the fault's timeline, and plots the tick log.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from anklegait.report import Report

DEMO_DURATION_S = 20.0
DEMO_FAULT = "imu-silence@10"


def hardware_section(
    report: Report,
    work: Path,
    seed: int = 0,
    duration_s: float = DEMO_DURATION_S,
    fault: str = DEMO_FAULT,
    model_dir: Path | None = None,
) -> dict[str, Any]:
    """Run the loop, add the section, return the summary. With ``model_dir`` (a trained
    model folder, e.g. the demo's), the streaming estimator runs it; else labels replay."""
    from anklegait.hardware.log import read_log
    from anklegait.hardware.log_plot import plot_log
    from anklegait.hardware.loop import LoopConfig
    from anklegait.hardware.session import SessionConfig, run_session
    from anklegait.hardware.simulated.faults import parse_fault

    work.mkdir(parents=True, exist_ok=True)
    cfg = SessionConfig(
        loop=LoopConfig(duration_s=duration_s),
        faults=[parse_fault(fault)],
        log_path=work / "run.aglog",
        seed=seed,
    )
    estimator = None
    if model_dir is not None and (model_dir / "model.json").is_file():
        from anklegait.runtime.spec import load_runtime_model
        from anklegait.runtime.stream import StreamingEstimator

        estimator = StreamingEstimator(load_runtime_model(model_dir))
    s = run_session(cfg, estimator)
    sec = report.section("Hardware: the 100 Hz loop on simulated devices")
    sec.text(
        f"`anklegait run --sim --speed 1.2 --duration {duration_s:g} --inject {fault} "
        f"--seed {seed}`: the simulated CMP10A streams a synthetic trial's WIT bytes and the "
        "simulated AK10-9 answers the CubeMars protocol from the prosthesis plant, each on a "
        "pseudo-terminal served by a child process; the loop reads them through pyserial and "
        f"the same parsers as on hardware. Estimator: {s['estimator']}"
        + (
            f" of the demo's trained model ({model_dir}, `--model`)."
            if estimator is not None
            else " (no trained model: the trial's labels are replayed, which measures the "
            "loop, not the estimator)."
        )
    )
    keys = (
        "ticks", "expected_ticks", "overruns", "parse_errors", "resyncs", "tracking_rmse_deg",
        "p99_step_ms", "max_command_deg", "final_state",
    )  # fmt: skip
    sec.table(["quantity", "value"], [[k, s[k]] for k in keys])
    sec.table(
        ["fault", "injected (s)", "detected (s)", "safe state (s)", "recovered (s)", "check"],
        [
            [
                f["kind"],
                f["injected_s"],
                f["detected_s"],
                f["safe_state_s"],
                f["recovered_s"],
                f["reason"],
            ]
            for f in s["faults"]
        ],
    )
    plot_log(read_log(s["log"]), report.path("hardware_run.png"), title="anklegait run --sim")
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
    return s

"""``anklegait run`` (the control loop, simulated or on hardware) and ``anklegait log``."""

from __future__ import annotations

import sys
from collections.abc import Callable
from contextlib import ExitStack
from pathlib import Path
from typing import TYPE_CHECKING, Any

import typer
from rich.console import Console
from rich.table import Table

from anklegait.cli._common import (
    MODEL_HELP,
    fail,
    model_path,
    require_stage2_table,
    stage2_option,
    write_json,
)
from anklegait.errors import AnkleGaitError

if TYPE_CHECKING:
    from anklegait.hardware.loop import TickView
    from anklegait.hardware.session import SessionSummary

console = Console(stderr=True)
log_app = typer.Typer(help="Tick logs of 'anklegait run': convert and plot.", no_args_is_help=True)


def _load_estimator(model: Path, rate_hz: float, stale_s: float, stage2: str = "network") -> Any:
    from anklegait.runtime.spec import load_runtime_model
    from anklegait.runtime.stream import StreamingEstimator

    rm = load_runtime_model(model)
    require_stage2_table(rm, stage2, model)
    return StreamingEstimator(rm, rate_hz=rate_hz, stale_after_s=stale_s, stage2=stage2)


def _recorded(folder: Path) -> Any:
    from anklegait.data.dataset import read_dataset
    from anklegait.hardware.simulated.trial import first_trial

    return first_trial(read_dataset(folder))


def _summary_table(s: SessionSummary) -> Table:
    t = Table(title="anklegait run summary")
    t.add_column("quantity")
    t.add_column("value", justify="right")
    for key in (
        "ticks", "expected_ticks", "overruns", "parse_errors", "resyncs", "imu_samples",
        "motor_replies", "link_reopens", "tracking_rmse_deg", "p99_step_ms",
        "max_command_deg", "final_state", "stopped_by", "log",
    ):  # fmt: skip
        t.add_row(key, str(getattr(s, key)))
    for k, v in s.timing_ms.items():
        t.add_row(f"timing {k}", str(v))
    for f in s.faults:
        t.add_row(
            f"fault {f.kind}",
            f"injected {f.injected_s} s, detected {f.detected_s}, "
            f"safe {f.safe_state_s}, recovered {f.recovered_s}",
        )
    return t


def run(
    sim: bool = typer.Option(False, "--sim", help="Simulated IMU and motor on pseudo-terminals."),
    imu: str = typer.Option(None, "--imu", help="IMU serial port (e.g. /dev/ttyUSB0)."),
    motor: str = typer.Option(None, "--motor", help="Motor serial port (e.g. /dev/ttyUSB1)."),
    baud: int = typer.Option(921600, "--baud", help="Baud rate of both ports."),
    framing: str = typer.Option("v3", "--framing", help="CubeMars framing: v3 (AA..BB) or old."),
    speed: float = typer.Option(1.2, "--speed", help="Walking speed of the simulated trial (m/s)."),
    trial: Path = typer.Option(
        None,
        "--trial",
        help="Dataset folder whose first trial the "
        "simulated IMU streams (default: a synthetic trial at --speed).",
    ),
    duration: float = typer.Option(30.0, "--duration", help="Run time (s)."),
    rate: float = typer.Option(100.0, "--rate", help="Loop rate (Hz)."),
    seed: int = typer.Option(0, "--seed", help="Seed of the synthetic trial and the faults."),
    model: Path = typer.Option(
        None,
        "--model",
        callback=model_path,
        help="Trained model folder for the estimator "
        "(default with --sim: replay the trial's labels); " + MODEL_HELP,
    ),
    dry_run: bool = typer.Option(False, "--dry-run", help="Read sensors, compute, never command."),
    controller: str = typer.Option(
        "pid",
        "--controller",
        help="pid: send the estimated angle (the driver's PID tracks it); pid-ff: send it "
        "previewed by the estimator's latency + one tick along the load model; impedance: "
        "the phase region's stiffness, damping, equilibrium and feed-forward each tick, "
        "closed by the driver's MIT mode (V3 framing; the gains are fitted at start, a few "
        "seconds). cascade needs the spring's deflection in a 1 kHz loop (simulate only).",
    ),
    body_mass: float = typer.Option(
        75.0,
        "--body-mass",
        help="Wearer's body mass (kg): the simulated load and the "
        "impedance controller's feed-forward and fit.",
    ),
    inject: list[str] = typer.Option(
        [],
        "--inject",
        help="FAULT@SECONDS[:DURATION] (imu-silence, imu-nan, imu-garbage, "
        "link-loss, motor-fault, over-temperature, over-current, motor-link-loss); repeatable.",
    ),
    safe_mode: str = typer.Option("hold", "--safe-mode", help="hold or zero-current."),
    imu_stale_ms: float = typer.Option(50.0, "--imu-stale-ms", help="IMU silence → safe (ms)."),
    max_angle: float = typer.Option(50.0, "--max-angle", help="Command clamp (deg)."),
    max_rate: float = typer.Option(600.0, "--max-rate", help="Command rate limit (deg/s)."),
    log: Path = typer.Option(None, "--log", help="Tick log path (default: a temp folder)."),
    json_out: Path = typer.Option(None, "--json", help="Write the summary as JSON."),
    no_dashboard: bool = typer.Option(False, "--no-dashboard", help="No terminal dashboard."),
    view: bool = typer.Option(
        False,
        "--view",
        help="Serve a live web page of the run (angle vs reference, phase, speed, torque, "
        "current, temperature, faults) at http://HOST:PORT/ (the 'view' extra).",
    ),
    port: int = typer.Option(8765, "--port", help="Port of the --view page (0: any free)."),
    view_host: str = typer.Option(
        "127.0.0.1",
        "--view-host",
        help="Address the --view page listens on (0.0.0.0: reachable from a laptop on the "
        "leg computer's network).",
    ),
    rt_priority: int = typer.Option(
        None,
        "--rt-priority",
        help="Run the loop under Linux SCHED_FIFO at this priority (1-99; needs CAP_SYS_NICE).",
    ),
    stage2: str = stage2_option(),
) -> None:
    """Run the 100 Hz loop: IMU → estimator → desired angle → motor, with the safety layer."""
    from anklegait.hardware.loop import LoopConfig
    from anklegait.hardware.protocols.cubemars import Framing
    from anklegait.hardware.safety import SafetyConfig
    from anklegait.hardware.session import SessionConfig, run_session
    from anklegait.hardware.simulated.faults import parse_fault

    try:
        if framing not in ("v3", "old"):
            raise AnkleGaitError(f"--framing: '{framing}' is not v3 or old")
        if controller == "impedance" and framing != "v3":
            raise AnkleGaitError("--controller impedance: MIT mode over UART needs --framing v3")
        faults = [parse_fault(s) for s in inject]
        if faults and not sim:
            raise AnkleGaitError("--inject: faults can only be injected into simulated devices")
        safety = SafetyConfig(
            max_angle_deg=max_angle, max_rate_dps=max_rate, imu_stale_s=imu_stale_ms / 1e3,
            safe_mode=safe_mode,
        )  # fmt: skip
        loop_cfg = LoopConfig(rate_hz=rate, duration_s=duration, dry_run=dry_run, safety=safety,
                              controller=controller, body_mass_kg=body_mass)  # fmt: skip
        cfg = SessionConfig(
            sim=sim, imu_port=imu, motor_port=motor, baud=baud,
            framing=Framing.V3 if framing == "v3" else Framing.OLD, speed_mps=speed, seed=seed,
            loop=loop_cfg, faults=faults, log_path=log, trial=_recorded(trial) if trial else None,
            rt_priority=rt_priority, body_mass_kg=body_mass,
        )  # fmt: skip
        if stage2 != "network" and not model:
            raise AnkleGaitError("--stage2 normative: needs --model (the network's estimator)")
        est = _load_estimator(model, rate, safety.imu_stale_s, stage2) if model else None
        from anklegait.hardware.protocols.cubemars import TEMPERATURE_SOURCE

        # the over-temperature protection is only as right as this reading (issue 25)
        typer.echo(f"motor temperature: {TEMPERATURE_SOURCE}")
        with ExitStack() as stack:
            ticks: list[Callable[[TickView], None]] = []
            if view:
                from anklegait.integrations.liveview import LiveView

                live = stack.enter_context(LiveView(host=view_host, port=port))
                typer.echo(f"live view: {live.url}")
                ticks.append(live.on_tick)
            if not no_dashboard and sys.stdout.isatty():
                from anklegait.hardware.dashboard import Dashboard

                ticks.append(stack.enter_context(Dashboard(Console())).on_tick)
            summary = run_session(cfg, est, on_tick=_fan_out(ticks))
    except (AnkleGaitError, ValueError) as exc:
        fail(exc)
    console.print(_summary_table(summary))
    if json_out is not None:
        write_json(json_out, summary.to_json())


@log_app.command("to-parquet")
def to_parquet(
    log: Path = typer.Argument(..., help="Tick log written by 'anklegait run'."),
    out: Path = typer.Argument(..., help="Parquet file to write."),
) -> None:
    """Convert a tick log (also a torn one, after a crash) to Parquet."""
    from anklegait.hardware.log import log_to_parquet

    try:
        c = log_to_parquet(log, out)
    except AnkleGaitError as exc:
        fail(exc)
    typer.echo(f"{len(c.frame)} ticks in {c.chunks} chunks -> {out}")
    for note in c.notes:
        typer.echo(f"note: {note}")


@log_app.command("to-mcap")
def to_mcap(
    log: Path = typer.Argument(..., help="Tick log written by 'anklegait run'."),
    out: Path = typer.Argument(..., help="MCAP file to write (opens in Foxglove, PlotJuggler)."),
) -> None:
    """Convert a tick log (also a torn one, after a crash) to MCAP: JSON channels /imu,
    /estimate, /reference, /motor, /loop, /safety and /meta, stamped with the log's clock."""
    from anklegait.hardware.log_mcap import log_to_mcap

    try:
        s = log_to_mcap(log, out)
    except AnkleGaitError as exc:
        fail(exc)
    typer.echo(f"{s.ticks} ticks from {s.chunks} log chunks -> {out}")
    typer.echo("messages: " + ", ".join(f"{t} {n}" for t, n in s.messages.items()))
    for note in s.notes:
        typer.echo(f"note: {note}")


@log_app.command("plot")
def plot(
    log: Path = typer.Argument(..., help="Tick log written by 'anklegait run'."),
    out: Path = typer.Argument(..., help="PNG file to write."),
) -> None:
    """Plot command vs measured angle, current, state/health and loop timing."""
    from anklegait.hardware.log import read_log
    from anklegait.hardware.log_plot import plot_log

    try:
        c = read_log(log)
    except AnkleGaitError as exc:
        fail(exc)
    plot_log(c, out, title=str(log))
    typer.echo(f"{len(c.frame)} ticks -> {out}")


def _fan_out(calls: list[Callable[[TickView], None]]) -> Callable[[TickView], None] | None:
    """One ``on_tick`` calling each of ``calls`` (None when there are none)."""
    if not calls:
        return None
    if len(calls) == 1:
        return calls[0]

    def both(v: TickView) -> None:
        for c in calls:
            c(v)

    return both


def register(app: typer.Typer) -> None:
    """Add ``run`` and ``log`` to the root app."""
    app.command("run")(run)
    app.add_typer(log_app, name="log")

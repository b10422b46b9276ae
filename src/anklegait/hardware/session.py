"""A complete run: devices (simulated on ptys, or real ports), estimator, loop, log, summary.

:func:`run_session` is what ``anklegait run`` calls. With ``sim=True`` it starts a simulated
IMU (a synthetic trial's WIT bytes) and a simulated motor (the CubeMars protocol answered
from the plant) on pseudo-terminals; the host opens them with the same serial transport as
real ports. The summary dict is the ``--json`` contract.
"""

from __future__ import annotations

import math
import signal
import tempfile
import time
from collections.abc import Callable, Iterator
from contextlib import ExitStack, contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from anklegait.control.estimator import GaitEstimator, LabelReplayEstimator
from anklegait.errors import AnkleGaitError
from anklegait.hardware.devices.imu import WitImu
from anklegait.hardware.devices.motor import CubeMarsActuator
from anklegait.hardware.log import TickLog
from anklegait.hardware.loop import LOG_COLUMNS, ControlLoop, LoopConfig, TickView
from anklegait.hardware.protocols.cubemars import Framing
from anklegait.hardware.realtime import set_realtime
from anklegait.hardware.safety import FaultEvent
from anklegait.hardware.simulated.faults import Fault
from anklegait.hardware.simulated.process import SimProcess
from anklegait.hardware.simulated.trial import ImuTrial, synthetic_trial
from anklegait.hardware.transport import SerialTransport

#: An injected fault is matched to the first event detected within this time of its onset.
MATCH_WINDOW_S = 1.0


@dataclass
class SessionConfig:
    """What ``anklegait run`` was asked for."""

    sim: bool = True
    imu_port: str | None = None
    motor_port: str | None = None
    baud: int = 921600
    framing: Framing = Framing.V3
    speed_mps: float = 1.2
    seed: int = 0
    loop: LoopConfig = field(default_factory=LoopConfig)
    faults: list[Fault] = field(default_factory=list)
    log_path: Path | None = None
    trial: ImuTrial | None = None
    actuator: str = "rigid"
    body_mass_kg: float = 75.0
    load: bool = True
    rt_priority: int | None = None


def _physics(cfg: SessionConfig, trial: ImuTrial) -> tuple[Any, Any, float, Any, dict[str, Any]]:
    """Plant (``anklegait.sim``), tuned driver PID (``anklegait.control``), current limit (A),
    load array (Nm per trial sample) and what was used."""
    from anklegait.hardware.simulated.prosthesis import prosthesis_sim

    ps = prosthesis_sim(trial, cfg.actuator, cfg.body_mass_kg, cfg.load)
    return ps.plant, ps.pid, ps.current_limit_a, ps.load_nm, ps.used


@contextmanager
def _sim_devices(
    cfg: SessionConfig, trial: ImuTrial, clock: Callable[[], float]
) -> Iterator[tuple[str, str, SimProcess, dict[str, Any]]]:
    """Build the simulated IMU and motor and serve them from a child process."""
    from anklegait.hardware.simulated.imu import SimulatedImu
    from anklegait.hardware.simulated.motor import SimulatedMotor

    directory = Path(tempfile.mkdtemp(prefix="anklegait-sim-"))
    plant, pid, limit_a, load_nm, used = _physics(cfg, trial)
    simu = SimulatedImu(trial, clock, cfg.faults, cfg.seed, directory)
    load = None
    if load_nm is not None:
        n, rate = load_nm.size, trial.rate_hz

        def load(t: float) -> float:  # the wearer loads the ankle once the loop runs
            start = simu.t0_s
            if start is None or simm.epoch is None:
                return 0.0
            return float(load_nm[int((t - start) * rate) % n])

    simm = SimulatedMotor(plant, pid, clock, cfg.faults, load, limit_a, directory=directory)
    with SimProcess([simu, simm], cfg.rt_priority) as sp:
        yield sp.paths[0], sp.paths[1], sp, used


def _align(t0: float, estimator: Any, sp: SimProcess | None) -> float:
    """At loop start: fault onsets count from ``t0``; return the loop time (s) at which the
    simulated IMU sent the trial's sample 0 (a replay estimator reads labels from there)."""
    if sp is None:
        return 0.0
    sp.set_epoch(t0)
    end = time.monotonic() + 1.0
    while sp.imu_t0_s is None and time.monotonic() < end:
        time.sleep(0.001)
    start = sp.imu_t0_s
    offset = (start if start is not None else t0) - t0
    if isinstance(estimator, LabelReplayEstimator):
        estimator.t0_s = offset
    return offset


def match_faults(faults: list[Fault], events: list[FaultEvent], t0: float) -> list[dict[str, Any]]:
    """Pair each injected fault with the first event detected in its window (times in s)."""
    out = []
    used: set[int] = set()
    for f in sorted(faults, key=lambda f: f.start_s):
        row: dict[str, Any] = {
            "kind": f.kind,
            "injected_s": round(f.start_s, 4),
            "duration_s": f.duration_s,
            "detected_s": None,
            "safe_state_s": None,
            "recovered_s": None,
            "reason": None,
        }
        for i, e in enumerate(events):
            if i in used or e.reason in ("shutdown", "startup"):
                continue
            if f.start_s - 0.02 <= e.detected_s <= f.start_s + MATCH_WINDOW_S:
                used.add(i)
                row.update(
                    detected_s=round(e.detected_s, 4),
                    safe_state_s=None if e.safe_state_s is None else round(e.safe_state_s, 4),
                    recovered_s=None if e.recovered_s is None else round(e.recovered_s, 4),
                    reason=e.reason,
                )
                break
        out.append(row)
    return out


def _signals(loop: ControlLoop) -> Callable[[], None]:
    """Install SIGINT/SIGTERM handlers that stop the loop; return a restorer."""
    old: dict[int, Any] = {}

    def handler(signum: int, frame: object) -> None:
        loop.request_stop(signal.Signals(signum).name)

    try:
        for s in (signal.SIGINT, signal.SIGTERM):
            old[s] = signal.signal(s, handler)
    except ValueError:  # not the main thread (tests): no handlers
        pass

    def restore() -> None:
        for s, h in old.items():
            signal.signal(s, h)

    return restore


def run_session(
    cfg: SessionConfig,
    estimator: GaitEstimator | None = None,
    on_tick: Callable[[TickView], None] | None = None,
    on_loop: Callable[[ControlLoop], None] | None = None,
    keep_sims: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """Run the loop; return the summary (also the ``--json`` content). ``keep_sims``, if
    given, receives the simulated devices and the loop's start time (for tests)."""
    clock = time.monotonic
    log_path = cfg.log_path or Path(tempfile.mkdtemp(prefix="anklegait-run-")) / "run.aglog"
    # real-time first: the log's writer thread and the devices' process inherit the policy
    # (a normal-priority thread preempted while holding the interpreter lock stalls the loop)
    unrt = set_realtime(cfg.rt_priority) if cfg.rt_priority is not None else None
    with ExitStack() as stack:
        if unrt is not None:
            stack.callback(unrt)
        sp: SimProcess | None = None
        trial = None
        physics: dict[str, Any] = {"plant": "hardware"}
        if cfg.sim:
            dur = cfg.loop.duration_s or 60.0
            trial = cfg.trial or synthetic_trial(cfg.speed_mps, dur + 1.0, cfg.seed)
            imu_port, motor_port, sp, physics = stack.enter_context(_sim_devices(cfg, trial, clock))
        else:
            if not cfg.imu_port or not cfg.motor_port:
                raise AnkleGaitError("--imu/--motor: both ports are needed without --sim")
            if estimator is None:
                raise AnkleGaitError("--model: a trained model is needed on hardware")
            imu_port, motor_port = cfg.imu_port, cfg.motor_port
        imu = WitImu(SerialTransport(imu_port, cfg.baud), rate_hz=cfg.loop.rate_hz, clock=clock)
        motor = CubeMarsActuator(
            SerialTransport(motor_port, cfg.baud), framing=cfg.framing, offline=cfg.loop.dry_run
        )
        stack.enter_context(imu)
        stack.enter_context(motor)
        if estimator is None:
            assert trial is not None
            estimator = LabelReplayEstimator(
                trial.labels(),
                rate_hz=trial.rate_hz,
                delay_s=0.0,
                angle_noise_deg=0.0,
                velocity_noise_dps=0.0,
                wrap=True,
                stale_after_s=cfg.loop.safety.imu_stale_s,
            )
        meta = {
            "sim": cfg.sim,
            "speed_mps": cfg.speed_mps,
            "seed": cfg.seed,
            "rate_hz": cfg.loop.rate_hz,
            "physics": physics,
            "estimator": type(estimator).__name__,
            "faults": [f.__dict__ for f in cfg.faults],
        }
        log = stack.enter_context(TickLog(log_path, list(LOG_COLUMNS), meta))
        truth = None
        if trial is not None:
            tr = trial

            def truth(t: float) -> float:  # the label of the sample the sim IMU sends now
                return float(tr.ankle_angle_deg[tr.index_at(t - offset[0])])

        loop = ControlLoop(imu, motor, estimator, cfg.loop, log, clock, truth, on_tick)
        offset = [0.0]
        loop.on_start = lambda t0: offset.__setitem__(0, _align(t0, estimator, sp))
        restore = _signals(loop)
        if on_loop is not None:
            on_loop(loop)
        try:
            loop.run()
        finally:
            restore()
        meta["realtime"] = unrt is not None
        summary = _summary(cfg, loop, imu, motor, log_path, meta)
        log.write_summary(summary)
    if keep_sims is not None and sp is not None:  # the child has stopped: reports are in
        keep_sims.update(sim_imu=sp.report("imu"), sim_motor=sp.report("motor"), t0=loop.t0)
    if sp is not None:
        errors = [r.error for r in sp.reports if r.error]
        summary["sim_errors"] = errors
    return summary


def _summary(
    cfg: SessionConfig,
    loop: ControlLoop,
    imu: WitImu,
    motor: CubeMarsActuator,
    log_path: Path,
    meta: dict[str, Any],
) -> dict[str, Any]:
    st = loop.stats
    dur = loop.config.duration_s
    ps = imu.stats
    timing = st.timing()
    out: dict[str, Any] = {
        "ticks": st.ticks,
        "expected_ticks": round(dur * loop.config.rate_hz) if dur else st.ticks,
        "overruns": st.overruns,
        "missed_slots": st.missed_slots,
        "parse_errors": ps.checksum_errors + motor.stats.checksum_errors,
        "resyncs": ps.resyncs + motor.stats.resyncs,
        "dropped_bytes": ps.dropped_bytes + motor.stats.dropped_bytes,
        "imu_samples": imu.samples_received,
        "motor_replies": motor.values_received,
        "link_reopens": imu.reopens + motor.reopens,
        "tracking_rmse_deg": _r(st.tracking_rmse_deg()),
        "p99_step_ms": _r(timing.get("p99_step_ms", math.nan)),
        "timing_ms": {k: _r(v) for k, v in timing.items()},
        "max_command_deg": _r(st.max_command_deg),
        "faults": match_faults(cfg.faults, loop.supervisor.events, loop.t0),
        "events": [e.__dict__ for e in loop.supervisor.events],
        "final_state": loop.supervisor.state.name.lower(),
        "stopped_by": loop.stop_reason,
        "dry_run": loop.config.dry_run,
        "log": str(log_path),
        "physics": meta["physics"],
        "estimator": meta["estimator"],
        "realtime": meta.get("realtime", False),
    }
    return out


def _r(x: float) -> float | None:
    return None if not math.isfinite(x) else round(float(x), 4)

"""The simulated leg: the SDK's CAN manager on python-can's virtual bus, a simulated
servo-mode AK10-9 on the same bus driven by our plant, a trial played by an SDK IMU (or, with
``imu="wit"``, by our simulated CMP10A on a pseudo-terminal read by our WIT driver), and a
label-replay (or trained streaming) estimator.

The motor's plant is :func:`anklegait.hardware.simulated.prosthesis.prosthesis_sim` (the
rigid drive train, the driver's tuned position PID, the wearer's stance moment along the
trial); the IMU is :class:`~.trial_imu.TrialImu`. Everything but the wire is what a lab runs:
the SDK's ``TMotorServoActuator``, its ``CANManagerServo`` packing and parsing, its
``SoftRealtimeLoop``.
"""

from __future__ import annotations

import itertools
import os
import time
from collections.abc import Iterator
from contextlib import ExitStack, contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from anklegait.control.estimator import GaitEstimator, LabelReplayEstimator
from anklegait.errors import AnkleGaitError
from anklegait.hardware.devices.imu import WitImu
from anklegait.hardware.simulated.imu import SimulatedImu
from anklegait.hardware.simulated.prosthesis import prosthesis_sim
from anklegait.hardware.simulated.servo_can_motor import SimulatedServoMotor
from anklegait.hardware.simulated.trial import ImuTrial, synthetic_trial
from anklegait.hardware.transport import SerialTransport
from anklegait.integrations.opensourceleg._sdk import (
    EXTRA,
    install_can_manager,
    release_can_manager,
    sdk,
)
from anklegait.integrations.opensourceleg.adapter import (
    OslAnkleConfig,
    OslAnkleController,
    ak10_9,
)
from anklegait.integrations.opensourceleg.imu import SdkImuSource, WitImuSource

_channels = itertools.count()


@dataclass
class SimulatedLeg:
    """The parts of a simulated run (see the module docstring)."""

    trial: ImuTrial
    controller: OslAnkleController
    motor: SimulatedServoMotor | None
    imu: Any
    plant: Any


def estimator_for(trial: ImuTrial, model: Path | None, seed: int) -> GaitEstimator:
    """A trained streaming estimator from ``model``, else the label-replay stand-in."""
    if model is not None:
        from anklegait.control.estimator import load_streaming_estimator

        return load_streaming_estimator(model, rate_hz=trial.rate_hz)
    return LabelReplayEstimator(trial.labels(), rate_hz=trial.rate_hz, seed=seed, wrap=True)


@contextmanager
def simulated_leg(
    duration_s: float,
    *,
    config: OslAnkleConfig | None = None,
    seed: int = 0,
    speed_mps: float = 1.2,
    offline: bool = False,
    motor_id: int = 1,
    model: Path | None = None,
    load: bool = True,
    imu: str = "sdk",
) -> Iterator[SimulatedLeg]:
    """Build, start and finally tear down a simulated leg (motor thread, buses, SDK state).
    ``imu``: "sdk" (the SDK's ``IMUBase`` playing the trial) or "wit" (our CMP10A driver on
    the simulated IMU's pseudo-terminal: real WIT framing)."""
    if imu not in ("sdk", "wit"):
        raise AnkleGaitError(f"imu: '{imu}' is not sdk or wit")
    can = sdk("can")
    cfg = config or OslAnkleConfig(duration_s=duration_s)
    trial = synthetic_trial(speed_mps, duration_s + 1.0, seed=seed)
    ps = prosthesis_sim(trial, load=load)
    t0: list[float] = []
    stack = ExitStack()

    def load_nm(t_s: float) -> float:
        return float(ps.load_nm[trial.index_at(t_s - t0[0])]) if t0 else 0.0

    channel = f"anklegait-osl-{os.getpid()}-{next(_channels)}"
    buses: list[Any] = []
    motor = None
    if not offline:
        buses = [can.Bus(interface="virtual", channel=channel) for _ in range(2)]
        install_can_manager(buses[0])
        motor = SimulatedServoMotor(
            buses[1], ps.plant, ps.pid, motor_id=motor_id, load_torque_nm=load_nm,
            current_limit_a=ps.current_limit_a,
        )  # fmt: skip
        motor.start()
    try:
        source, device, restart = _imu_source(imu, trial, stack)
        actuator = ak10_9(motor_id, offline=offline, config=cfg)
        ctl = OslAnkleController(
            actuator,
            source,
            estimator_for(trial, model, seed),
            cfg,
            truth_deg=lambda t: float(trial.ankle_angle_deg[trial.index_at(t)]),
        )

        def on_start(start_s: float) -> None:
            t0.append(start_s)
            restart(start_s)

        ctl.on_start = on_start
        with ctl:
            yield SimulatedLeg(trial, ctl, motor, device, ps.plant)
    finally:
        stack.close()
        if motor is not None:
            motor.stop()
        if not offline:
            release_can_manager()
        for b in buses:
            b.shutdown()


def _imu_source(kind: str, trial: ImuTrial, stack: ExitStack) -> tuple[Any, Any, Any]:
    """(the adapter's IMU source, the device behind it, ``restart(t0_s)``: play the trial from
    sample 0 at the loop's start). Both stream from now on; ``stack`` stops them."""
    if kind == "sdk":
        from anklegait.integrations.opensourceleg.trial_imu import TrialImu

        sdk_imu = TrialImu(trial, clock=time.monotonic)
        sdk_imu.start()
        stack.callback(sdk_imu.stop)
        return SdkImuSource(sdk_imu), sdk_imu, lambda t: setattr(sdk_imu, "t0_s", t)
    sim = SimulatedImu(trial, time.monotonic)
    stack.enter_context(sim)
    driver = stack.enter_context(
        WitImu(SerialTransport(sim.path), rate_hz=trial.rate_hz, clock=time.monotonic)
    )
    source = WitImuSource(driver)

    def restart(t0_s: float) -> None:
        sim.restart(t0_s)
        source.t0_s = t0_s

    return source, driver, restart


__all__ = ["EXTRA", "SimulatedLeg", "estimator_for", "simulated_leg"]

"""Run anklegait's ankle controller inside the Open-Source Leg SDK (``opensourceleg`` 3.5.0).

Copy this into a lab with an OSL-style ankle (AK10-9 in CubeMars servo mode on ``can0``,
through the 83:18 belt; an SDK IMU with orientation). Without hardware:

    python examples/opensourceleg_ankle.py --sim --duration 5

runs the same loop against a simulated AK10-9 on python-can's virtual bus (our plant behind
the SDK's own CAN manager) and a synthetic trial, and prints what the loop did. ``--offline``
uses the SDK's offline mode instead (no CAN: the motor commands go to the SDK's stubs).
Needs ``pip install 'anklegait[opensourceleg]'``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from anklegait.integrations.opensourceleg._sdk import configure_logger
from anklegait.integrations.opensourceleg.adapter import OslAnkleConfig


def _args() -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--sim", action="store_true", help="simulated AK10-9 on a virtual CAN bus")
    p.add_argument("--offline", action="store_true", help="the SDK's offline mode (no CAN)")
    p.add_argument("--duration", type=float, default=5.0, help="seconds to run")
    p.add_argument("--rate", type=float, default=100.0, help="loop rate (Hz)")
    p.add_argument("--model", type=Path, default=None, help="runtime model (default: replay)")
    p.add_argument("--motor-id", type=int, default=1, help="the AK10-9's CAN id")
    p.add_argument("--seed", type=int, default=0, help="seed of the synthetic trial")
    p.add_argument(
        "--imu",
        choices=("sdk", "wit"),
        default="sdk",
        help="with --sim/--offline: an SDK IMU playing the trial, or our CMP10A (WIT) driver "
        "on a simulated IMU's pseudo-terminal",
    )
    p.add_argument("--logs", type=Path, default=Path("osl_logs"), help="SDK log folder")
    return p.parse_args()


def _hardware(args: argparse.Namespace, cfg: OslAnkleConfig) -> None:
    """The real leg: edit the IMU line for your sensor (it needs roll/pitch/yaw)."""
    from opensourceleg.sensors.imu import LordMicrostrainIMU

    from anklegait.integrations.opensourceleg.adapter import OslAnkleController, ak10_9
    from anklegait.integrations.opensourceleg.imu import SdkImuSource

    if args.model is None:
        raise SystemExit("error: --model: a trained runtime model is needed on hardware")
    from anklegait.control.estimator import load_streaming_estimator

    imu = LordMicrostrainIMU(tag="shank_imu")
    estimator = load_streaming_estimator(args.model)
    actuator = ak10_9(args.motor_id, config=cfg)
    with imu, OslAnkleController(actuator, SdkImuSource(imu), estimator, cfg) as ctl:
        _print(ctl.run().summary())


def _print(summary: dict[str, str]) -> None:
    for key, value in summary.items():
        print(f"{key:<40}  {value}")


def main() -> None:
    args = _args()
    configure_logger(args.logs, "opensourceleg_ankle")
    cfg = OslAnkleConfig(rate_hz=args.rate, duration_s=args.duration)
    if not (args.sim or args.offline):
        _hardware(args, cfg)
        return
    from anklegait.integrations.opensourceleg.sim import simulated_leg

    with simulated_leg(
        args.duration, config=cfg, seed=args.seed, offline=args.offline,
        motor_id=args.motor_id, model=args.model, imu=args.imu,
    ) as leg:  # fmt: skip
        result = leg.controller.run()
    _print(result.summary())


if __name__ == "__main__":
    main()

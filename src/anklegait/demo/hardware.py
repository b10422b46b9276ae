"""The demo's hardware stage: the control loop on the simulated devices with one injected fault
(``anklegait run --sim --duration 20 --inject imu-silence@10``, about 25 s of wall time),
through :func:`anklegait.hardware.session.run_session`.

Rendered by :func:`anklegait.report.sections.hardware.add_hardware_section`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from anklegait.demo._settings import DemoSettingsError

if TYPE_CHECKING:
    from anklegait.hardware.log import LogContents
    from anklegait.hardware.session import SessionSummary


@dataclass(frozen=True)
class HardwareSettings:
    """Seconds of loop and the fault to inject (``kind@seconds``, ``anklegait run --inject``)."""

    duration_s: float = 20.0
    fault: str = "imu-silence@10"

    def __post_init__(self) -> None:
        from anklegait.hardware.simulated.faults import FaultSpecError, parse_fault

        if self.duration_s <= 0:
            raise DemoSettingsError(f"duration_s must be > 0, got {self.duration_s}")
        try:
            parse_fault(self.fault)
        except FaultSpecError as exc:
            raise DemoSettingsError(f"fault: {exc}") from exc

    @classmethod
    def preset(cls, *, full: bool = False, tiny: bool = False) -> HardwareSettings:
        """20 s with an IMU silence at 10 s (quick and ``--full`` alike); tiny: 5 s, at 3 s."""
        return cls(duration_s=5.0, fault="imu-silence@3") if tiny else cls()


@dataclass(frozen=True)
class HardwareResult:
    """The session's summary, its tick log (read back) and what ran it: ``model_dir`` when the
    streaming estimator of a trained model did, else None (the trial's labels replayed)."""

    settings: HardwareSettings
    seed: int
    summary: SessionSummary
    log: LogContents
    model_dir: Path | None = None


def run_hardware(
    settings: HardwareSettings, workdir: Path, seed: int = 0, model_dir: Path | None = None
) -> HardwareResult:
    """Run the loop; with ``model_dir`` (a trained model folder, e.g. the demo's) the
    streaming estimator runs it, else the labels replay."""
    from anklegait.hardware.log import read_log
    from anklegait.hardware.loop import LoopConfig
    from anklegait.hardware.session import SessionConfig, run_session
    from anklegait.hardware.simulated.faults import parse_fault

    workdir.mkdir(parents=True, exist_ok=True)
    cfg = SessionConfig(
        loop=LoopConfig(duration_s=settings.duration_s),
        faults=[parse_fault(settings.fault)],
        log_path=workdir / "run.aglog",
        seed=seed,
    )
    estimator = None
    if model_dir is not None and (model_dir / "model.json").is_file():
        from anklegait.runtime.spec import load_runtime_model
        from anklegait.runtime.stream import StreamingEstimator

        estimator = StreamingEstimator(load_runtime_model(model_dir))
    s = run_session(cfg, estimator)
    used = model_dir if estimator is not None else None
    return HardwareResult(settings, seed, s, read_log(s.log), used)

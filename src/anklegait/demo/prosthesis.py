"""The demo's prosthesis stage: the spec sheet (Table 1 from the components and the demand
check), the seed's field test in simulation (Fig. 6) beside the field's controllers, the
SEA stiffness sweep and a drive-train sweep (belt ratio, bus voltage, stiffness), through
:mod:`anklegait.sim` and :mod:`anklegait.control`.

Rendered by :func:`anklegait.report.sections.prosthesis.add_prosthesis_sections`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from anklegait.control.drivetrain import Run
from anklegait.control.drivetrain import to_json as drive_train_json
from anklegait.control.fieldtest import (
    DEFAULT_BODY_MASS_KG,
    PAPER_SPEEDS,
    FieldTestConfig,
    FieldTestResult,
)
from anklegait.control.sweep import SWEEP_STIFFNESSES, SweepPoint
from anklegait.demo._settings import DemoSettingsError
from anklegait.sim.spec import Demand, SpecSheet


@dataclass(frozen=True)
class ProsthesisSettings:
    """Cycles of each field test and of each sweep point (8 in the quick demo, 30 with
    ``--full``), the speeds and stiffnesses (Nm/°, None: rigid) and the wearer's mass."""

    field_cycles: int = 30
    sweep_cycles: int = 8
    speeds_mps: tuple[float, ...] = PAPER_SPEEDS
    stiffnesses: tuple[float | None, ...] = SWEEP_STIFFNESSES
    body_mass_kg: float = DEFAULT_BODY_MASS_KG
    #: The drive-train sweep's grid: belt ankle-pulley teeth, bus voltages (V), SEA
    #: stiffnesses (Nm/°, None rigid), body masses (kg), speeds (m/s), cycles per run.
    drive_train_teeth: tuple[int, ...] = (83, 108)
    drive_train_voltages: tuple[float, ...] = (24.0, 48.0)
    drive_train_stiffnesses: tuple[float | None, ...] = (None, 22.5)
    drive_train_masses: tuple[float, ...] = (75.0,)
    drive_train_speeds: tuple[float, ...] = (1.2, 3.9)
    drive_train_cycles: int = 4

    def __post_init__(self) -> None:
        if self.field_cycles < 1 or self.sweep_cycles < 1:
            raise DemoSettingsError(
                f"cycles must be >= 1, got {self.field_cycles} and {self.sweep_cycles}"
            )
        if not self.speeds_mps or min(self.speeds_mps) <= 0:
            raise DemoSettingsError(f"speeds_mps must be positive, got {self.speeds_mps}")
        if any(k is not None and k <= 0 for k in self.stiffnesses):
            raise DemoSettingsError(f"stiffnesses must be positive or None, got {self.stiffnesses}")
        if self.body_mass_kg <= 0:
            raise DemoSettingsError(f"body_mass_kg must be > 0, got {self.body_mass_kg}")

    @classmethod
    def preset(cls, *, full: bool = False, tiny: bool = False) -> ProsthesisSettings:
        """8 cycles per sweep point, 30 with ``full`` (``tiny`` changes nothing); ``full``
        also sweeps the drive train on the command's default grid (648 runs)."""
        if not full:
            return cls(sweep_cycles=8)
        return cls(sweep_cycles=30, drive_train_teeth=(54, 83, 108, 135),
                   drive_train_voltages=(24.0, 36.0, 48.0),
                   drive_train_stiffnesses=(None, 22.5, 40.0),
                   drive_train_masses=(50.0, 75.0, 100.0),
                   drive_train_speeds=(0.8, 1.2, 1.5, 3.2, 3.9, 4.5),
                   drive_train_cycles=10)  # fmt: skip


@dataclass(frozen=True)
class SpecResult:
    """Table 1 derived from the default components and the demand check at a body mass."""

    ratio: float
    spec: SpecSheet
    demands: list[Demand]
    body_mass_kg: float
    provisional_load: bool

    def to_json(self) -> dict[str, Any]:
        """``{"spec": ..., "demands": [...]}``."""
        return {"spec": self.spec.as_dict(), "demands": [d.__dict__ for d in self.demands]}


@dataclass(frozen=True)
class ProsthesisResult:
    """The stage's results; ``suite`` by (speed, actuator), "rigid+net" when a trained model
    ran the rigid test through the streaming estimator (``net_model``)."""

    settings: ProsthesisSettings
    seed: int
    spec: SpecResult
    suite: dict[tuple[float, str], FieldTestResult]
    points: list[SweepPoint]
    drive_train: list[Run] = field(default_factory=list)
    net_model: Path | None = None
    wall_s: float = field(default=0.0, compare=False)

    def to_json(self) -> dict[str, Any]:
        """The stage's JSON summary: spec, field-test metrics, sweep points, wall time."""
        return {
            "spec": self.spec.to_json(),
            "field_test": {f"{v:g}_{a}": r.metrics for (v, a), r in self.suite.items()},
            "sweep": [p.__dict__ for p in self.points],
            "drive_train": drive_train_json(self.drive_train),
            "wall_s": self.wall_s,
        }


#: The field's controllers run beside the seed's PID (actuator, controller); impedance is
#: the best on both drives at walking speeds (docs/simulation.md's controllers table).
FIELD_CONTROLLERS = (("rigid", "pid-ff"), ("sea", "cascade"), ("rigid", "impedance"),
                     ("sea", "impedance"))  # fmt: skip


def run_spec(body_mass_kg: float = DEFAULT_BODY_MASS_KG) -> SpecResult:
    """Table 1 from the default components and the demands of the ankle-load template."""
    from anklegait.sim.ankle_load import load_ankle_load
    from anklegait.sim.components import default_prosthesis
    from anklegait.sim.spec import demands, derive_spec

    p = default_prosthesis()
    load = load_ankle_load()
    return SpecResult(
        p.ratio, derive_spec(p), demands(p, load, body_mass_kg), body_mass_kg, load.provisional
    )


def run_prosthesis(
    settings: ProsthesisSettings, seed: int = 0, model_dir: Path | None = None
) -> ProsthesisResult:
    """Spec, field test (both actuators at every speed), sweep. With ``model_dir`` (the
    gait-recognition stage's trained model) the rigid test also runs on the runtime streaming
    estimator ("rigid+net")."""
    from anklegait.control.drivetrain import grid, sweep
    from anklegait.control.fieldtest import run_field_test
    from anklegait.control.sweep import field_test_suite, stiffness_sweep

    t0 = time.perf_counter()
    spec = run_spec(settings.body_mass_kg)
    suite = field_test_suite(cycles=settings.field_cycles, seed=seed, speeds=settings.speeds_mps)
    for v in settings.speeds_mps:  # the field's controllers beside the seed's PID
        for act, ctrl in FIELD_CONTROLLERS:
            cfg = FieldTestConfig(speed_mps=v, actuator=act, cycles=settings.field_cycles,  # type: ignore[arg-type]
                                  seed=seed, controller=ctrl)  # fmt: skip
            suite[(v, f"{act}+{ctrl}")] = run_field_test(cfg)
    net = model_dir if model_dir is not None and (model_dir / "model.json").exists() else None
    if net is not None:
        for v in settings.speeds_mps:
            cfg = FieldTestConfig(
                speed_mps=v, cycles=settings.field_cycles, seed=seed, model_path=str(net)
            )
            suite[(v, "rigid+net")] = run_field_test(cfg)
    points = stiffness_sweep(
        cycles=settings.sweep_cycles,
        seed=seed,
        speeds=settings.speeds_mps,
        stiffnesses=settings.stiffnesses,
    )
    s = settings
    configs = grid(s.drive_train_teeth, s.drive_train_voltages, s.drive_train_stiffnesses,
                   s.drive_train_masses)  # fmt: skip
    drive = sweep(configs, s.drive_train_speeds, cycles=s.drive_train_cycles, seed=seed)
    return ProsthesisResult(
        settings, seed, spec, suite, points, drive, net, wall_s=time.perf_counter() - t0
    )

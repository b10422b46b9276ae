"""Beyond the paper: the drive train as a design question.

A grid over the belt's ankle pulley (the ratio), the bus voltage, the SEA stack's stiffness
(or rigid) and the wearer's body mass; at each speed the field test runs the ``pid-ff``
controller (gains by the tuning criterion and the model: nothing per configuration is
optimised, so a thousand runs stay cheap) with the label replay (its 1° noise by default;
``replay_noise_deg=0`` isolates the drive train from the estimator). Per configuration:

* **walking targets** (speeds < :data:`RUN_SPEED_MPS`): delay ≤ 1 % of the cycle,
  |peak angle error| ≤ 3 %, angle RMS error ≤ 1°, torque RMS error ≤ 3 % of the biological
  peak (the current's for a rigid drive, the spring's for an SEA);
* **running demand** (speeds ≥ :data:`RUN_SPEED_MPS`): delay ≤ 3 % and at least 95 % of
  the biological positive work delivered per stride;
* energy per stride (J) and peak current (A) beside.

Runs are independent and go through :func:`anklegait.parallel.parallel_map` (serial,
processes or Ray); results come back in grid order, so a seed reproduces the sweep.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import asdict, dataclass

from anklegait.control.fieldtest import FieldTestConfig, run_field_test
from anklegait.errors import AnkleGaitError
from anklegait.parallel import parallel_map

#: From this speed on the gait is running (m/s).
RUN_SPEED_MPS = 2.5
WALK_TARGETS = {"delay_pct_cycle": 1.0, "peak_angle_error_pct": 3.0,
                "angle_rms_error_deg": 1.0, "torque_rms_error_pct": 3.0}  # fmt: skip
RUN_DELAY_PCT = 3.0
RUN_WORK_FRACTION = 0.95
#: The seed's drive train: 83 teeth (4.61:1), 24 V, the 3 × 7.5 Nm/° stack.
SEED_TEETH, SEED_VOLTAGE_V = 83, 24.0


class DriveTrainError(AnkleGaitError):
    """A drive-train sweep option out of range."""


@dataclass(frozen=True)
class DriveTrain:
    """One configuration: belt ankle-pulley teeth (ratio = 9 × teeth / 18), bus voltage (V),
    SEA stack stiffness (Nm/°; None = rigid), body mass (kg)."""

    belt_driven_teeth: int
    bus_voltage_v: float
    stiffness_nm_per_deg: float | None
    body_mass_kg: float

    @property
    def ratio(self) -> float:
        """Rotor-to-ankle reduction (9:1 planetary × belt)."""
        return 9.0 * self.belt_driven_teeth / 18.0


@dataclass(frozen=True)
class Run:
    """One configuration at one speed: the metrics the map needs."""

    config: DriveTrain
    speed_mps: float
    delay_pct_cycle: float
    peak_angle_error_pct: float
    angle_rms_error_deg: float
    torque_rms_error_pct: float
    work_fraction_delivered: float
    energy_per_stride_j: float
    peak_current_a: float

    @property
    def running(self) -> bool:
        """A running speed."""
        return self.speed_mps >= RUN_SPEED_MPS

    @property
    def meets(self) -> bool:
        """Walking targets at a walking speed, the running demand at a running speed."""
        if self.running:
            return (abs(self.delay_pct_cycle) <= RUN_DELAY_PCT
                    and self.work_fraction_delivered >= RUN_WORK_FRACTION)  # fmt: skip
        return all(abs(getattr(self, k)) <= v for k, v in WALK_TARGETS.items())


@dataclass(frozen=True)
class _Job:
    config: DriveTrain
    speed_mps: float
    cycles: int
    seed: int
    replay_noise_deg: float = 1.0


def grid(
    teeth: tuple[int, ...], voltages: tuple[float, ...],
    stiffnesses: tuple[float | None, ...], masses: tuple[float, ...],
) -> list[DriveTrain]:  # fmt: skip
    """Every combination, in a fixed order."""
    if not (teeth and voltages and stiffnesses and masses):
        raise DriveTrainError("drive-train grid: every axis needs at least one value")
    return [DriveTrain(t, v, k, m) for t, v, k, m in
            itertools.product(teeth, voltages, stiffnesses, masses)]  # fmt: skip


def _run(job: _Job) -> Run:
    c = job.config
    cfg = FieldTestConfig(
        speed_mps=job.speed_mps, actuator="rigid" if c.stiffness_nm_per_deg is None else "sea",
        cycles=job.cycles, seed=job.seed, body_mass_kg=c.body_mass_kg,
        stiffness_nm_per_deg=c.stiffness_nm_per_deg, controller="pid-ff",
        belt_driven_teeth=c.belt_driven_teeth, bus_voltage_v=c.bus_voltage_v,
        replay_noise_deg=job.replay_noise_deg,
    )  # fmt: skip
    m = run_field_test(cfg).metrics
    torque = m.get("spring_torque_rms_error_pct", m["torque_rms_error_pct"])
    return Run(c, job.speed_mps, m["delay_pct_cycle"], m["peak_angle_error_pct"],
               m["angle_rms_error_deg"], torque, m["work_fraction_delivered"],
               m["energy_per_stride_j"], m["peak_current_a"])  # fmt: skip


def sweep(
    configs: list[DriveTrain], speeds_mps: tuple[float, ...], cycles: int = 10, seed: int = 1,
    backend: str = "process", workers: int | None = None, replay_noise_deg: float = 1.0,
) -> list[Run]:  # fmt: skip
    """Every configuration at every speed, in grid order; ``replay_noise_deg``: the label
    replay's angle noise (deg sd; 0 isolates the drive train from the estimator)."""
    if not speeds_mps:
        raise DriveTrainError("drive-train sweep: give at least one speed")
    jobs = [_Job(c, v, cycles, seed, replay_noise_deg) for c in configs for v in speeds_mps]
    return parallel_map(_run, jobs, backend=backend, workers=workers)


@dataclass(frozen=True)
class Verdict:
    """A configuration over all speeds: does it meet every walking target / running demand,
    its least work fraction at a running speed, mean energy per stride, peak current."""

    config: DriveTrain
    walking_ok: bool
    running_ok: bool
    worst_walking_rms_deg: float
    least_running_work_fraction: float
    energy_per_stride_j: float
    peak_current_a: float


def verdicts(runs: list[Run]) -> list[Verdict]:
    """One verdict per configuration, in grid order."""
    by: dict[DriveTrain, list[Run]] = {}
    for r in runs:
        by.setdefault(r.config, []).append(r)
    out = []
    for c, rs in by.items():
        walk = [r for r in rs if not r.running]
        run = [r for r in rs if r.running]
        out.append(Verdict(
            c,
            all(r.meets for r in walk),
            all(r.meets for r in run),
            max((r.angle_rms_error_deg for r in walk), default=math.nan),
            min((r.work_fraction_delivered for r in run), default=math.nan),
            sum(r.energy_per_stride_j for r in rs) / len(rs),
            max(r.peak_current_a for r in rs),
        ))  # fmt: skip
    return out


def answer_at(runs: list[Run], speed_mps: float, body_mass_kg: float) -> str:
    """A sentence: which configurations deliver the running demand at ``speed_mps`` for a
    wearer of ``body_mass_kg`` (the seed claims "up to 4 m/s"), or that none does."""
    at = [r for r in runs if r.speed_mps == speed_mps and r.config.body_mass_kg == body_mass_kg]
    if not at:
        return f"No run at {speed_mps:g} m/s and {body_mass_kg:g} kg in this sweep."
    ok = sorted((r for r in at if r.meets), key=lambda r: r.energy_per_stride_j)
    best = max(at, key=lambda r: r.work_fraction_delivered)
    if not ok:
        c = best.config
        return (
            f"At {speed_mps:g} m/s ({body_mass_kg:g} kg) no configuration of this grid meets "
            f"the running demand (delay <= {RUN_DELAY_PCT:g} %, >= {RUN_WORK_FRACTION:.0%} of "
            f"the positive work): the closest, belt {c.belt_driven_teeth}T (ratio "
            f"{c.ratio:.1f}), {c.bus_voltage_v:g} V, {_k(c)}, delivers "
            f"{best.work_fraction_delivered:.0%} with a delay of {best.delay_pct_cycle:.1f} %."
        )
    c = ok[0].config
    return (
        f"At {speed_mps:g} m/s ({body_mass_kg:g} kg) {len(ok)} of {len(at)} configurations meet "
        f"the running demand; the least energy among them: belt {c.belt_driven_teeth}T (ratio "
        f"{c.ratio:.1f}), {c.bus_voltage_v:g} V, {_k(c)}: {ok[0].energy_per_stride_j:.0f} J "
        f"per stride, peak {ok[0].peak_current_a:.0f} A, "
        f"{ok[0].work_fraction_delivered:.0%} of the work."
    )


def _k(c: DriveTrain) -> str:
    return "rigid" if c.stiffness_nm_per_deg is None else f"SEA {c.stiffness_nm_per_deg:g} Nm/°"


def to_json(runs: list[Run]) -> dict[str, object]:
    """The sweep as JSON: runs and verdicts (grid order)."""
    return {
        "runs": [{**asdict(r), "meets": r.meets} for r in runs],
        "verdicts": [asdict(v) for v in verdicts(runs)],
        "targets": {
            "walking": WALK_TARGETS,
            "running_delay_pct": RUN_DELAY_PCT,
            "running_work_fraction": RUN_WORK_FRACTION,
            "run_speed_mps": RUN_SPEED_MPS,
        },
    }

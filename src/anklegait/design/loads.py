"""The spring's load spectrum from the simulated field test: the torque through the stack over
the analysed strides, per spring at a placement in the drive train, its peak and rainflow cycles.

The simulation's drive train (:class:`~anklegait.sim.components.Prosthesis`) has the spring
between the ankle pulley and the ankle, carrying the ankle-side torque k·deflection. Placements:

* ``"ankle"`` (the simulation's): each of n springs carries T/n at the stack stiffness K/n;
* ``"motor"`` (before the belt, on the planetary output): the belt divides the torque by its
  ratio N_b and the rotation multiplies by it, so each spring carries T/(n·N_b) at K/(n·N_b²)
  for the same ankle-side stiffness K. Derived from the ankle-side torque, so the ankle
  pulley's inertia torque and the belt's loss are left out (the simulation has no spring there).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from anklegait.control.fieldtest import FieldTestConfig, FieldTestResult, run_field_test
from anklegait.control.servo import ServoTrace
from anklegait.control.trial import WARMUP_CYCLES
from anklegait.design.rainflow import Cycle, rainflow
from anklegait.errors import AnkleGaitError
from anklegait.sim.components import Prosthesis

PLACEMENTS = ("ankle", "motor")


class LoadError(AnkleGaitError):
    """A load-spectrum option out of range."""


def check_placement(placement: str) -> str:
    """``placement`` if known, else :class:`LoadError` naming the option."""
    if placement not in PLACEMENTS:
        raise LoadError(f"placement: must be one of {PLACEMENTS}, got {placement!r}")
    return placement


def torque_factor(placement: str, p: Prosthesis) -> float:
    """Spring torque over ankle-side torque at ``placement`` (1 or 1/belt ratio)."""
    return 1.0 if check_placement(placement) == "ankle" else 1.0 / p.belt.ratio


def stiffness_factor(placement: str, p: Prosthesis) -> float:
    """Spring stiffness over the ankle-side stiffness it gives (1 or 1/belt ratio²)."""
    return torque_factor(placement, p) ** 2


def motor_peak_per_spring_nm(p: Prosthesis, springs: int, placement: str) -> float:
    """The most the motor can put through one spring (Nm): its peak output torque through the
    belt (no loss: the worst case), shared by ``springs``."""
    ankle_nm = p.motor.peak_output_torque_nm * p.belt.ratio
    return ankle_nm * torque_factor(placement, p) / springs


@dataclass(frozen=True)
class LoadSpectrum:
    """One speed's load on one spring (Nm): peak and rainflow cycles per stride."""

    speed_mps: float
    placement: str
    springs: int
    strides: float
    peak_torque_per_spring_nm: float
    cycles_per_stride: list[Cycle]

    @property
    def cycle_count_per_stride(self) -> float:
        """Counted cycles per stride (half cycles 0.5)."""
        return float(sum(c.count for c in self.cycles_per_stride))

    def to_json(self) -> dict[str, Any]:
        """The ``load`` entry of ``design.json`` for this speed."""
        return {
            "peak_torque_per_spring_nm": self.peak_torque_per_spring_nm,
            "cycles_per_stride": self.cycle_count_per_stride,
            "strides": self.strides,
            "rainflow_per_stride": [
                {"range_nm": c.range, "mean_nm": c.mean, "count": c.count / self.strides}
                for c in self.cycles_per_stride
            ],
        }


def stack_torque_nm(tr: ServoTrace, p: Prosthesis) -> np.ndarray:
    """Torque through the whole stack (Nm, plantarflexion positive): −K·deflection."""
    if p.spring.rigid:
        raise LoadError("actuator: the load spectrum needs the SEA, got a rigid drive train")
    return np.asarray(-p.spring.stiffness_nm_per_rad * tr.deflection_rad)


def analysed_window(res: FieldTestResult, tr: ServoTrace) -> slice:
    """The analysed strides of a run in trace samples (after the warm-up)."""
    dt = float(tr.time_s[1] - tr.time_s[0])
    stride_s = res.metrics["stride_time_s"]
    start = round(WARMUP_CYCLES * stride_s / dt)
    stop = start + round(res.metrics["strides"] * stride_s / dt)
    return slice(start, min(stop, tr.time_s.size))


def spectrum_from_torque(
    torque_per_spring_nm: np.ndarray, strides: float, speed_mps: float, placement: str, n: int
) -> LoadSpectrum:
    """Peak |T| and periodic rainflow cycles (counts divided by ``strides``) of a history."""
    cycles = rainflow(torque_per_spring_nm, periodic=True)
    per = [Cycle(c.range, c.mean, c.count / strides) for c in cycles]
    peak = float(np.max(np.abs(torque_per_spring_nm)))
    return LoadSpectrum(speed_mps, placement, n, strides, peak, per)


@dataclass(frozen=True)
class StackRun:
    """One SEA field test as the design flow reads it: its metrics and the torque through the
    whole stack over the analysed strides (Nm, ankle side, plantarflexion positive)."""

    metrics: dict[str, float]
    stack_torque_nm: np.ndarray


@functools.lru_cache(maxsize=128)
def _stack_run(cfg: FieldTestConfig) -> StackRun:
    res = run_field_test(cfg)
    tr = res.trace
    if tr is None:  # run_field_test always keeps it; a guard for mypy and subclasses
        raise LoadError("field test: no driver-loop trace")
    torque = stack_torque_nm(tr, cfg.prosthesis())[analysed_window(res, tr)]
    torque.setflags(write=False)
    return StackRun(res.metrics, torque)


def stack_run(cfg: FieldTestConfig) -> StackRun:
    """The field test ``cfg`` (SEA): its metrics (a fresh dict) and the stack's torque. Cached
    per process (the run is deterministic in ``cfg``): the design flow's stiffness curve, its
    screen and its tries read the same runs, which were computed up to three times."""
    run = _stack_run(cfg)
    return StackRun(dict(run.metrics), run.stack_torque_nm)


def measure_loads(
    cfg: FieldTestConfig, springs: int, placement: str
) -> tuple[LoadSpectrum, StackRun]:
    """The field test ``cfg`` (SEA, :func:`stack_run`) and one spring's load at ``placement``."""
    if springs < 1:
        raise LoadError(f"springs: must be >= 1, got {springs}")
    run = stack_run(cfg)
    p = cfg.prosthesis()
    t_spring = run.stack_torque_nm * torque_factor(placement, p) / springs
    strides = run.metrics["strides"]
    if not math.isfinite(strides) or strides < 1:
        raise LoadError("field test: no analysed stride")
    return spectrum_from_torque(t_spring, strides, cfg.speed_mps, placement, springs), run

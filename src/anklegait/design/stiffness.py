"""The stack stiffness that minimises a stated objective: the battery's mean power over a day
of gait, i.e. the energy per stride at each speed weighted by the time spent there (W):

    J(K) = Σ_v w_v · E_stride(v, K) / T_stride(v),   Σ w_v = 1,

among the stiffnesses that meet the walking tracking targets (at the speeds below
``walking_max_mps``). Each point is a seeded field test with its own tuned PID, the same run
as :func:`anklegait.control.sweep.stiffness_sweep` (here with the body mass and controller of
the design).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

from anklegait.control.fieldtest import FieldTestConfig
from anklegait.design.loads import stack_run
from anklegait.errors import AnkleGaitError

#: Stack stiffnesses (Nm/°, ankle side) on the curve: the seed's 22.5 among them, and stiff
#: stacks up to 960 Nm/° (a stiffer stack stores less energy at the same torque, so a spring
#: fits a smaller volume; the loop tracks more like the rigid drive).
STIFFNESS_GRID: tuple[float, ...] = (
    5.0, 10.0, 15.0, 22.5, 30.0, 40.0, 60.0, 80.0, 120.0, 160.0, 240.0, 320.0, 480.0, 640.0,
    960.0,
)  # fmt: skip


class StiffnessError(AnkleGaitError):
    """A stiffness-objective option out of range."""


@dataclass(frozen=True)
class TrackingTargets:
    """What the loop must hold at walking speeds with a stiffness (% cycle, °)."""

    #: The seed's field-test delay, "up to 3 % of the cycle" (§IV.C).
    max_delay_pct_cycle: float = 3.0
    #: ASSUMPTION: 5° RMS, about a sixth of the ~30° walking ankle range (the seed gives no
    #: RMS figure; its "-5 %" peak error is not met by its own PID on the SEA plant).
    max_angle_rms_error_deg: float = 5.0
    #: Speeds at or below this are walking (m/s).
    walking_max_mps: float = 2.0

    def __post_init__(self) -> None:
        for name in ("max_delay_pct_cycle", "max_angle_rms_error_deg", "walking_max_mps"):
            if not getattr(self, name) > 0:
                raise StiffnessError(f"TrackingTargets.{name}: must be > 0")

    def met(self, metrics: dict[str, float]) -> bool:
        """Whether one walking run meets both targets."""
        return bool(
            metrics["delay_pct_cycle"] <= self.max_delay_pct_cycle
            and metrics["angle_rms_error_deg"] <= self.max_angle_rms_error_deg
        )


def time_shares(speeds: Sequence[float], shares: Sequence[float] | None) -> tuple[float, ...]:
    """Normalised time share per speed; default: ASSUMPTION 85 % of gait time walking, the
    rest shared equally by the faster speeds (a community ambulator rarely runs)."""
    if shares is None:
        walk = [v for v in speeds if v <= 2.0]
        if not walk or len(walk) == len(speeds):
            return tuple(1.0 / len(speeds) for _ in speeds)
        fast = len(speeds) - len(walk)
        return tuple(0.85 / len(walk) if v <= 2.0 else 0.15 / fast for v in speeds)
    if len(shares) != len(speeds) or any(not s >= 0 for s in shares) or sum(shares) <= 0:
        raise StiffnessError(
            f"time-share: need {len(speeds)} non-negative values (one per speed), got {shares}"
        )
    return tuple(s / sum(shares) for s in shares)


@dataclass(frozen=True)
class CurvePoint:
    """One stack stiffness: the objective (W), energy per stride (J) per speed, tracking."""

    stiffness_nm_per_deg: float
    objective_w: float
    energy_per_stride_j: dict[float, float]
    walking_delay_pct_cycle: float
    walking_angle_rms_error_deg: float
    meets_tracking: bool


def curve_point(
    base: FieldTestConfig,
    k: float,
    speeds: Sequence[float],
    weights: Sequence[float],
    targets: TrackingTargets,
) -> CurvePoint:
    """Field tests at every speed with stack stiffness ``k`` (Nm/°) and their objective."""
    energy, obj, walk = {}, 0.0, []
    for v, w in zip(speeds, weights, strict=True):
        cfg = replace(base, speed_mps=v, actuator="sea", stiffness_nm_per_deg=k)
        m = stack_run(cfg).metrics
        energy[v] = m["energy_per_stride_j"]
        obj += w * m["energy_per_stride_j"] / m["stride_time_s"]
        if v <= targets.walking_max_mps:
            walk.append(m)
    delay = max((m["delay_pct_cycle"] for m in walk), default=math.nan)
    rms = max((m["angle_rms_error_deg"] for m in walk), default=math.nan)
    ok = all(targets.met(m) for m in walk)
    return CurvePoint(k, obj, energy, delay, rms, ok)


def stiffness_curve(
    base: FieldTestConfig,
    speeds: Sequence[float],
    weights: Sequence[float],
    grid: Sequence[float] = STIFFNESS_GRID,
    targets: TrackingTargets | None = None,
) -> list[CurvePoint]:
    """The objective at each stack stiffness of ``grid`` (Nm/°)."""
    t = targets or TrackingTargets()
    return [curve_point(base, k, speeds, weights, t) for k in grid]


def best_point(curve: Sequence[CurvePoint]) -> tuple[CurvePoint, bool]:
    """The least objective among points meeting the tracking targets (True), or, when none
    does, the least objective of all (False: the targets are not met)."""
    ok = [c for c in curve if c.meets_tracking]
    pool = ok or list(curve)
    return min(pool, key=lambda c: c.objective_w), bool(ok)


def seed_standing(curve: Sequence[CurvePoint], seed_k: float) -> dict[str, Any]:
    """Where the seed's stack stands: its objective, rank and excess over the best (%)."""
    best, _ = best_point(curve)
    near = min(curve, key=lambda c: abs(c.stiffness_nm_per_deg - seed_k))
    rank = sorted(c.objective_w for c in curve).index(near.objective_w) + 1
    return {
        "stiffness_nm_per_deg": near.stiffness_nm_per_deg,
        "objective_w": near.objective_w,
        "excess_over_optimum_pct": 100.0 * (near.objective_w / best.objective_w - 1.0),
        "rank_of": [rank, len(curve)],
        "meets_tracking": near.meets_tracking,
    }

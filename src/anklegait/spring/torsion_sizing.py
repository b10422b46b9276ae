"""Size the lightest torsion bar (:mod:`.torsion`) for a stiffness and an allowed peak stress.

For each shape of a small grid (bore ratio ``bore/bar`` × fillet ratio ``fillet/bar``) the bar
radius and the uniform length are found by a fixed-point iteration on the FEA: the peak stress
per Nm scales as 1/radius³ (the tube's τ = 2T·r/(π(r⁴−rᵢ⁴)), the fillet's concentration is a
shape ratio), and the compliance is linear in the uniform length (1/(GJ) per mm) with the heads'
and fillets' part taken from the last solve. The converged bar is solved again on the verify mesh
and kept when it meets the stiffness (±tolerance), the stress and the envelope; the lightest kept
bar is the answer. Deterministic: no random source.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from typing import Any

from anklegait._checks import check_positive
from anklegait.spring.material import MARAGING_300, Material
from anklegait.spring.params import InvalidSpringError
from anklegait.spring.torsion import (
    MIN_WALL_MM,
    TorsionBarParams,
    TorsionSolution,
    evaluate_torsion_bar,
)

#: Bore ratios (bore radius / bar radius) and fillet ratios (fillet / bar radius) sized.
BORE_RATIOS = (0.0, 0.5, 0.65, 0.75, 0.85)
FILLET_RATIOS = (0.2, 0.4, 0.7)
#: Fixed-point iterations per shape, and the stress margin the iteration aims under (fraction).
ITERATIONS = 6
STRESS_MARGIN = 0.005
#: The shortest uniform section (mm) a bar may have.
MIN_LENGTH_MM = 0.5
#: ASSUMPTION: the shortest head (mm) a spline is cut on.
MIN_HEAD_MM = 3.0
#: Head spline: pitch diameter over the head's outer diameter.
PITCH_PER_OUTER = 0.9
#: Shell buckling of a bored bar: the knock-down on the classical value for imperfections
#: (ASSUMPTION, the lower range of the test data for tubes in torsion) and the factor the
#: knocked-down critical shear must keep over the peak shear at the worst torque.
BUCKLING_KNOCKDOWN = 0.65
MIN_BUCKLING_FACTOR = 1.5


def buckling_shear_mpa(p: TorsionBarParams, m: Material = MARAGING_300) -> float:
    """The classical critical shear (MPa) of the bored section as a long thin tube in torsion,
    τ_cr = E (t/r)^1.5 / (3√2 (1−ν²)^0.75) (Timoshenko & Gere, "Theory of elastic stability",
    §11.12; a shorter tube is stronger, so this bounds it from below); inf for a solid bar."""
    if p.bore_radius_mm <= 0.0:
        return math.inf
    t = p.bar_radius_mm - p.bore_radius_mm
    r = 0.5 * (p.bar_radius_mm + p.bore_radius_mm)
    return m.youngs_mpa * (t / r) ** 1.5 / (3.0 * math.sqrt(2.0) * (1.0 - m.poisson**2) ** 0.75)


def head_length_mm(bar_radius_mm: float, bore_radius_mm: float, head_radius_mm: float) -> float:
    """The splined head's engagement (mm) that carries the bar's full torsional strength: the
    involute-spline rule L = d³(1 − (dᵢ/d)⁴)/D_p² (Machinery's Handbook, "Involute splines:
    length of engagement"; it assumes a quarter of the teeth share the load), with d and dᵢ
    the bar's outer and bore diameters and D_p the spline's pitch diameter (0.9 × the head's
    outer diameter), at least :data:`MIN_HEAD_MM`."""
    d, di = 2.0 * bar_radius_mm, 2.0 * bore_radius_mm
    dp = PITCH_PER_OUTER * 2.0 * head_radius_mm
    return max(MIN_HEAD_MM, d**3 * (1.0 - (di / d) ** 4) / dp**2)


def bar(
    bar_radius_mm: float, bore_ratio: float, length_mm: float, fillet_ratio: float,
    shoulder_mm: float = 0.5,
) -> TorsionBarParams:  # fmt: skip
    """The bar of this radius and shape ratios, heads by :func:`head_length_mm` (mm)."""
    ri = min(bore_ratio * bar_radius_mm, bar_radius_mm - MIN_WALL_MM) if bore_ratio > 0 else 0.0
    rf = fillet_ratio * bar_radius_mm
    rh = bar_radius_mm + rf + shoulder_mm
    head = head_length_mm(bar_radius_mm, ri, rh)
    return TorsionBarParams(bar_radius_mm, max(ri, 0.0), length_mm, rf, head, shoulder_mm)


@dataclass(frozen=True)
class TorsionTargets:
    """What one torsion bar must meet: stiffness (Nm/°, ± ``stiffness_tolerance``), the
    largest peak von Mises per Nm (MPa/Nm) at the worst torque (Nm) and the envelope (mm)."""

    stiffness_nm_per_deg: float
    max_mpa_per_nm: float
    worst_torque_nm: float
    max_outer_diameter_mm: float
    max_axial_mm: float
    stiffness_tolerance: float = 0.05

    def __post_init__(self) -> None:
        check_positive(self, error=InvalidSpringError, numbers_only=True)


@dataclass(frozen=True)
class TorsionDesign:
    """One sized bar, its verify-mesh solution and whether it meets ``targets``."""

    params: TorsionBarParams
    solution: TorsionSolution
    bore_ratio: float
    fillet_ratio: float
    meets_stiffness: bool
    meets_stress: bool
    meets_envelope: bool
    buckling_factor: float
    meets_buckling: bool

    @property
    def mass_g(self) -> float:
        """Mass (g) of the whole part, heads included."""
        return self.params.mass_g()

    @property
    def meets_all(self) -> bool:
        """Stiffness, stress, shell buckling and envelope all hold."""
        return (self.meets_stiffness and self.meets_stress and self.meets_envelope
                and self.meets_buckling)  # fmt: skip

    def to_json(self) -> dict[str, Any]:
        """Params, solution, mass and verdicts."""
        return {"family": TorsionBarParams.family, "params": self.params.to_dict(),
                "outer_diameter_mm": self.params.outer_diameter_mm,
                "axial_length_mm": self.params.axial_length_mm, "mass_g": self.mass_g,
                "bore_ratio": self.bore_ratio, "fillet_ratio": self.fillet_ratio,
                "solution": self.solution.to_dict(), "meets_stiffness": self.meets_stiffness,
                "meets_stress": self.meets_stress, "meets_envelope": self.meets_envelope,
                "buckling_factor": self.buckling_factor, "meets_buckling": self.meets_buckling,
                "meets_all": self.meets_all}  # fmt: skip


@dataclass(frozen=True)
class TorsionSizing:
    """Every shape sized (``designs``) and the lightest that meets all (``best``, or None)."""

    targets: TorsionTargets
    designs: tuple[TorsionDesign, ...]
    solves: int
    best: TorsionDesign | None = field(default=None)

    def to_json(self) -> dict[str, Any]:
        """Targets, every design and the best."""
        return {"targets": self.targets.__dict__, "solves": self.solves,
                "designs": [d.to_json() for d in self.designs],
                "best": None if self.best is None else self.best.to_json()}  # fmt: skip


def _mesh_mm(radius_mm: float, divisions: float) -> float:
    return radius_mm / divisions


def _start_radius(t: TorsionTargets, beta: float, kt: float = 1.3) -> float:
    """The tube radius (mm) whose peak von Mises, √3·Kt·τ, is the allowed stress."""
    return (2000.0 * math.sqrt(3.0) * kt / (math.pi * t.max_mpa_per_nm * (1.0 - beta**4))) ** (
        1.0 / 3.0
    )


def _gj(p: TorsionBarParams, m: Material) -> float:
    """The tube's torsional rigidity G·J (N·mm²/rad)."""
    return m.shear_mpa * math.pi * (p.bar_radius_mm**4 - p.bore_radius_mm**4) / 2.0


def size_shape(
    t: TorsionTargets, beta: float, rho: float, divisions: float = 3.0,
    verify_divisions: float = 6.0, m: Material = MARAGING_300,
) -> tuple[TorsionDesign | None, int]:  # fmt: skip
    """One shape (bore ratio ``beta``, fillet ratio ``rho``) sized to ``t`` and verified, with
    the number of FEA solves (None when no bar of this shape reaches the stiffness: its
    heads and fillets alone are already too compliant)."""
    k_target = t.stiffness_nm_per_deg * 1000.0 * 180.0 / math.pi  # N·mm/rad
    ro = _start_radius(t, beta)
    p = bar(ro, beta, max(MIN_LENGTH_MM, _gj(bar(ro, beta, 1.0, rho), m) / k_target), rho)
    solves = 0
    for _ in range(ITERATIONS):
        sol = evaluate_torsion_bar(p, _mesh_mm(p.bar_radius_mm, divisions), m)
        solves += 1
        k = sol.stiffness_nm_per_deg * 1000.0 * 180.0 / math.pi
        ends = 1.0 / k - p.length_mm / _gj(p, m)  # heads' and fillets' compliance
        scale = (sol.mpa_per_nm / (t.max_mpa_per_nm * (1.0 - STRESS_MARGIN))) ** (1.0 / 3.0)
        new = bar(p.bar_radius_mm * scale, beta, 1.0, rho)
        ends *= scale**-3  # geometrically similar ends
        length = (1.0 / k_target - ends) * _gj(new, m)
        if length < MIN_LENGTH_MM:
            return None, solves
        p = bar(new.bar_radius_mm, beta, length, rho)
        if abs(scale - 1.0) < 1e-3 and abs(k / k_target - 1.0) < 2e-3:
            break
    sol = evaluate_torsion_bar(p, _mesh_mm(p.bar_radius_mm, verify_divisions), m)
    return _judged(t, p, sol, beta, rho, m), solves + 1


def _judged(
    t: TorsionTargets, p: TorsionBarParams, sol: TorsionSolution, beta: float, rho: float,
    m: Material = MARAGING_300,
) -> TorsionDesign:  # fmt: skip
    """``p`` with its solution judged on ``t``; buckling on the peak shear at the worst torque."""
    tau_peak = sol.mpa_per_nm * t.worst_torque_nm / math.sqrt(3.0)
    buckling = BUCKLING_KNOCKDOWN * buckling_shear_mpa(p, m) / tau_peak
    return TorsionDesign(
        params=p, solution=sol, bore_ratio=beta, fillet_ratio=rho,
        meets_stiffness=abs(sol.stiffness_nm_per_deg / t.stiffness_nm_per_deg - 1.0)
        <= t.stiffness_tolerance,
        meets_stress=sol.mpa_per_nm <= t.max_mpa_per_nm * (1.0 + 1e-9),
        meets_envelope=p.outer_diameter_mm <= t.max_outer_diameter_mm + 1e-9
        and p.axial_length_mm <= t.max_axial_mm + 1e-9,
        buckling_factor=buckling, meets_buckling=buckling >= MIN_BUCKLING_FACTOR,
    )  # fmt: skip


@functools.lru_cache(maxsize=64)
def size_torsion_bar(
    t: TorsionTargets, bore_ratios: tuple[float, ...] = BORE_RATIOS,
    fillet_ratios: tuple[float, ...] = FILLET_RATIOS, m: Material = MARAGING_300,
) -> TorsionSizing:  # fmt: skip
    """Every shape of the grid sized and verified; the lightest meeting all is ``best``.
    Cached per process (deterministic in its frozen arguments): the design flow sizes the
    same targets in its screen and again in its tries."""
    designs, solves = [], 0
    for beta in bore_ratios:
        for rho in fillet_ratios:
            d, n = size_shape(t, beta, rho, m=m)
            solves += n
            if d is not None:
                designs.append(d)
    ok = [d for d in designs if d.meets_all]
    best = min(ok, key=lambda d: d.mass_g) if ok else None
    return TorsionSizing(t, tuple(designs), solves, best)

"""Every criterion of one spring at the measured loads: stiffness, yield safety at the worst
torque the drive train can put through it, Goodman over the rainflow cycles, Miner's damage at
10⁷ strides (shared among the speeds by the strides spent there) and the ideal-bending mass
limit. Pure functions of the spring's stiffness and stress per Nm."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

from anklegait._checks import check_positive
from anklegait.design.fatigue import (
    LIFE_STRIDES,
    MARAGING_300_SN,
    SnCurve,
    goodman_factor,
    miner_damage,
)
from anklegait.design.loads import LoadSpectrum
from anklegait.errors import AnkleGaitError
from anklegait.spring.criteria import ideal_bending_mass_g, stored_energy_nmm
from anklegait.spring.material import MARAGING_300, Material

#: Yield safety factor required at the worst torque (the issue's criterion).
MIN_SAFETY_FACTOR = 1.5


class EnvelopeError(AnkleGaitError, ValueError):
    """A spring-envelope bound out of range (the message starts with ``SpringEnvelope.field``)."""


@dataclass(frozen=True)
class SpringEnvelope:
    """What a machinist makes and the SEA's housing takes (mm): the bounds every searched
    spring must keep, and outside which no spring is ever reported as chosen.

    * ``max_outer_diameter_mm``: ASSUMPTION 60 mm. The seed gives no housing size; its Table 3
      spring is ⌀ 50.2 mm in our reading (docs/spring.md, "Envelope"), +20 % is about the
      width of a human ankle.
    * ``max_stack_axial_mm``: ASSUMPTION 60 mm for the whole stack (all springs, all plates,
      on the ankle axis). The seed gives none (its stack is 3 × Table 3 plates, 4.5 mm at our
      1.5 mm plate); the stack sits on the ankle axis between the prosthesis's side plates, so
      it cannot be wider than the ankle, the same 60 mm as the diameter. Each spring may be at
      most ``max_stack_axial_mm / springs`` thick.
    * ``max_plate_mm``: the thickest single plate (6 mm, as the spring study): a thicker spring
      is several identical plates, each cut (wire EDM or waterjet) from maraging plate stock.
    * ``min_plate_mm``: the thinnest practical plate (0.3 mm, as the spring study).
    * ``plate_step_mm``: plates come in multiples of this (0.05 mm).
    """

    max_outer_diameter_mm: float = 60.0
    max_stack_axial_mm: float = 60.0
    max_plate_mm: float = 6.0
    min_plate_mm: float = 0.3
    plate_step_mm: float = 0.05

    def __post_init__(self) -> None:
        check_positive(self, error=EnvelopeError, numbers_only=True)
        if self.min_plate_mm > self.max_plate_mm:
            raise EnvelopeError(
                f"SpringEnvelope.min_plate_mm: must be <= max_plate_mm={self.max_plate_mm}, "
                f"got {self.min_plate_mm}"
            )
        if self.min_plate_mm > self.max_stack_axial_mm:
            raise EnvelopeError(
                f"SpringEnvelope.max_stack_axial_mm: must be >= min_plate_mm={self.min_plate_mm}"
                f", got {self.max_stack_axial_mm}"
            )

    def max_spring_thickness_mm(self, springs: int) -> float:
        """The thickest one spring of a stack of ``springs`` may be (mm)."""
        return self.max_stack_axial_mm / springs


@dataclass(frozen=True)
class LoadCase:
    """What one spring must carry: the measured spectra, the stride share of each speed and
    the worst torque (Nm) the drive train can put through it, with the target stiffness; the
    envelope it must fit, shared by ``springs`` springs on the axis."""

    spectra: tuple[LoadSpectrum, ...]
    stride_shares: tuple[float, ...]
    worst_torque_nm: float
    target_k_nm_per_deg: float
    stiffness_tolerance: float = 0.05
    envelope: SpringEnvelope = field(default_factory=SpringEnvelope)
    springs: int = 3

    @property
    def max_outer_diameter_mm(self) -> float:
        """The envelope's outer diameter (mm)."""
        return self.envelope.max_outer_diameter_mm

    @property
    def max_thickness_mm(self) -> float:
        """The thickest one spring may be (mm): its share of the stack's axial length."""
        return self.envelope.max_spring_thickness_mm(self.springs)


@dataclass(frozen=True)
class SpringVerdict:
    """One spring judged on a load case (basis: "plane stress" or "3-D")."""

    basis: str
    stiffness_nm_per_deg: float
    mpa_per_nm: float
    outer_diameter_mm: float
    thickness_mm: float
    max_outer_diameter_mm: float
    max_thickness_mm: float
    max_von_mises_at_peak_mpa: float
    safety_factor_at_peak: float
    goodman_factor: float
    miner_damage_1e7: float
    miner_damage_1e7_per_speed: dict[str, float]
    meets_stiffness: bool
    meets_safety: bool
    meets_goodman: bool
    meets_miner: bool
    meets_envelope: bool

    @property
    def meets_all(self) -> bool:
        """Every criterion holds."""
        return all(v for k, v in asdict(self).items() if k.startswith("meets_"))

    def failures(self) -> list[str]:
        """What it fails, one phrase each."""
        out = []
        if not self.meets_stiffness:
            out.append(f"stiffness {self.stiffness_nm_per_deg:.2f} Nm/° off target")
        if not self.meets_safety:
            out.append(f"safety factor {self.safety_factor_at_peak:.2f} < {MIN_SAFETY_FACTOR}")
        if not self.meets_goodman:
            out.append(f"Goodman factor {self.goodman_factor:.2f} < 1")
        if not self.meets_miner:
            out.append(f"Miner damage {self.miner_damage_1e7:.3g} > 1 at 1e7 strides")
        if self.outer_diameter_mm > self.max_outer_diameter_mm + 1e-9:
            out.append(f"outer diameter {self.outer_diameter_mm:.1f} mm over the "
                       f"{self.max_outer_diameter_mm:g} mm envelope")  # fmt: skip
        if self.thickness_mm > self.max_thickness_mm + 1e-9:
            out.append(f"thickness {self.thickness_mm:.1f} mm over the {self.max_thickness_mm:.3g}"
                       " mm a spring may take of the stack's axial envelope")  # fmt: skip
        return out

    def to_json(self) -> dict[str, Any]:
        """Fields plus ``meets_all`` and ``fails``."""
        return {**asdict(self), "meets_all": self.meets_all, "fails": self.failures()}


def judge(
    case: LoadCase,
    stiffness_nm_per_deg: float,
    mpa_per_nm: float,
    outer_diameter_mm: float,
    thickness_mm: float,
    basis: str,
    m: Material = MARAGING_300,
    sn: SnCurve = MARAGING_300_SN,
) -> SpringVerdict:
    """The verdict of a spring of this stiffness, stress per Nm (MPa/Nm), outer diameter and
    thickness (mm, all its plates) on ``case``: the envelope holds when both fit."""
    peak = mpa_per_nm * case.worst_torque_nm
    sf = m.yield_mpa / peak
    good = min(goodman_factor(s.cycles_per_stride, mpa_per_nm, sn) for s in case.spectra)
    per = {
        f"{s.speed_mps:g}": miner_damage(s.cycles_per_stride, mpa_per_nm, LIFE_STRIDES, sn)
        for s in case.spectra
    }
    miner = sum(w * d for w, d in zip(case.stride_shares, per.values(), strict=True))
    k_ok = abs(stiffness_nm_per_deg / case.target_k_nm_per_deg - 1.0) <= case.stiffness_tolerance
    return SpringVerdict(
        basis=basis,
        stiffness_nm_per_deg=stiffness_nm_per_deg,
        mpa_per_nm=mpa_per_nm,
        outer_diameter_mm=outer_diameter_mm,
        thickness_mm=thickness_mm,
        max_outer_diameter_mm=case.max_outer_diameter_mm,
        max_thickness_mm=case.max_thickness_mm,
        max_von_mises_at_peak_mpa=peak,
        safety_factor_at_peak=sf,
        goodman_factor=good,
        miner_damage_1e7=miner,
        miner_damage_1e7_per_speed=per,
        meets_stiffness=bool(k_ok),
        meets_safety=bool(sf >= MIN_SAFETY_FACTOR),
        meets_goodman=bool(good >= 1.0),
        meets_miner=bool(miner <= 1.0),
        meets_envelope=bool(
            outer_diameter_mm <= case.max_outer_diameter_mm + 1e-9
            and thickness_mm <= case.max_thickness_mm + 1e-9
        ),
    )


def max_mpa_per_nm(
    case: LoadCase, m: Material = MARAGING_300, sn: SnCurve = MARAGING_300_SN
) -> float:
    """The largest stress per Nm (MPa/Nm) that meets safety, Goodman and Miner (bisection on
    the monotone Miner sum)."""
    c = m.yield_mpa / MIN_SAFETY_FACTOR / case.worst_torque_nm
    c = min(c, c * min(goodman_factor(s.cycles_per_stride, c, sn) for s in case.spectra))

    def damage(x: float) -> float:
        return sum(
            w * miner_damage(s.cycles_per_stride, x, LIFE_STRIDES, sn)
            for w, s in zip(case.stride_shares, case.spectra, strict=True)
        )

    if damage(c) <= 1.0:
        return c
    lo, hi = 0.0, c
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if damage(mid) <= 1.0 else (lo, mid)
    return lo


def ideal_mass_limit_g(case: LoadCase, m: Material = MARAGING_300) -> dict[str, float]:
    """The lightest spring any shape could be (g): the energy it stores at the worst torque,
    ½T²/k, in a beam in pure bending at the highest peak stress every criterion allows."""
    c = max_mpa_per_nm(case, m)
    peak = c * case.worst_torque_nm
    energy = stored_energy_nmm(case.worst_torque_nm, case.target_k_nm_per_deg)
    return {
        "allowed_peak_mpa": peak,
        "stored_energy_at_worst_j": energy / 1000.0,
        "ideal_mass_g": ideal_bending_mass_g(energy, peak, m) if math.isfinite(peak) else math.nan,
    }


def stride_shares(
    speeds: Sequence[float], time_shares: Sequence[float], stride_s: Sequence[float]
) -> tuple[float, ...]:
    """Share of strides at each speed from the time shares and stride times (s)."""
    rates = [w / t for w, t in zip(time_shares, stride_s, strict=True)]
    return tuple(r / sum(rates) for r in rates)

"""The spring's geometric parameters (mm) with validation before meshing.

The seed paper names R_outer, T_inner, L, d (the study factors) and H, h, D (Table 3) but our
copy lacks its figure, so the meaning of each is defined here (see docs/spring.md):

* ``r_outer_mm`` (R_outer): outer radius of the U-turn arc that joins the two branches of a
  pair arm.
* ``t_inner_mm`` (T_inner): radial thickness of the inner (hub) ring, bore to hub edge.
* ``l_mm`` (L): length of the pair arm's centre line, the arc on the mid radius of the arm
  window from the root face to the centre of the U-turn.
* ``d_mm`` (d): radial width of each branch.
* ``window_mm`` (H): radial height of the arm window, hub edge to outer-ring inner edge.
* ``bore_radius_mm`` (h): radius of the bore, where the fixed support acts.
* ``ring_mm`` (D): radial width of the outer ring, where the torque acts.
* ``n_arms``: number of pair arms; ``thickness_mm``: plate thickness; ``fillet_mm``: radius of
  every root fillet; ``root_mm``: tangential width of each root (on the mid radius).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields, replace
from typing import Any, ClassVar, Self, cast

from anklegait.errors import AnkleGaitError


class InvalidSpringError(AnkleGaitError, ValueError):
    """A parameter set that cannot be built; the message starts with the parameter at fault
    and lists every reason (``"t_inner_mm: inner ring thinner than the fillet ...; ..."``)."""


def raise_problems(problems: list[str]) -> None:
    """Raise :class:`InvalidSpringError` for a non-empty list of ``"param: reason"`` strings."""
    if problems:
        raise InvalidSpringError("; ".join(problems) + " (invalid spring parameters)")


#: Smallest tangential clearance (mm, on the mid radius) between neighbouring pair arms.
MIN_CLEARANCE_MM = 0.5


class PlanarSpring:
    """What both spring families share (a mixin of their frozen dataclasses): an inner ring
    on the bore, an arm window and an outer ring, all in mm; the basic field checks; copies
    and JSON form."""

    bore_radius_mm: float
    t_inner_mm: float
    window_mm: float
    ring_mm: float
    n_arms: int

    @property
    def hub_radius_mm(self) -> float:
        """Outer radius of the inner ring (where the arms start)."""
        return self.bore_radius_mm + self.t_inner_mm

    @property
    def ring_inner_radius_mm(self) -> float:
        """Inner radius of the outer ring (where the arms end)."""
        return self.hub_radius_mm + self.window_mm

    @property
    def outer_radius_mm(self) -> float:
        """Outer radius of the whole spring (where the torque is applied)."""
        return self.ring_inner_radius_mm + self.ring_mm

    def basic_problems(self) -> list[str]:
        """Every length (``*_mm`` field) must be > 0 and there must be >= 2 arms."""
        out = [
            f"{f.name}: must be > 0, got {getattr(self, f.name)}"
            for f in fields(cast(Any, self))
            if f.name.endswith("_mm") and not getattr(self, f.name) > 0
        ]
        if self.n_arms < 2:
            out.append(f"n_arms: must be >= 2, got {self.n_arms}")
        return out

    def problems(self) -> list[str]:
        """Every reason this parameter set cannot be built (empty when valid)."""
        raise NotImplementedError

    def validate(self) -> Self:
        """Return self, or raise :class:`InvalidSpringError` listing every problem."""
        raise_problems(self.problems())
        return self

    def with_(self, **changes: Any) -> Self:
        """A copy with some fields changed (not validated)."""
        return cast(Self, replace(cast(Any, self), **changes))

    def to_dict(self) -> dict[str, Any]:
        """Plain dict of the fields (JSON-ready)."""
        return asdict(cast(Any, self))


@dataclass(frozen=True)
class SpringParams(PlanarSpring):
    """Planar torsional spring geometry (hairpin pair arms); defaults are the seed's control
    design."""

    family: ClassVar[str] = "hairpin"

    r_outer_mm: float = 4.0
    t_inner_mm: float = 1.0
    l_mm: float = 9.0
    d_mm: float = 1.5
    window_mm: float = 11.5
    bore_radius_mm: float = 10.0
    ring_mm: float = 2.4
    n_arms: int = 4
    thickness_mm: float = 1.5
    fillet_mm: float = 0.5
    root_mm: float = 3.0

    def problems(self) -> list[str]:
        """Every reason this parameter set cannot be built (empty when valid)."""
        out = self.basic_problems()
        if out:
            return out
        out += self._ring_problems()
        out += self._arm_problems()
        return out

    def _ring_problems(self) -> list[str]:
        out = []
        if self.t_inner_mm <= self.fillet_mm:
            out.append(
                f"t_inner_mm: inner ring thinner than the fillet: t_inner_mm={self.t_inner_mm} <= "
                f"fillet_mm={self.fillet_mm}"
            )
        if self.ring_mm <= self.fillet_mm:
            out.append(
                f"ring_mm: outer ring thinner than the fillet: ring_mm={self.ring_mm} <= "
                f"fillet_mm={self.fillet_mm}"
            )
        return out

    def _arm_problems(self) -> list[str]:
        out = []
        slot = self.r_outer_mm - self.d_mm
        if slot < self.fillet_mm:
            out.append(
                "r_outer_mm: branches of a pair arm touch or overlap (self-intersecting): the "
                f"U-turn's inner radius r_outer_mm - d_mm = {slot:.3g} must be >= fillet_mm="
                f"{self.fillet_mm}"
            )
        gap = self.root_gap_mm
        if gap < 2.0 * self.fillet_mm:
            what = "arms cross the rings (self-intersecting)" if gap <= 0 else "roots too short"
            out.append(
                f"r_outer_mm: {what}: radial gap (window_mm - 2 r_outer_mm)/2 = {gap:.3g} must "
                f"be >= 2 fillet_mm = {2 * self.fillet_mm:.3g}"
            )
            return out
        if self.l_mm < self.root_mm + 2.0 * self.fillet_mm:
            out.append(
                f"l_mm: branches shorter than their root: l_mm={self.l_mm} must be >= root_mm + "
                f"2 fillet_mm = {self.root_mm + 2 * self.fillet_mm:.3g}"
            )
        clearance = self.clearance_mm
        if clearance < MIN_CLEARANCE_MM:
            out.append(
                "n_arms: neighbouring pair arms overlap (self-intersecting): clearance "
                f"{clearance:.3g} mm on the mid radius must be >= {MIN_CLEARANCE_MM} mm (reduce "
                f"n_arms={self.n_arms}, l_mm={self.l_mm} or r_outer_mm={self.r_outer_mm})"
            )
        return out

    @property
    def root_gap_mm(self) -> float:
        """Radial length of each root, between a ring and the nearer branch."""
        return (self.window_mm - 2.0 * self.r_outer_mm) / 2.0

    @property
    def mid_radius_mm(self) -> float:
        """Radius of the pair-arm centre line (middle of the arm window)."""
        return self.hub_radius_mm + self.window_mm / 2.0

    @property
    def clearance_mm(self) -> float:
        """Arc (mid radius) between a U-turn's far edge and the next pair arm's root face."""
        rm = self.mid_radius_mm
        reach = math.asin(min(1.0, self.r_outer_mm / rm))
        return rm * (2.0 * math.pi / self.n_arms - self.l_mm / rm - reach)


#: The seed's control design of the single-factor study (R_outer 4, T_inner 1, L 9, d 1.5).
CONTROL = SpringParams()
#: The seed's Table 3 optimum (H 11.5, h 10, D 2.4, R_outer 3.5, T_inner 1.2, L 10; d not given).
SEED_TABLE3 = CONTROL.with_(r_outer_mm=3.5, t_inner_mm=1.2, l_mm=10.0)
#: The seed's Table 3 result for comparison: single-spring stiffness and max stress at 20 Nm.
SEED_STIFFNESS_NM_PER_DEG = 7.5
SEED_MAX_VON_MISES_MPA = 972.0

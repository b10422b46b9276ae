"""The spring families as the search sees them: unit-cube coordinates, box bounds, mesh
divisions and the map from a unit-cube point to a design, one :class:`SpringFamily` per family
(:data:`HAIRPIN`, :data:`SPIRAL`) in the registry :data:`FAMILIES`.

A search samples the unit cube of its family (plus one coordinate for the solve thickness,
which the search owns). Some coordinates are box bounds (mm, a count or degrees), the others
fractions of the range that the geometry's validation leaves, so few points are rejected.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import ClassVar

from anklegait.spring.params import MIN_CLEARANCE_MM, InvalidSpringError, SpringParams
from anklegait.spring.solve import Design
from anklegait.spring.spiral import SpiralParams

#: Box bounds (lo, hi) of a family's directly sampled coordinates, by name.
Bounds = Mapping[str, tuple[float, float]]

#: Unit-cube coordinates of the hairpin family, in order (fractions are of the valid range).
HAIRPIN_DIMENSIONS = (
    "d_mm",
    "t_inner_mm",
    "window_mm",
    "bore_radius_mm",
    "n_arms",
    "r_outer_fraction",
    "l_fraction",
    "fillet_mm",
    "root_mm",
)
#: Box bounds (mm, or a count) of the hairpin family's directly sampled coordinates.
HAIRPIN_BOUNDS: dict[str, tuple[float, float]] = {
    "d_mm": (0.8, 2.0),
    "t_inner_mm": (0.8, 2.0),
    "window_mm": (10.0, 26.0),
    "bore_radius_mm": (8.0, 14.0),
    "n_arms": (2, 8),
    "fillet_mm": (0.4, 1.0),
    "root_mm": (2.0, 4.0),
}
#: Unit-cube coordinates of the spiral-arm family (widths of the roots are ratios to the middle
#: width; the window is a fraction of what the outer-diameter envelope leaves).
SPIRAL_DIMENSIONS = (
    "mid_width_mm",
    "root_ratio",
    "outer_root_ratio",
    "taper_exponent",
    "sweep_deg",
    "n_arms",
    "window_fraction",
    "bore_radius_mm",
    "t_inner_mm",
    "ring_mm",
    "fillet_mm",
)
#: The compliant, long-armed corner of the family: a search of the wider box (mid width
#: 0.5–2.5 mm, sweep 0–150°, window fraction 0.4–1, root ratios 1–3, q 0.5–2, 2–8 arms, fillet
#: 0.3–0.8 mm; 48 designs, seed 0) found no design under 1000 MPa (docs/spring.md).
SPIRAL_BOUNDS: dict[str, tuple[float, float]] = {
    "mid_width_mm": (0.5, 1.2),
    "root_ratio": (1.5, 3.0),
    "outer_root_ratio": (1.2, 2.5),
    "taper_exponent": (0.5, 1.5),
    "sweep_deg": (60.0, 150.0),
    "n_arms": (2, 4),
    "window_fraction": (0.8, 1.0),
    "bore_radius_mm": (8.0, 12.0),
    "t_inner_mm": (0.8, 2.0),
    "ring_mm": (0.8, 2.4),
    "fillet_mm": (0.3, 0.6),
}
#: Unit-cube point (``SPIRAL_BOUNDS``, with the thickness coordinate) of the lightest spiral
#: design known to meet every criterion per spring at 20 Nm: the search ``anklegait spring
#: feasibility --family spiral --samples 16 --refine 8`` (seed 0) found it. The study's and
#: the demo's spiral searches evaluate it beside their own samples (and verify it afresh),
#: so a search with another budget or seed cannot end on a heavier design than this.
KNOWN_SPIRAL_START: tuple[float, ...] = (
    0.15477,
    1.0,
    0.461898,
    0.549308,
    0.749162,
    0.548838,
    0.766555,
    0.068214,
    0.47505,
    0.334848,
    0.230335,
    0.615438,
)


def lerp(u: float, lo: float, hi: float) -> float:
    """The point a fraction ``u`` of the way from ``lo`` to ``hi``."""
    return lo + float(u) * (hi - lo)


def arm_count(u: float, bounds: tuple[float, float]) -> int:
    """The arm count at unit coordinate ``u``: equal shares of [lo, hi] per count."""
    lo, hi = int(bounds[0]), int(bounds[1])
    return min(hi, lo + int(u * (hi - lo + 1)))


@dataclass(frozen=True)
class SpringFamily(ABC):
    """One design family of the search: its unit-cube coordinates (:attr:`dimensions`), the box
    of its directly sampled coordinates (``bounds``, mm / count / degrees) and how finely the
    search mesh resolves its narrowest feature (``mesh_divisions``: the mesh is at most that
    feature / divisions; <= 0 turns the cap off).

    An instance is one search box: :meth:`with_bounds` gives another."""

    #: Name in jobs, rows and JSON (the parameter class's ``family``).
    name: ClassVar[str]
    #: The geometry class of the family's designs.
    params_type: ClassVar[type[Design]]
    #: The unit-cube coordinates, in order (a search adds one for the solve thickness).
    dimensions: ClassVar[tuple[str, ...]]
    #: Keys of this family's box and divisions in a search's ``settings`` JSON.
    bounds_key: ClassVar[str]
    divisions_key: ClassVar[str]

    bounds: Bounds
    mesh_divisions: float

    def __post_init__(self) -> None:
        where = f"{type(self).__name__}.bounds"
        missing = set(self.default_bounds()) - set(self.bounds)
        if missing:
            raise InvalidSpringError(f"{where}: the {self.name} box lacks {sorted(missing)}")
        bad = [k for k, (lo, hi) in self.bounds.items() if hi < lo]
        if bad:
            raise InvalidSpringError(f"{where}: hi < lo for {sorted(bad)} ({self.name} box)")

    @classmethod
    @abstractmethod
    def default_bounds(cls) -> Bounds:
        """The family's registered search box."""

    def with_bounds(self, overrides: Bounds) -> SpringFamily:
        """This family with some box bounds replaced (names must be the family's)."""
        unknown = sorted(set(overrides) - set(self.bounds))
        if unknown:
            raise InvalidSpringError(
                f"{type(self).__name__}.bounds: {unknown} not in the {self.name} box "
                f"{sorted(self.bounds)}"
            )
        return replace(self, bounds={**self.bounds, **overrides})

    def with_divisions(self, mesh_divisions: float) -> SpringFamily:
        """This family with another mesh-division setting."""
        return replace(self, mesh_divisions=mesh_divisions)

    @abstractmethod
    def from_unit(
        self, u: Sequence[float], thickness_mm: float, max_outer_diameter_mm: float
    ) -> Design:
        """The (not yet validated) design at unit-cube point ``u`` (one coordinate per
        :attr:`dimensions`) on a ``thickness_mm`` plate, inside the outer-diameter envelope
        where the family's mapping uses it."""

    @abstractmethod
    def feature_mm(self, p: Design) -> float:
        """Size (mm) of ``p``'s narrowest unrefined feature, which the mesh must resolve."""

    def mesh_mm(self, p: Design, nominal_mm: float, factor: float = 1.0) -> float:
        """Mesh size for ``p``: ``nominal_mm``, at most :meth:`feature_mm` / (``factor`` ×
        ``mesh_divisions``); ``factor`` 2 is the verification mesh's."""
        return capped_mesh_mm(nominal_mm, self.feature_mm(p), factor * self.mesh_divisions)


def capped_mesh_mm(nominal_mm: float, feature_mm: float, divisions: float) -> float:
    """``nominal_mm``, but at most ``feature_mm / divisions`` (``divisions <= 0``: no cap)."""
    if divisions <= 0:
        return nominal_mm
    return min(nominal_mm, feature_mm / divisions)


@dataclass(frozen=True)
class HairpinFamily(SpringFamily):
    """Hairpin pair arms (:class:`SpringParams`): the U-turn slot (radius R_outer − d) is the
    feature the mesh must resolve, read up to 20 % low on a 1 mm mesh (docs/spring.md)."""

    name: ClassVar[str] = SpringParams.family
    params_type: ClassVar[type[Design]] = SpringParams
    dimensions: ClassVar[tuple[str, ...]] = HAIRPIN_DIMENSIONS
    bounds_key: ClassVar[str] = "bounds"
    divisions_key: ClassVar[str] = "slot_divisions"

    bounds: Bounds = field(default_factory=lambda: dict(HAIRPIN_BOUNDS))
    mesh_divisions: float = 3.0

    @classmethod
    def default_bounds(cls) -> Bounds:
        return HAIRPIN_BOUNDS

    def from_unit(
        self, u: Sequence[float], thickness_mm: float, max_outer_diameter_mm: float
    ) -> SpringParams:
        """R_outer and L are fractions of their valid ranges; the ring width stays the seed's;
        the envelope is not used (it is checked on the evaluated design)."""
        x = dict(zip(self.dimensions, u, strict=True))
        b = self.bounds
        p = SpringParams(
            d_mm=lerp(x["d_mm"], *b["d_mm"]),
            t_inner_mm=lerp(x["t_inner_mm"], *b["t_inner_mm"]),
            window_mm=lerp(x["window_mm"], *b["window_mm"]),
            bore_radius_mm=lerp(x["bore_radius_mm"], *b["bore_radius_mm"]),
            n_arms=arm_count(x["n_arms"], b["n_arms"]),
            fillet_mm=lerp(x["fillet_mm"], *b["fillet_mm"]),
            root_mm=lerp(x["root_mm"], *b["root_mm"]),
            thickness_mm=thickness_mm,
        )
        r_lo, r_hi = p.d_mm + p.fillet_mm, p.window_mm / 2.0 - 2.0 * p.fillet_mm
        p = p.with_(r_outer_mm=lerp(x["r_outer_fraction"], r_lo, max(r_lo, r_hi)))
        l_lo = p.root_mm + 2.0 * p.fillet_mm
        return p.with_(l_mm=lerp(x["l_fraction"], l_lo, max(l_lo, max_l_mm(p))))

    def feature_mm(self, p: Design) -> float:
        assert isinstance(p, SpringParams)
        return p.r_outer_mm - p.d_mm


def max_l_mm(p: SpringParams) -> float:
    """Longest L (mm) that keeps MIN_CLEARANCE_MM between neighbouring arms (may be negative)."""
    rm = p.mid_radius_mm
    reach = math.asin(min(1.0, p.r_outer_mm / rm))
    return rm * (2.0 * math.pi / p.n_arms - reach) - MIN_CLEARANCE_MM - 1e-6


@dataclass(frozen=True)
class SpiralFamily(SpringFamily):
    """Tapered spiral arms (:class:`SpiralParams`): the narrowest arm width is the feature the
    mesh must resolve."""

    name: ClassVar[str] = SpiralParams.family
    params_type: ClassVar[type[Design]] = SpiralParams
    dimensions: ClassVar[tuple[str, ...]] = SPIRAL_DIMENSIONS
    bounds_key: ClassVar[str] = "spiral_bounds"
    divisions_key: ClassVar[str] = "width_divisions"

    bounds: Bounds = field(default_factory=lambda: dict(SPIRAL_BOUNDS))
    mesh_divisions: float = 1.5

    @classmethod
    def default_bounds(cls) -> Bounds:
        return SPIRAL_BOUNDS

    def from_unit(
        self, u: Sequence[float], thickness_mm: float, max_outer_diameter_mm: float
    ) -> SpiralParams:
        """Root widths are ratios to the middle width; the window is a fraction of the radial
        room the envelope leaves after the bore and both rings."""
        x = dict(zip(self.dimensions, u, strict=True))
        b = self.bounds
        mid = lerp(x["mid_width_mm"], *b["mid_width_mm"])
        bore = lerp(x["bore_radius_mm"], *b["bore_radius_mm"])
        t_inner = lerp(x["t_inner_mm"], *b["t_inner_mm"])
        ring = lerp(x["ring_mm"], *b["ring_mm"])
        room = max_outer_diameter_mm / 2.0 - bore - t_inner - ring
        return SpiralParams(
            bore_radius_mm=bore,
            t_inner_mm=t_inner,
            window_mm=room * lerp(x["window_fraction"], *b["window_fraction"]),
            ring_mm=ring,
            n_arms=arm_count(x["n_arms"], b["n_arms"]),
            sweep_deg=lerp(x["sweep_deg"], *b["sweep_deg"]),
            root_width_mm=mid * lerp(x["root_ratio"], *b["root_ratio"]),
            outer_root_width_mm=mid * lerp(x["outer_root_ratio"], *b["outer_root_ratio"]),
            mid_width_mm=mid,
            taper_exponent=lerp(x["taper_exponent"], *b["taper_exponent"]),
            fillet_mm=lerp(x["fillet_mm"], *b["fillet_mm"]),
            thickness_mm=thickness_mm,
        )

    def feature_mm(self, p: Design) -> float:
        assert isinstance(p, SpiralParams)
        return min(p.mid_width_mm, p.root_width_mm, p.outer_root_width_mm)


HAIRPIN = HairpinFamily()
SPIRAL = SpiralFamily()
#: The families by name, with their registered boxes and mesh divisions.
FAMILIES: dict[str, SpringFamily] = {f.name: f for f in (HAIRPIN, SPIRAL)}


def get_family(name: str) -> SpringFamily:
    """The registered family ``name`` (an :class:`InvalidSpringError` names the choices)."""
    if name not in FAMILIES:
        raise InvalidSpringError(f"family: must be one of {sorted(FAMILIES)}, got {name!r}")
    return FAMILIES[name]


def design_mesh_mm(p: Design, nominal_mm: float, divisions: float) -> float:
    """Mesh size for ``p``: ``nominal_mm``, but at most its family's narrowest feature (the
    hairpin's U-turn slot radius, the spiral's narrowest arm width) / ``divisions``
    (``divisions <= 0`` turns this off)."""
    return capped_mesh_mm(nominal_mm, get_family(p.family).feature_mm(p), divisions)

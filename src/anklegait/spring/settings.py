"""What a spring search must meet and what it may spend: :class:`FeasibilityTargets` (the
criteria per spring), :class:`SearchBudget` (samples, meshes, seed, workers) and
:class:`FeasibilitySettings`, one search of one family (its box) under both.

Every field is validated on construction; a bad value raises :class:`InvalidSpringError`
whose message starts with ``Class.field``.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

from anklegait.parallel import BACKENDS
from anklegait.spring.criteria import (
    FATIGUE_CASES,
    TARGET_TOTAL_NM_PER_DEG,
    allowable_stress_mpa,
)
from anklegait.spring.families import FAMILIES, HAIRPIN, SpringFamily, get_family
from anklegait.spring.params import InvalidSpringError
from anklegait.spring.solve import DEFAULT_TORQUE_NM

#: Where a search's refinement may step from (:attr:`SearchBudget.refine_parents`).
REFINE_PARENTS = ("pareto", "lightest")


def _require(ok: bool, where: str, what: str, value: object) -> None:
    if not ok:
        raise InvalidSpringError(f"{where}: must be {what}, got {value!r}")


@dataclass(frozen=True)
class FeasibilityTargets:
    """The criteria one spring must meet (per spring: stiffness, torque, stress, fatigue,
    envelope) and the plates it may be built from."""

    #: Stiffness per spring (Nm/°) and its allowed relative miss on the built plate.
    target_k_nm_per_deg: float = 7.5
    stiffness_tolerance: float = 0.05
    #: Torque per spring (Nm).
    torque_nm: float = DEFAULT_TORQUE_NM
    #: Peak von Mises allowed at the target, as a fraction of yield (the seed's question).
    max_stress_fraction: float = 0.5
    #: Yield safety factor and Goodman load cases (10⁷ cycles) of the built plate.
    min_safety_factor: float = 1.5
    fatigue_cases: str = "both"
    #: Outer-diameter envelope (mm).
    max_outer_diameter_mm: float = 60.0
    #: Plates come in multiples of this (mm).
    plate_step_mm: float = 0.05
    #: Stiffness of the whole stack of springs (Nm/°).
    total_k_nm_per_deg: float = TARGET_TOTAL_NM_PER_DEG
    #: Thickest single plate (mm; a thicker spring is several plates) and the thinnest
    #: practical one (mm; designs below it are left out of the fronts).
    max_plate_mm: float = 6.0
    min_thickness_mm: float = 0.3
    #: Thickest whole spring (mm, all its plates) the housing takes, or None for no bound (the
    #: spring study's default). A design thicker than this at the target is left out of the
    #: fronts, the refinement and the verification, and its built plate fails ``meets_all``.
    max_spring_thickness_mm: float | None = None

    def __post_init__(self) -> None:
        where = "FeasibilityTargets."
        _require(
            self.fatigue_cases in FATIGUE_CASES,
            where + "fatigue_cases",
            f"one of {FATIGUE_CASES}",
            self.fatigue_cases,
        )
        positive = (
            "target_k_nm_per_deg",
            "torque_nm",
            "max_stress_fraction",
            "min_safety_factor",
            "max_outer_diameter_mm",
            "plate_step_mm",
            "total_k_nm_per_deg",
            "max_plate_mm",
        )
        for name in positive:
            _require(getattr(self, name) > 0, where + name, "> 0", getattr(self, name))
        for name in ("stiffness_tolerance", "min_thickness_mm"):
            _require(getattr(self, name) >= 0, where + name, ">= 0", getattr(self, name))
        top = self.max_spring_thickness_mm
        _require(
            top is None or top >= max(self.min_thickness_mm, self.plate_step_mm),
            where + "max_spring_thickness_mm",
            "None or >= min_thickness_mm and plate_step_mm",
            top,
        )

    def thickness_in_bounds(self, thickness_mm: float) -> bool:
        """Whether a spring of ``thickness_mm`` is neither thinner than ``min_thickness_mm``
        nor thicker than ``max_spring_thickness_mm`` (when set)."""
        top = self.max_spring_thickness_mm
        return bool(thickness_mm >= self.min_thickness_mm and (top is None or thickness_mm <= top))

    @property
    def allowable_mpa(self) -> float:
        """Highest peak von Mises (MPa) that meets the safety factor and the fatigue cases."""
        return allowable_stress_mpa(self.min_safety_factor, self.fatigue_cases)

    @property
    def target_rotation_deg(self) -> float:
        """Rotation (°) of a spring at the target stiffness under the torque."""
        return self.torque_nm / self.target_k_nm_per_deg


@dataclass(frozen=True)
class SearchBudget:
    """How much a search evaluates and how: samples, refinement and verification counts, the
    seed, the search and verification meshes (mm), the solve thickness and the workers."""

    #: Latin-hypercube designs, local-refinement designs, designs verified on the fine mesh.
    n_samples: int = 32
    n_refine: int = 16
    n_verify: int = 4
    #: Seed of the sampling (the refinement uses ``seed + 1``).
    seed: int = 0
    #: Nominal search and verification mesh sizes (mm; capped per design by its family).
    mesh_mm: float = 1.0
    verify_mesh_mm: float = 0.35
    #: Range (mm) of the plate thickness shapes are solved at (scaled away afterwards).
    sample_thickness_mm: tuple[float, float] = (1.0, 3.0)
    backend: str = "process"
    workers: int | None = None
    #: Extra unit-cube points (with the thickness coordinate) evaluated beside the LHS ones,
    #: e.g. a design an earlier, larger search found (``designs[i]["unit"]``).
    start_units: tuple[tuple[float, ...], ...] = ()
    #: Where the refinement steps from: ``"pareto"`` (the stress-mass and stress-diameter
    #: fronts) or ``"lightest"`` (the lightest designs meeting every criterion, the fronts when
    #: none does), in ``refine_rounds`` rounds of ``n_refine / refine_rounds`` designs, each
    #: around the best so far with half the previous step.
    refine_parents: str = "pareto"
    refine_rounds: int = 1

    def __post_init__(self) -> None:
        where = "SearchBudget."
        _require(
            self.refine_parents in REFINE_PARENTS,
            where + "refine_parents",
            f"one of {REFINE_PARENTS}",
            self.refine_parents,
        )
        _require(self.refine_rounds >= 1, where + "refine_rounds", ">= 1", self.refine_rounds)
        _require(self.n_samples >= 1, where + "n_samples", ">= 1", self.n_samples)
        for name in ("n_refine", "n_verify"):
            _require(getattr(self, name) >= 0, where + name, ">= 0", getattr(self, name))
        for name in ("mesh_mm", "verify_mesh_mm"):
            _require(getattr(self, name) > 0, where + name, "> 0", getattr(self, name))
        lo, hi = self.sample_thickness_mm
        _require(0 < lo <= hi, where + "sample_thickness_mm", "0 < lo <= hi", (lo, hi))
        _require(self.backend in BACKENDS, where + "backend", f"one of {BACKENDS}", self.backend)
        _require(self.workers is None or self.workers >= 1, where + "workers", ">= 1", self.workers)


@dataclass(frozen=True)
class FeasibilitySettings:
    """One seeded search: a family (with its box and mesh divisions), the targets each design
    is judged by and the budget."""

    family: SpringFamily = HAIRPIN
    targets: FeasibilityTargets = field(default_factory=FeasibilityTargets)
    budget: SearchBudget = field(default_factory=SearchBudget)

    def __post_init__(self) -> None:
        width = len(self.dimensions) + 1
        if any(len(u) != width for u in self.budget.start_units):
            raise InvalidSpringError(
                f"SearchBudget.start_units: need {width} coordinates each for the "
                f"{self.family.name} family"
            )

    @property
    def dimensions(self) -> tuple[str, ...]:
        """The unit-cube coordinates of the family (a last one sets the solve thickness)."""
        return self.family.dimensions

    def to_json(self) -> dict[str, Any]:
        """The flat ``settings`` object of a search JSON: the family's name, every target and
        budget field, the box and divisions of each registered family (this search's for its
        own family) under their keys, and the coordinate names."""
        boxes = {k: v for name in FAMILIES for k, v in _family_json(self.family_for(name)).items()}
        return {
            "family": self.family.name,
            **asdict(self.targets),
            **asdict(self.budget),
            **boxes,
            "dimensions": list(self.dimensions),
        }

    def family_for(self, name: str) -> SpringFamily:
        """The family ``name`` as this search has it: its own family (box, divisions) or, for
        another family (e.g. the seed's hairpin beside a spiral search), the registered one."""
        return self.family if name == self.family.name else get_family(name)


def _family_json(f: SpringFamily) -> dict[str, Any]:
    return {f.divisions_key: f.mesh_divisions, f.bounds_key: dict(f.bounds)}

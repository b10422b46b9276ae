"""The demo's spring stage: the control design's mesh convergence, the seed's study (reduced
unless ``--full``) and the chosen design's stress field, through :mod:`anklegait.spring`.

Rendered by :func:`anklegait.report.sections.spring.add_spring_design_section`; the reduced
study is also ``anklegait spring study --reduced`` and ``benchmarks/bench_spring.py``'s.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

from anklegait.demo._settings import DemoSettingsError
from anklegait.spring.families import KNOWN_SPIRAL_START, SPIRAL
from anklegait.spring.settings import FeasibilitySettings, SearchBudget
from anklegait.spring.study import (
    SINGLE_FACTOR_LEVELS,
    SOLID_LAYERS,
    SOLID_MESH_MM,
    StudyResult,
    StudySettings,
)

if TYPE_CHECKING:
    from anklegait.spring.solve import Solution


@dataclass(frozen=True)
class SpringSettings:
    """What the demo's spring study runs.

    Reduced (the default): the study mesh is coarser than the default away from the roots (the
    root fillets keep their 0.1 mm refinement), so stiffness is unchanged to < 0.1 % and
    stress to ~2 %; ``levels`` middle levels of each single factor; a spiral search of
    ``search`` = (LHS designs, refinement designs, verified designs) started at ``start``, the
    best spiral design known (it evaluates and verifies everything afresh; docs/spring.md),
    verified on ``verify_mesh_mm`` with ``width_divisions`` across an arm; the 3-D check on
    the full study's ``solid_mesh_mm`` / ``solid_layers`` (``study.SOLID_MESH_MM``,
    ``SOLID_LAYERS``: one layer read the plane-stress error high, +6.2 % peak stress against
    +3.85 % with two, and made the demo's choice disagree with the full study's).
    ``full``: the whole study (:class:`StudySettings` defaults); the reduced fields then only
    set the convergence meshes.
    """

    full: bool = False
    convergence_sizes_mm: tuple[float, ...] = (1.6, 1.0)
    mesh_mm: float = 1.0
    levels: int = 3
    search: tuple[int, int, int] = (6, 4, 2)
    verify_mesh_mm: float = 0.35
    width_divisions: float = 1.5
    solid_mesh_mm: float = SOLID_MESH_MM
    solid_layers: int = SOLID_LAYERS
    start: tuple[float, ...] = KNOWN_SPIRAL_START

    def __post_init__(self) -> None:
        if not self.convergence_sizes_mm or min(self.convergence_sizes_mm) <= 0:
            raise DemoSettingsError(
                f"convergence_sizes_mm must be positive, got {self.convergence_sizes_mm}"
            )
        for name in ("mesh_mm", "verify_mesh_mm", "width_divisions", "solid_mesh_mm"):
            if getattr(self, name) <= 0:
                raise DemoSettingsError(f"{name} must be > 0, got {getattr(self, name)}")
        fewest = min(len(lv) for lv in SINGLE_FACTOR_LEVELS.values())
        if not 1 <= self.levels <= fewest:
            raise DemoSettingsError(f"levels must be in 1..{fewest}, got {self.levels}")
        n, refine, verify = self.search
        if n < 1 or refine < 0 or verify < 1:
            raise DemoSettingsError(
                f"search needs >= 1 sample, >= 0 refinements, >= 1 verified: {self.search}"
            )
        if self.solid_layers < 1:
            raise DemoSettingsError(f"solid_layers must be >= 1, got {self.solid_layers}")

    @classmethod
    def preset(cls, *, full: bool = False, tiny: bool = False) -> SpringSettings:
        """The reduced study, or the full one with ``full`` (``tiny`` changes nothing: the
        reduced study is the smallest that still chooses the full study's design)."""
        return cls(full=full)

    def study_settings(self, backend: str = "process") -> StudySettings:
        """The :class:`StudySettings` of this study on ``backend``."""
        if self.full:
            return StudySettings(backend=backend)
        n, refine, verify = self.search
        budget = SearchBudget(
            n_samples=n,
            n_refine=refine,
            n_verify=verify,
            start_units=(self.start,),
            verify_mesh_mm=self.verify_mesh_mm,
        )
        search = FeasibilitySettings(SPIRAL.with_divisions(self.width_divisions), budget=budget)
        levels = {
            f: lv[(len(lv) - self.levels) // 2 :][: self.levels]
            for f, lv in SINGLE_FACTOR_LEVELS.items()
        }
        return StudySettings(
            mesh_mm=self.mesh_mm,
            backend=backend,
            single_levels=levels,
            searches=(search,),
            solid_mesh_mm=self.solid_mesh_mm,
            solid_layers=self.solid_layers,
        )


@dataclass(frozen=True)
class SpringResult:
    """The stage's results: the study (``demo_seconds`` set), the control design's mesh
    convergence rows and the size where it converged, and the chosen design's FEA solution
    (None when no design was chosen)."""

    settings: SpringSettings
    study: StudyResult
    convergence: list[dict[str, Any]]
    converged_mm: float
    chosen_solution: Solution | None = None


def run_spring(settings: SpringSettings, workdir: Path, backend: str = "process") -> SpringResult:
    """Converge the control design, run the study, solve the chosen design once more for its
    stress map; write ``workdir/study.json``."""
    from anklegait.spring.convergence import converged_size, convergence_table
    from anklegait.spring.params import CONTROL
    from anklegait.spring.report import write_study_json
    from anklegait.spring.solve import design_from_dict, evaluate
    from anklegait.spring.study import run_study

    t0 = time.perf_counter()
    workdir.mkdir(parents=True, exist_ok=True)
    rows = convergence_table(CONTROL, settings.convergence_sizes_mm)
    res = run_study(settings.study_settings(backend))
    ch = res.chosen
    sol = evaluate(design_from_dict(ch["params"], ch["family"]), ch["mesh_mm"]) if ch else None
    res = replace(res, demo_seconds=time.perf_counter() - t0)
    write_study_json(res, workdir)
    return SpringResult(settings, res, rows, converged_size(rows), sol)

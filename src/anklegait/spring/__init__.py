"""Parametric FEA of the SEA's planar torsional spring (seed paper §II.C, §IV.A).

Two geometry families (hairpin pair arms: :mod:`.params`, :mod:`.geometry`; tapered spiral
arms: :mod:`.spiral`), gmsh meshing (:mod:`.mesh`), scikit-fem P2 plane-stress solve
(:mod:`.solve`, with the one evaluation job), a 3-D solid check (:mod:`.solid`), mesh
convergence (:mod:`.convergence`), design criteria (:mod:`.criteria`), the seeded search
(the families it samples: :mod:`.families`; its targets and budget: :mod:`.settings`; the
thickness-scaling law: :mod:`.scaling`; sampling to Pareto fronts: :mod:`.search`) and the
design study (:mod:`.study`). A third family, the hollow torsion bar with splined heads, is
solved by exact axisymmetric FEA (:mod:`.torsion`) and sized to a stiffness and an allowed
stress (:mod:`.torsion_sizing`). gmsh and scikit-fem come with the ``spring`` extra. Report
tables live in :mod:`anklegait.report.sections.spring`.
"""

from anklegait.spring.material import MARAGING_300, Material
from anklegait.spring.params import CONTROL, SEED_TABLE3, InvalidSpringError, SpringParams
from anklegait.spring.spiral import SPIRAL_EXAMPLE, SpiralParams

__all__ = [
    "CONTROL",
    "MARAGING_300",
    "SEED_TABLE3",
    "SPIRAL_EXAMPLE",
    "InvalidSpringError",
    "Material",
    "SpiralParams",
    "SpringParams",
]

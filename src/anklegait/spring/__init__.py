"""Parametric FEA of the SEA's planar torsional spring (seed paper §II.C, §IV.A).

Geometry (:mod:`.params`, :mod:`.geometry`), gmsh meshing (:mod:`.mesh`), scikit-fem P2
plane-stress solve (:mod:`.solve`), mesh convergence (:mod:`.convergence`) and the seed's
design study (:mod:`.study`). gmsh and scikit-fem come with the ``spring`` extra.
"""

from anklegait.spring.material import MARAGING_300, Material
from anklegait.spring.params import CONTROL, SEED_TABLE3, InvalidSpringError, SpringParams

__all__ = [
    "CONTROL",
    "MARAGING_300",
    "SEED_TABLE3",
    "InvalidSpringError",
    "Material",
    "SpringParams",
]

"""anklegait: software for a powered ankle prosthesis with a series elastic actuator.

Sub-packages, in dependency order (each imports only those before it):

- ``anklegait.data``    trials, datasets, OpenSim/C3D importers, the synthetic cohort
- ``anklegait.models``  gait recognition (phase, speed → ankle angle, velocity), evaluation
- ``anklegait.spring``  FEA design study of the SEA's planar torsional spring (stands alone)
- ``anklegait.report``  the HTML report that ``anklegait demo`` writes
"""

__version__ = "0.1.0"

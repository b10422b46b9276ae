"""anklegait: software for a powered ankle prosthesis with a series elastic actuator.

Sub-packages, in dependency order (each imports only those before it):

- ``anklegait.data``    trials, datasets, OpenSim/C3D importers, the synthetic cohort
- ``anklegait.streaming``  torch-free causal pieces shared by evaluation and the device
- ``anklegait.models``  gait recognition (phase, speed → ankle angle, velocity): estimators
- ``anklegait.evaluation``  metrics, cross-validation, the strict protocol (beside models)
- ``anklegait.runtime``  the torch-free real-time estimator and its generated C
- ``anklegait.spring``  FEA design study of the SEA's planar torsional spring (stands alone)
- ``anklegait.report``  the HTML report that ``anklegait demo`` writes
"""

__version__ = "0.1.0"

"""The synthetic cohort: a speed-parameterised gait template, variation, forward kinematics
and the virtual IMU, calibrated on real recordings (see ``docs/synthetic-cohort.md``)."""

from anklegait.data.synth.cohort import (
    DEFAULT_STRIDES_PER_TRIAL,
    synthesize_cohort,
)
from anklegait.data.synth.profiles import DEFAULT_RAMPS, DEFAULT_SPEEDS, SpeedProfile
from anklegait.data.synth.template import GaitTemplate, RegimeTemplate, load_template
from anklegait.data.synth.variation import VariationModel

__all__ = [
    "DEFAULT_RAMPS",
    "DEFAULT_SPEEDS",
    "DEFAULT_STRIDES_PER_TRIAL",
    "GaitTemplate",
    "RegimeTemplate",
    "SpeedProfile",
    "VariationModel",
    "load_template",
    "synthesize_cohort",
]

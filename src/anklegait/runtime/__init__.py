"""Real-time gait recognition without torch: a fitted network run one IMU sample at a time.

:class:`RuntimeModel` (``runtime.spec``) is the torch-free description of a trained model
that every back end executes; :class:`StreamingEstimator` (``runtime.stream``) runs it per
sample with the post-filter (``runtime.filter``) and health (``runtime.health``). Importing
this package never imports torch (``docs/runtime.md``).
"""

from anklegait.runtime.filter import FilterParams, PostFilter, PostFilterFit
from anklegait.runtime.health import Health, MotionLimits, SampleFlag, SensorLimits
from anklegait.runtime.spec import Dense, RuntimeModel, RuntimeModelError, load_runtime_model
from anklegait.runtime.stream import Estimate, StreamingEstimator

__all__ = [
    "Dense",
    "Estimate",
    "FilterParams",
    "Health",
    "MotionLimits",
    "PostFilter",
    "PostFilterFit",
    "RuntimeModel",
    "RuntimeModelError",
    "SampleFlag",
    "SensorLimits",
    "StreamingEstimator",
    "load_runtime_model",
]

"""Real-time gait recognition without torch: a fitted network run one IMU sample at a time.

:class:`RuntimeModel` (``runtime.spec``) is the torch-free description of a trained model
that every back end executes. Importing this package never imports torch.
"""

from anklegait.runtime.spec import Dense, RuntimeModel, RuntimeModelError, load_runtime_model

__all__ = ["Dense", "RuntimeModel", "RuntimeModelError", "load_runtime_model"]

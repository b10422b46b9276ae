"""Phase differences on the gait-phase circle (module-level, imports only numpy).

0 % and 100 % of the gait phase are the same instant, so a difference of two phases is
taken on the circle. The baselines' phase maps (``models.baselines._common``) and the error
metrics (``evaluation.metrics``) both need it; ``evaluation`` sits beside ``models`` and
neither imports the other's internals for it, so it lives here, below both.
"""

from __future__ import annotations

import numpy as np


def wrap_phase_error_pct(error_pct: np.ndarray) -> np.ndarray:
    """Wrap a phase difference (percentage points) into ``[-50, 50)``."""
    return np.mod(np.asarray(error_pct, dtype=float) + 50.0, 100.0) - 50.0

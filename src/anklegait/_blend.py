"""The walk-run blend of a two-regime gait description (module-level, imports only numpy).

The synthetic gait template (:mod:`anklegait.data.synth.template`) and the prosthesis' ankle
load (:mod:`anklegait.sim.ankle_load`) both describe walking and running separately and blend
them across a narrow speed band; ``sim`` stands alone, so the blend lives here, below both.
"""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]


def run_weight(
    speed_mps: ArrayLike, transition_speed_mps: float, transition_width_mps: float
) -> tuple[Array, Array]:
    """Run weight (0 walking, 1 running; a smoothstep across the band of width
    ``transition_width_mps`` m/s centred on ``transition_speed_mps``) and its derivative
    with respect to speed (per m/s)."""
    lo = transition_speed_mps - 0.5 * transition_width_mps
    x = np.clip((np.asarray(speed_mps, dtype=float) - lo) / transition_width_mps, 0.0, 1.0)
    return np.asarray(x * x * (3.0 - 2.0 * x)), np.asarray(
        6.0 * x * (1.0 - x) / transition_width_mps
    )


class Blend(Protocol):
    """What :func:`check_blend` reads: two named regimes and the transition band."""

    @property
    def source(self) -> dict[str, Any]: ...
    @property
    def walk(self) -> Any: ...
    @property
    def run(self) -> Any: ...
    @property
    def transition_speed_mps(self) -> float: ...
    @property
    def transition_width_mps(self) -> float: ...


def check_blend(blend: Blend, error: type[Exception], what: str) -> None:
    """Raise ``error`` (its message starting with ``what``) unless the regimes are named
    ``walk`` and ``run`` and the transition lies in 0.5-3.5 m/s with a positive width."""
    names = (blend.walk.name, blend.run.name)
    if names != ("walk", "run"):
        raise error(f"{what}: regimes must be named 'walk' and 'run', got {names}")
    if not (0.5 <= blend.transition_speed_mps <= 3.5 and blend.transition_width_mps > 0):
        raise error(f"{what}: transition speed must be 0.5-3.5 m/s, width > 0")


def blend_fields(blend: Blend) -> dict[str, Any]:
    """The JSON fields every blend shares: the transition band, the source and both regimes
    (each regime's own ``to_dict()``)."""
    return {
        "transition_speed_mps": blend.transition_speed_mps,
        "transition_width_mps": blend.transition_width_mps,
        "source": blend.source,
        "walk": blend.walk.to_dict(),
        "run": blend.run.to_dict(),
    }


def regime_fields(regime: Any) -> dict[str, Any]:
    """The JSON fields every regime shares: its name and speed range (m/s)."""
    return {
        "name": regime.name,
        "speed_min_mps": regime.speed_min_mps,
        "speed_max_mps": regime.speed_max_mps,
    }

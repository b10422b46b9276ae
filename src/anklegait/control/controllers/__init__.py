"""The controllers of the prosthesis' loop, by the names ``simulate`` and ``run`` take.

* ``pid``: the seed's position PID (:class:`Pid`).
* ``pid-ff``: PID + model feed-forward + reference preview + governor
  (:class:`PidFeedForward`).
* ``cascade``: SEA torque loop on the spring deflection inside a position loop, with a
  disturbance observer (:class:`Cascade`).
* ``impedance``: phase-indexed impedance (:class:`Impedance`).
"""

from __future__ import annotations

import functools

from anklegait.control.controllers.base import (
    Controller,
    ControllerError,
    LoopContext,
    LoopPlan,
)
from anklegait.control.controllers.cascade import Cascade
from anklegait.control.controllers.impedance import Impedance
from anklegait.control.controllers.pid import Pid, PidFeedForward
from anklegait.sim.components import Prosthesis

CONTROLLERS: dict[str, type[Controller]] = {
    "pid": Pid,
    "pid-ff": PidFeedForward,
    "cascade": Cascade,
    "impedance": Impedance,
}


def make_controller(name: str) -> Controller:
    """A controller with its default parameters, by name."""
    try:
        return CONTROLLERS[name]()
    except KeyError:
        raise ControllerError(
            f"controller: unknown {name!r}; choose one of {', '.join(CONTROLLERS)}"
        ) from None


@functools.lru_cache(maxsize=64)
def fitted(
    name: str,
    p: Prosthesis,
    body_mass_kg: float = 75.0,
    feedback: str = "output",
    fit_model: str | None = None,
    inertial: str = "template",
) -> Controller:
    """The controller ``name`` fitted to drive train ``p`` and a wearer of ``body_mass_kg``
    (``feedback``: the SEA position loop's, for the controllers that take one; ``fit_model``:
    the trained model whose estimates the optimised gains are fitted on, None = the label
    replay, for the controllers that optimise gains; ``inertial``: the inertial
    feed-forward's source, for the controllers that have one); cached per process (the fit is
    deterministic), so the field test and the hardware loop share it."""
    ctrl = make_controller(name)
    params = ctrl.get_params()
    if "feedback" in params:
        ctrl.set_params(feedback=feedback)
    if "fit_model" in params:
        ctrl.set_params(fit_model=fit_model)
    if "inertial" in params:
        ctrl.set_params(inertial=inertial)
    elif inertial != "template":
        raise ControllerError(f"{name}: has no inertial feed-forward (inertial={inertial!r})")
    return ctrl.fit(p, body_mass_kg=body_mass_kg)


__all__ = [
    "CONTROLLERS",
    "Cascade",
    "Controller",
    "ControllerError",
    "Impedance",
    "LoopContext",
    "LoopPlan",
    "Pid",
    "PidFeedForward",
    "fitted",
    "make_controller",
]

"""Controllers that command torque: the SEA cascade and phase-indexed impedance.

Both run the kernel's torque law (:data:`~anklegait.control.kernel.LAW_TORQUE`):
``τ = τ_ff + K·(θ_ref − θ) + B·(ω_ref − ω) [− d̂]``; with the SEA the torque is realised by an
inner loop on the spring deflection (the PID of :mod:`anklegait.control.tuning` tuned on the
motor side, ``feedback="motor"``), rigid by the current ``τ/(k_t·N)``. Feed-forward ``τ_ff``:
the model's stance moment and the inertia of what the torque moves; the motor side's inertia
and friction go in as current. Outer gains by :mod:`.optimise`.
"""

from __future__ import annotations

from typing import Self

import numpy as np
from numpy.typing import NDArray

from anklegait.control.controllers.base import Controller, LoopContext, LoopPlan
from anklegait.control.controllers.learned import LearnedInertia
from anklegait.control.controllers.optimise import Optimisation, optimise_gains
from anklegait.control.controllers.plans import (
    References,
    driver_latency_s,
    friction_nm,
    lowpass_alpha,
    references,
    torque_per_amp_nm,
)
from anklegait.control.kernel import (
    AUX_COLUMNS,
    DAMPING,
    EXT_MODEL,
    I_FF,
    LAW_TORQUE,
    STIFFNESS,
    TAU_FF,
)
from anklegait.control.servo import LoopLaw
from anklegait.control.tuning import Tuning, tuned
from anklegait.sim.components import Prosthesis

Array = NDArray[np.float64]


class TorqueController(Controller):
    """Shared fit/plan of the torque-law controllers; subclasses give the gain vector."""

    def __init__(
        self, *, optimise: bool = True, max_evaluations: int = 60, preview: bool = True,
        governor: bool = True, fit_model: str | None = None, inertial: str = "template",
        learning: LearnedInertia = LearnedInertia(),
    ) -> None:  # fmt: skip
        self.optimise = optimise
        self.max_evaluations = max_evaluations
        self.preview = preview
        self.governor = governor
        #: None: the gains are fitted on the label replay against the biological angle; a
        #: trained model ("default" = the shipped one): on that network's causal estimates
        #: of the training trials, against the reference it gives (:mod:`.optimise`).
        self.fit_model = fit_model
        #: The inertial feed-forward's acceleration: "template" (the load model's at the
        #: estimated phase) or "learned" (the reference's past strides, :mod:`.learned`,
        #: with ``learning``'s parameters); the gains are fitted with the same.
        self.inertial = inertial
        self.learning = learning

    # -- the gain vector (positive numbers, optimised on their logarithm) --
    def start_gains(self, p: Prosthesis) -> Array:
        """The criterion's start for the gain vector."""
        raise NotImplementedError

    def per_period_gains(self, refs: References, ctx: LoopContext) -> tuple[Array, Array]:
        """Stiffness (Nm/rad) and damping (Nm·s/rad) per driver period."""
        raise NotImplementedError

    def dob_cutoff_hz(self) -> float:
        """Cutoff of the disturbance observer (0 = none)."""
        return 0.0

    def _set(self, p: Prosthesis, gains: Array) -> Self:
        self.prosthesis_ = p
        self.inner_tuning_: Tuning = tuned(p, "motor")
        self.gains_ = np.asarray(gains, dtype=np.float64)
        return self

    def fit(self, prosthesis: Prosthesis, *, body_mass_kg: float = 75.0) -> Self:
        """Start from the criterion; optimise over training strides when ``optimise``."""
        x0 = self.start_gains(prosthesis)
        self.optimisation_: Optimisation | None = None
        if not self.optimise:
            return self._set(prosthesis, x0)
        self.optimisation_ = _optimised(self, prosthesis, body_mass_kg, tuple(x0))
        return self._set(prosthesis, np.asarray(self.optimisation_.gains))

    def plan(self, ctx: LoopContext) -> LoopPlan:
        """Torque-law arrays for one run."""
        self._require_fitted(ctx)
        p = ctx.prosthesis
        lead = ctx.latency_s + driver_latency_s(ctx) if self.preview else 0.0
        refs = references(ctx, lead, governed=self.governor, inertial=self.inertial,
                          learning=self.learning)  # fmt: skip
        k, b = self.per_period_gains(refs, ctx)
        acc, vel, load = refs.acceleration_rad_s2, refs.velocity_rad_s, refs.load_nm
        aux = np.zeros((ctx.n_driver, AUX_COLUMNS))
        kn = torque_per_amp_nm(p)
        if p.spring.rigid:
            j = p.reflected_inertia_kg_m2 + p.ankle_side_inertia_kg_m2
            aux[:, TAU_FF] = -load + j * acc + friction_nm(p, vel, load, motor_side=False)
        else:
            aux[:, TAU_FF] = -load + p.ankle_side_inertia_kg_m2 * acc
            motor = p.reflected_inertia_kg_m2 * acc + friction_nm(p, vel, load, motor_side=True)
            aux[:, I_FF] = motor / kn
        aux[:, STIFFNESS], aux[:, DAMPING], aux[:, EXT_MODEL] = k, b, load
        cut = self.dob_cutoff_hz()
        dob = lowpass_alpha(cut, ctx.driver_rate_hz) if cut > 0 and not p.spring.rigid else 0.0
        gains = self.inner_tuning_.gains if not p.spring.rigid else tuned(p).gains
        return LoopPlan(gains, "motor", refs.frames, LoopLaw(aux, LAW_TORQUE, dob), refs.scale)


def _optimised(
    ctrl: TorqueController, p: Prosthesis, body_mass_kg: float, x0: tuple[float, ...]
) -> Optimisation:
    key = (type(ctrl), tuple(sorted(ctrl.get_params().items())), p, body_mass_kg, x0)
    hit = _CACHE.get(key)
    if hit is None:
        proto = ctrl.clone()
        proto.optimise = False

        def build(x: Array) -> Controller:
            return proto._set(p, x)

        hit = optimise_gains(build, np.asarray(x0), p, body_mass_kg, ctrl.max_evaluations,
                             model=ctrl.fit_model)  # fmt: skip
        _CACHE[key] = hit
    return hit


_CACHE: dict[object, Optimisation] = {}

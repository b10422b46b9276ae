"""The seed's position PID, and the PID with model feed-forward and reference preview."""

from __future__ import annotations

from typing import Self

import numpy as np

from anklegait.control.controllers.base import Controller, LoopContext, LoopPlan
from anklegait.control.controllers.learned import LearnedInertia
from anklegait.control.controllers.plans import (
    driver_latency_s,
    friction_nm,
    references,
    torque_per_amp_nm,
)
from anklegait.control.kernel import AUX_COLUMNS, I_FF, LAW_POSITION
from anklegait.control.servo import LoopLaw
from anklegait.control.tuning import Tuning, tuned
from anklegait.sim.components import Prosthesis


class Pid(Controller):
    """The seed's low level: the driver's position PID on the ankle angle, gains by the
    stated criterion of :mod:`anklegait.control.tuning` (the highest crossover with phase
    margin ≥ 50° and gain margin ≥ 6 dB). ``feedback`` (SEA): "output" or "motor"."""

    name = "pid"

    def __init__(self, *, feedback: str = "output") -> None:
        self.feedback = feedback

    def fit(self, prosthesis: Prosthesis, *, body_mass_kg: float = 75.0) -> Self:
        """Tune the PID for ``prosthesis`` (the criterion does not depend on the wearer)."""
        self.tuning_: Tuning = tuned(prosthesis, self.feedback)
        self.prosthesis_ = prosthesis
        return self

    def plan(self, ctx: LoopContext) -> LoopPlan:
        """The estimates through the middle level, nothing else."""
        self._require_fitted(ctx)
        refs = references(ctx, 0.0, governed=False)
        return LoopPlan(self.tuning_.gains, self.feedback, refs.frames, None, refs.scale)


class PidFeedForward(Pid):
    """The PID plus model feed-forward and a reference preview.

    Feed-forward current: ``(−τ_load + J·α + friction) / (k_t·N)`` with the stance moment
    ``τ_load`` and the acceleration ``α`` of the load model at the estimated phase and speed,
    ``J`` the reflected plus ankle-side inertia, the drive train's friction at the reference
    velocity. Preview: the reference and the feed-forward are taken ``latency`` ahead, the
    estimator's stated latency plus the driver's 1.5 periods. The governor
    (:mod:`anklegait.control.governor`) keeps the reference inside the envelope.
    ``inertial``: ``α`` from the load model's template ("template") or learned from the
    reference's past strides ("learned", :mod:`.learned`, parameters ``learning``).
    """

    name = "pid-ff"

    def __init__(
        self, *, feedback: str = "output", preview: bool = True, governor: bool = True,
        inertial: str = "template", learning: LearnedInertia = LearnedInertia(),
    ) -> None:  # fmt: skip
        self.feedback = feedback
        self.preview = preview
        self.governor = governor
        self.inertial = inertial
        self.learning = learning

    def plan(self, ctx: LoopContext) -> LoopPlan:
        """References ahead by the loop's latency, the model's current feed-forward."""
        self._require_fitted(ctx)
        p = ctx.prosthesis
        lead = ctx.latency_s + driver_latency_s(ctx) if self.preview else 0.0
        refs = references(ctx, lead, governed=self.governor, inertial=self.inertial,
                          learning=self.learning)  # fmt: skip
        j = p.reflected_inertia_kg_m2 + p.ankle_side_inertia_kg_m2
        tau = (-refs.load_nm + j * refs.acceleration_rad_s2
               + friction_nm(p, refs.velocity_rad_s, refs.load_nm, motor_side=False))  # fmt: skip
        aux = np.zeros((ctx.n_driver, AUX_COLUMNS))
        aux[:, I_FF] = tau / torque_per_amp_nm(p)
        law = LoopLaw(aux, law=LAW_POSITION)
        return LoopPlan(self.tuning_.gains, self.feedback, refs.frames, law, refs.scale)

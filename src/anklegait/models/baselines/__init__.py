"""Baselines a user would otherwise pick, as :class:`~anklegait.models.base.GaitEstimator`\\ s
(see ``docs/baselines.md``)."""

from __future__ import annotations

from anklegait.models.base import BaseEstimator
from anklegait.models.baselines.adaptive_oscillator import AdaptiveOscillatorEstimator
from anklegait.models.baselines.cadence_speed import CadenceSpeedEstimator
from anklegait.models.baselines.phase_portrait import PhasePortraitEstimator
from anklegait.models.baselines.state_machine import StateMachineEstimator
from anklegait.models.baselines.time_based import TimeBasedEstimator

__all__ = [
    "AdaptiveOscillatorEstimator",
    "CadenceSpeedEstimator",
    "PhasePortraitEstimator",
    "StateMachineEstimator",
    "TimeBasedEstimator",
]


def default_baselines() -> dict[str, BaseEstimator]:
    """The baselines of the comparison table, by display name (fresh, unfitted)."""
    return {
        "phase portrait": PhasePortraitEstimator(),
        "time-based (heel strike)": TimeBasedEstimator(),
        "stance/swing state machine": StateMachineEstimator(),
        "adaptive oscillator": AdaptiveOscillatorEstimator(),
        "speed from cadence": CadenceSpeedEstimator(),
        "speed from cadence x excursion": CadenceSpeedEstimator(features="cadence_range"),
    }

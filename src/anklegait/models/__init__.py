"""Gait recognition: estimators from the shank IMU signals to phase, speed and the ankle.

The public API is importable from here; names load lazily (PEP 562), so
``import anklegait.models`` and the baselines and the oracle do not import torch: only a
network name (``NetworkEstimator``, ``NetConfig``, ``load_model``, ...) does; without torch
(the ``train`` extra) such a name raises ``MissingExtraError`` naming ``pip install
'anklegait[train]'``. The fine-tuning function is ``anklegait.models.personalize.personalize``
(its module has the same name, so it is not re-exported here). Cross-validation, metrics
and the strict protocol are :mod:`anklegait.evaluation`; the torch-free causal pieces the
runtime shares (windows, smoother, event timer) are :mod:`anklegait.streaming`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from anklegait._extras import lazy_export

#: Public name -> the module that defines it.
_EXPORTS: dict[str, str] = {
    # the contract
    "BaseEstimator": "anklegait.models.base",
    "GaitEstimator": "anklegait.models.base",
    "OutOfRangeWarning": "anklegait.models.base",
    # networks (torch)
    "NetworkEstimator": "anklegait.models.estimator",
    "NetConfig": "anklegait.models.networks",
    "OURS": "anklegait.models.networks",
    "PAPER": "anklegait.models.networks",
    "default_config": "anklegait.models.networks",
    "load_model": "anklegait.models.io",
    "save_model": "anklegait.models.io",
    "ModelFormatError": "anklegait.models.io",
    "PersonalizeConfig": "anklegait.models.personalize",
    "ARCHS": "anklegait.models.archs",
    "DEFAULT_ARCH": "anklegait.models.archs",
    # baselines and the oracle
    "AdaptiveOscillatorEstimator": "anklegait.models.baselines",
    "CadenceSpeedEstimator": "anklegait.models.baselines",
    "PhasePortraitEstimator": "anklegait.models.baselines",
    "StateMachineEstimator": "anklegait.models.baselines",
    "TimeBasedEstimator": "anklegait.models.baselines",
    "default_baselines": "anklegait.models.baselines",
    "OracleEstimator": "anklegait.models.oracle",
}

__all__ = [
    "ARCHS",
    "DEFAULT_ARCH",
    "OURS",
    "PAPER",
    "AdaptiveOscillatorEstimator",
    "BaseEstimator",
    "CadenceSpeedEstimator",
    "GaitEstimator",
    "ModelFormatError",
    "NetConfig",
    "NetworkEstimator",
    "OracleEstimator",
    "OutOfRangeWarning",
    "PersonalizeConfig",
    "PhasePortraitEstimator",
    "StateMachineEstimator",
    "TimeBasedEstimator",
    "default_baselines",
    "default_config",
    "load_model",
    "save_model",
]

if TYPE_CHECKING:
    from anklegait.models.archs import ARCHS, DEFAULT_ARCH
    from anklegait.models.base import BaseEstimator, GaitEstimator, OutOfRangeWarning
    from anklegait.models.baselines import (
        AdaptiveOscillatorEstimator,
        CadenceSpeedEstimator,
        PhasePortraitEstimator,
        StateMachineEstimator,
        TimeBasedEstimator,
        default_baselines,
    )
    from anklegait.models.estimator import NetworkEstimator
    from anklegait.models.io import ModelFormatError, load_model, save_model
    from anklegait.models.networks import OURS, PAPER, NetConfig, default_config
    from anklegait.models.oracle import OracleEstimator
    from anklegait.models.personalize import PersonalizeConfig


def __getattr__(name: str) -> Any:
    """Import the module that defines ``name`` on first use (PEP 562)."""
    value = lazy_export(__name__, _EXPORTS, name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})

"""The demo's gait-recognition stage: every estimator on held-out subjects (train, evaluate,
baselines, personalisation), through
:func:`anklegait.evaluation.protocol.evaluate_gait_recognition`.

Rendered by :func:`anklegait.report.sections.models.add_gait_recognition_section`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from anklegait.demo._settings import DemoSettingsError
from anklegait.parallel import BACKENDS

if TYPE_CHECKING:
    from anklegait.data.dataset import Dataset
    from anklegait.evaluation.protocol import GaitEvaluation

#: Network settings of a ``tiny`` run (the path is real, the training is not).
TINY_OURS: dict[str, Any] = {"epochs": 2, "width": 16}
TINY_PAPER: dict[str, Any] = {"arch": "paper", "epochs": 1, "width": 8}


@dataclass(frozen=True)
class GaitSettings:
    """``quick``: the reduced protocols (``--full`` turns it off); ``ours_params`` /
    ``paper_params``: network settings replacing the documented defaults (None: those)."""

    quick: bool = True
    ours_params: dict[str, Any] | None = None
    paper_params: dict[str, Any] | None = None
    backend: str = "process"

    def __post_init__(self) -> None:
        if self.backend not in BACKENDS:
            raise DemoSettingsError(
                f"backend must be one of {', '.join(BACKENDS)}, got {self.backend!r}"
            )
        for name in ("ours_params", "paper_params"):
            value = getattr(self, name)
            if value is not None and not isinstance(value, dict):
                raise DemoSettingsError(f"{name} must be a dict or None, got {value!r}")

    @classmethod
    def preset(
        cls, *, full: bool = False, tiny: bool = False, backend: str = "process"
    ) -> GaitSettings:
        """Quick protocols unless ``full``; ``tiny``: :data:`TINY_OURS` / :data:`TINY_PAPER`."""
        if tiny:
            return cls(not full, dict(TINY_OURS), dict(TINY_PAPER), backend)
        return cls(quick=not full, backend=backend)


def run_gait(
    settings: GaitSettings,
    train: list[Dataset],
    real: Dataset | None,
    workdir: Path,
    seed: int = 0,
) -> GaitEvaluation:
    """Evaluate every estimator on held-out subjects (the model trained on everything is
    saved to ``workdir/model``)."""
    from anklegait.evaluation.protocol import evaluate_gait_recognition

    return evaluate_gait_recognition(
        train,
        real,
        workdir,
        seed=seed,
        quick=settings.quick,
        backend=settings.backend,
        ours_params=settings.ours_params,
        paper_params=settings.paper_params,
    )

"""Evaluation of gait estimators: metrics, cross-validation, comparisons, the demo's protocol.

Beside ``models`` (it fits and scores their estimators; ``models`` never imports it):

- :mod:`.metrics`: error metrics with a stable JSON layout (``compute_metrics``, pooling of
  folds);
- :mod:`.cv`: k-fold cross-validation and sweeps of any estimator, the one place that splits
  data into folds, and the scoring of the 40/60 personalisation;
- :mod:`.compare`: several estimators on the same folds and rows;
- :mod:`.subject_stats`: per-subject errors and bootstrap intervals over subjects;
- :mod:`.protocol`: the gait-recognition evaluation of ``anklegait demo``;
- :mod:`.strict`: the strictly unseen-subject protocol (template re-fitted per fold).

The public API is importable from here; names load lazily (PEP 562), so
``import anklegait.evaluation`` and its cross-validation, comparison and metric names do
not import torch (the strict protocol's ``refit_template_cv`` does, as fitting a network does).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from anklegait._extras import lazy_export

#: Public name -> the module that defines it.
_EXPORTS: dict[str, str] = {
    "cross_validate": "anklegait.evaluation.cv",
    "sweep": "anklegait.evaluation.cv",
    "make_folds": "anklegait.evaluation.cv",
    "fold_split": "anklegait.evaluation.cv",
    "CvResult": "anklegait.evaluation.cv",
    "SPLITS": "anklegait.evaluation.cv",
    "refit_template_cv": "anklegait.evaluation.strict.folds",
    "compare_estimators": "anklegait.evaluation.compare",
    "compare_cv": "anklegait.evaluation.compare",
    "compute_metrics": "anklegait.evaluation.metrics",
    "merge_fold_metrics": "anklegait.evaluation.metrics",
}

__all__ = [
    "SPLITS",
    "CvResult",
    "compare_cv",
    "compare_estimators",
    "compute_metrics",
    "cross_validate",
    "fold_split",
    "make_folds",
    "merge_fold_metrics",
    "refit_template_cv",
    "sweep",
]

if TYPE_CHECKING:
    from anklegait.evaluation.compare import compare_cv, compare_estimators
    from anklegait.evaluation.cv import (
        SPLITS,
        CvResult,
        cross_validate,
        fold_split,
        make_folds,
        sweep,
    )
    from anklegait.evaluation.metrics import compute_metrics, merge_fold_metrics
    from anklegait.evaluation.strict.folds import refit_template_cv


def __getattr__(name: str) -> Any:
    """Import the module that defines ``name`` on first use (PEP 562)."""
    value = lazy_export(__name__, _EXPORTS, name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})

"""``anklegait.evaluation`` exports its API lazily: importing it does not import torch."""

from __future__ import annotations

import sys

import anklegait.evaluation
from tests._python import run_python


def test_import_and_torch_free_names_do_not_load_torch() -> None:
    code = (
        "import sys, anklegait.evaluation as e\n"
        "e.cross_validate, e.sweep, e.make_folds, e.compute_metrics, e.compare_cv\n"
        "import anklegait.evaluation.strict.rows, anklegait.evaluation.protocol\n"
        "print('torch' in sys.modules)\n"
    )
    assert run_python(code) == "False"


def test_every_export_resolves_to_its_definition() -> None:
    for name in anklegait.evaluation.__all__:
        value = getattr(anklegait.evaluation, name)
        assert value is getattr(sys.modules[anklegait.evaluation._EXPORTS[name]], name)
    assert set(dir(anklegait.evaluation)) >= set(anklegait.evaluation.__all__)
    assert sorted(anklegait.evaluation.__all__) == sorted(anklegait.evaluation._EXPORTS)
    try:
        anklegait.evaluation.no_such_name  # noqa: B018
    except AttributeError as exc:
        assert "no_such_name" in str(exc)
    else:
        raise AssertionError("unknown names must raise AttributeError")


def test_models_never_import_evaluation() -> None:
    """Evaluation sits beside models: importing every estimator module leaves it unloaded."""
    code = (
        "import sys, pkgutil, importlib, anklegait.models as m\n"
        "for i in pkgutil.walk_packages(m.__path__, 'anklegait.models.'):\n"
        "    importlib.import_module(i.name)\n"
        "print(sorted(k for k in sys.modules if k.startswith('anklegait.evaluation')))\n"
    )
    assert run_python(code) == "[]"

"""``anklegait.models`` exports its API lazily: importing it does not import torch."""

from __future__ import annotations

import sys

import anklegait.models
from tests._python import run_python


def test_import_and_torch_free_names_do_not_load_torch() -> None:
    code = (
        "import sys, anklegait.models as m\n"
        "m.TimeBasedEstimator, m.OracleEstimator, m.default_baselines\n"
        "m.BaseEstimator, m.ARCHS\n"
        "print('torch' in sys.modules)\n"
        "import importlib.util; print(importlib.util.find_spec('torch') is not None)\n"
    )
    assert run_python(code).split() == ["False", "True"]  # torch is installed, just not loaded


def test_every_export_resolves_to_its_definition() -> None:
    for name in anklegait.models.__all__:
        value = getattr(anklegait.models, name)
        assert value is getattr(sys.modules[anklegait.models._EXPORTS[name]], name)
    assert "torch" in sys.modules  # a network name (NetworkEstimator) has loaded it
    assert set(dir(anklegait.models)) >= set(anklegait.models.__all__)
    assert sorted(anklegait.models.__all__) == sorted(anklegait.models._EXPORTS)
    try:
        anklegait.models.no_such_name  # noqa: B018
    except AttributeError as exc:
        assert "no_such_name" in str(exc)
    else:
        raise AssertionError("unknown names must raise AttributeError")

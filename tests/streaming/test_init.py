"""``anklegait.streaming`` sits below models and runtime: it loads neither, nor torch."""

from __future__ import annotations

from tests._python import run_python


def test_streaming_imports_only_data_and_itself() -> None:
    code = (
        "import sys, pkgutil, importlib, anklegait.streaming as s\n"
        "for i in pkgutil.walk_packages(s.__path__, 'anklegait.streaming.'):\n"
        "    importlib.import_module(i.name)\n"
        "ours = {k.split('.')[1] for k in sys.modules if k.startswith('anklegait.')}\n"
        "print(sorted(ours - {'data', 'streaming', 'errors', '_json', '_extras', '_blend'}))\n"
        "print('torch' in sys.modules)\n"
    )
    assert run_python(code).split("\n")[:2] == ["[]", "False"]

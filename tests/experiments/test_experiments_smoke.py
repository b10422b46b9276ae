"""The research screens (``experiments/``) still run against today's public API.

They train many networks for minutes to hours, so the suite does not run them: each
screen's ``--help`` must parse (its imports and option definitions), there are twelve, none
imports a private name of the package, and their argument helpers read the specs as the
commands in ``experiments/README.md`` write them.
"""

from __future__ import annotations

import ast
import importlib.util
import os
import subprocess
import sys
from pathlib import Path
from types import ModuleType

import pytest

ROOT = Path(__file__).resolve().parents[2]
EXPERIMENTS = ROOT / "experiments"
SCREENS = sorted(EXPERIMENTS.glob("*.py"))


def _load(path: Path) -> ModuleType:
    sys.path.insert(0, str(EXPERIMENTS))  # the screens import each other as scripts do
    try:
        spec = importlib.util.spec_from_file_location(f"experiments_{path.stem}", path)
        assert spec is not None and spec.loader is not None
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        return module
    finally:
        sys.path.remove(str(EXPERIMENTS))


def _private_imports(path: Path) -> list[str]:
    """``from anklegait... import X`` / ``import anklegait...`` naming a private module or
    name (a part starting with ``_`` other than ``__init__``)."""
    bad = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.ImportFrom) and node.module:
            parts = node.module.split(".")
            if parts[0] != "anklegait":
                continue
            names = [a.name for a in node.names]
        elif isinstance(node, ast.Import):
            mods = [a.name.split(".") for a in node.names if a.name.split(".")[0] == "anklegait"]
            if not mods:
                continue
            parts, names = [p for m in mods for p in m], []
        else:
            continue
        private = [p for p in (*parts, *names) if p.startswith("_") and p != "__init__"]
        if private:
            bad.append(f"{path.name}:{node.lineno}: {', '.join(private)}")
    return bad


def test_there_are_fourteen_screens_and_a_readme() -> None:
    assert len(SCREENS) == 14, [p.name for p in SCREENS]
    readme = (EXPERIMENTS / "README.md").read_text()
    for screen in SCREENS:
        assert f"experiments/{screen.name}" in readme, screen.name


@pytest.mark.parametrize("screen", SCREENS, ids=lambda p: p.stem)
def test_screen_help_parses(screen: Path) -> None:
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    res = subprocess.run(
        [sys.executable, str(screen), "--help"],
        capture_output=True,
        text=True,
        timeout=180,
        env=env,
        cwd=ROOT,
    )
    assert res.returncode == 0, res.stderr[-2000:]
    assert "usage:" in res.stdout


@pytest.mark.parametrize("screen", SCREENS, ids=lambda p: p.stem)
def test_screen_uses_only_public_api(screen: Path) -> None:
    assert _private_imports(screen) == []
    assert ast.get_docstring(ast.parse(screen.read_text())), f"{screen.name}: no docstring"


def test_the_private_import_check_sees_private_names(tmp_path: Path) -> None:
    src = tmp_path / "bad.py"
    src.write_text(
        "from anklegait._json import write_json\n"
        "from anklegait.evaluation.strict.folds import _fold, real_rows\n"
        "import anklegait._checks\n"
        "from anklegait.models import __init__\n"
        "from os import _exit\n"
    )
    assert [b.split(": ")[1] for b in _private_imports(src)] == ["_json", "_fold", "_checks"]


def test_spec_helpers_split_and_type_the_pairs() -> None:
    personalize = _load(EXPERIMENTS / "personalize_screen.py")
    strict = _load(EXPERIMENTS / "strict_screen.py")
    tokens = ["a", "epochs=80", "--", "b", "pseudo_unlabelled=off", "keep_initial=0"]
    specs = personalize.split_specs(tokens)
    assert specs == [["a", "epochs=80"], ["b", "pseudo_unlabelled=off", "keep_initial=0"]]
    cfg = personalize.parse_config(specs[1][1:])
    assert cfg.pseudo_unlabelled == "off" and cfg.keep_initial is False
    assert personalize.parse_config(["epochs=80"]).epochs == 80
    assert strict.split_specs([]) == [[]]  # no pairs: the default network once
    over = strict.parse_overrides(["history_s=1.0", "signals=all", "width=128"])
    assert over == {"history_s": 1.0, "signals": "all", "width": 128}

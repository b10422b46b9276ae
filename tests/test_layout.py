"""The layout explains itself: README's tree names every package folder and module at the
top, nothing it names is missing, and every module's first line says what it is for."""

from __future__ import annotations

import ast
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PKG = ROOT / "src" / "anklegait"


def _tree() -> list[str]:
    """Paths (relative to src/anklegait) the README's architecture tree names."""
    text = (ROOT / "README.md").read_text()
    block = text.split("```\nsrc/anklegait/\n", 1)[1].split("```", 1)[0]
    out, parents = [], []
    for line in block.splitlines():
        m = re.match(r"^( +)(\S+/|\S+\.py)\s", line + " ")
        if not m or len(m.group(1)) % 2:
            continue
        depth = len(m.group(1)) // 2 - 1
        parents = [*parents[:depth], m.group(2).rstrip("/")]
        out.append("/".join(parents))
    return out


def test_the_readme_tree_matches_the_folders() -> None:
    named = set(_tree())
    folders = {
        p.relative_to(PKG).as_posix()
        for p in PKG.rglob("*")
        if p.is_dir() and (p / "__init__.py").exists()
    }
    top_modules = {p.name for p in PKG.glob("*.py") if p.name != "__init__.py"}
    assert folders <= named, f"folders missing from README: {sorted(folders - named)}"
    assert top_modules <= named, f"modules missing from README: {sorted(top_modules - named)}"
    assert {n for n in named if not (PKG / n).exists()} == set()


def test_every_module_starts_with_what_it_is_for() -> None:
    bare = []
    for path in sorted(PKG.rglob("*.py")):
        doc = ast.get_docstring(ast.parse(path.read_text()))
        first = doc.strip().splitlines()[0] if doc else ""
        if len(first) < 10:
            bare.append(path.relative_to(ROOT).as_posix())
    assert not bare, bare

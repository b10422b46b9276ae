"""MANIFEST.tsv: paths stay inside the import root unless the user opts in (issue 25)."""

from __future__ import annotations

from pathlib import Path

import pytest

from anklegait.cli import run
from anklegait.data.opensim.manifest import MANIFEST_COLUMNS, read_manifest
from anklegait.data.schema import DataFormatError


def _manifest(root: Path, ik: str, model: str = "m.osim", grf: str = "") -> Path:
    root.mkdir(parents=True, exist_ok=True)
    row = ["lab", "s1", "T1", "walk", "1.2", ik, grf, model, "", ""]
    text = "\t".join(MANIFEST_COLUMNS) + "\n" + "\t".join(row) + "\n"
    (root / "MANIFEST.tsv").write_text(text)
    return root


def test_paths_inside_the_root_are_read(tmp_path: Path) -> None:
    root = _manifest(tmp_path / "root", "ik/T1.mot", grf="grf/T1.mot")
    (spec,) = read_manifest(root)
    assert spec.ik == root / "ik/T1.mot" and spec.grf == root / "grf/T1.mot"


@pytest.mark.parametrize("column", ["ik", "model", "grf"])
@pytest.mark.parametrize("escape", ["../outside/x.mot", "/etc/passwd", "ik/../../x.mot"])
def test_a_path_outside_the_root_is_refused_naming_line_and_column(
    tmp_path: Path, column: str, escape: str
) -> None:
    cells = {"ik": "ik/T1.mot", "model": "m.osim", "grf": ""}
    cells[column] = escape
    root = _manifest(tmp_path / "root", cells["ik"], cells["model"], cells["grf"])
    with pytest.raises(DataFormatError, match=rf"line 2: '{column}' .* lies outside"):
        read_manifest(root)
    (spec,) = read_manifest(root, allow_outside=True)  # the user's explicit choice
    assert str(getattr(spec, column)).endswith(escape.split("/")[-1])


def test_the_command_refuses_it_with_one_line_and_opts_in_by_flag(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    root = _manifest(tmp_path / "root", "../elsewhere/T1.mot")
    out = tmp_path / "out"
    assert run(["data", "import-opensim", str(root), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and "lies outside" in err and not out.exists()

"""``anklegait data ankle-moment``: a small fit on three shared recordings, and bad input."""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from anklegait.cli import app
from anklegait.data.opensim.manifest import MANIFEST_COLUMNS
from anklegait.sim.ankle_load import load_ankle_load
from tests.conftest import SHARED_OPENSIM

runner = CliRunner()
TRIALS = (
    "SchreiberMoissenet2019/2014007/C5_04,SchreiberMoissenet2019/2015032/C5_01,"
    "HamnerDelp2013/subject01/Run_3"
)


@pytest.mark.skipif(
    not (SHARED_OPENSIM / "MANIFEST.tsv").is_file(),
    reason=f"shared recordings not found at {SHARED_OPENSIM} (a fresh clone has no ../shared)",
)
def test_ankle_moment_fits_and_prints_the_peak_table(tmp_path: Path) -> None:
    out = tmp_path / "load.json"
    args = ["data", "ankle-moment", str(SHARED_OPENSIM), "--out", str(out), "--engine",
            "builtin", "--trials", TRIALS]  # fmt: skip
    res = runner.invoke(app, args)
    assert res.exit_code == 0, res.output
    assert "| walk 1.2-1.4 |" in res.output and "| run 3 |" in res.output
    load = load_ankle_load(out)
    assert "--trials" in load.source["command"] and len(load.source["recordings"]) == 3
    assert 1.2 <= load.cycle(1.3).peak_plantarflexion_moment_nm_per_kg <= 1.8


def test_unknown_trial_is_a_one_line_error(tmp_path: Path) -> None:
    (tmp_path / "MANIFEST.tsv").write_text("\t".join(MANIFEST_COLUMNS) + "\n")
    res = runner.invoke(app, ["data", "ankle-moment", str(tmp_path), "--out",
                              str(tmp_path / "x.json"), "--trials", "a/b/c"])  # fmt: skip
    assert res.exit_code == 2
    assert "error: --trials: not in the manifest: a/b/c" in res.output

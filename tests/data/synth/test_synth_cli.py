"""``anklegait data synth`` and ``anklegait data fit-template`` through the CLI."""

from __future__ import annotations

import json
from pathlib import Path

from typer.testing import CliRunner

from anklegait.cli import app
from anklegait.data.dataset import read_dataset
from anklegait.data.synth import load_template

runner = CliRunner()


def test_synth_writes_a_dataset(tmp_path: Path):
    out = tmp_path / "ds"
    res = runner.invoke(
        app,
        [
            "data",
            "synth",
            "--out",
            str(out),
            "--subjects",
            "2",
            "--speeds",
            "1.0,3.0",
            "--no-ramps",
            "--seed",
            "4",
            "--noise",
            "typical",
        ],
    )
    assert res.exit_code == 0, res.output
    ds = read_dataset(out)
    assert sorted(ds.frame.trial.astype(str).unique()) == ["v1.00", "v3.00"]
    assert ds.provenance["seed"] == 4 and "--noise typical" in ds.provenance["command"]


def test_synth_rejects_bad_options(tmp_path: Path):
    res = runner.invoke(app, ["data", "synth", "--out", str(tmp_path), "--noise", "loud"])
    assert res.exit_code != 0 and "--noise" in res.output
    res = runner.invoke(app, ["data", "synth", "--out", str(tmp_path), "--speeds", "a,b"])
    assert res.exit_code != 0 and "--speeds" in res.output
    bad = tmp_path / "t.json"
    bad.write_text(json.dumps({"format": "something else"}))
    res = runner.invoke(
        app, ["data", "synth", "--out", str(tmp_path / "x"), "--template", str(bad)]
    )
    assert res.exit_code == 2 and "t.json" in res.output


def test_fit_template_round_trip(tmp_path: Path):
    data = tmp_path / "ds"
    res = runner.invoke(
        app,
        [
            "data",
            "synth",
            "--out",
            str(data),
            "--subjects",
            "3",
            "--speeds",
            "0.8,1.2,1.6,2.5,3.5,4.5",
            "--no-ramps",
            "--seed",
            "1",
        ],
    )
    assert res.exit_code == 0, res.output
    out = tmp_path / "t.json"
    res = runner.invoke(
        app, ["data", "fit-template", str(data), "--out", str(out), "--calibrate-iterations", "1"]
    )
    assert res.exit_code == 0, res.output
    tpl = load_template(out)
    assert tpl.source["command"].startswith("anklegait data fit-template")
    assert "synth-01/v0.80" in tpl.source["recordings"]
    res = runner.invoke(
        app,
        [
            "data",
            "synth",
            "--out",
            str(tmp_path / "again"),
            "--subjects",
            "1",
            "--speeds",
            "1.0",
            "--no-ramps",
            "--template",
            str(out),
        ],
    )
    assert res.exit_code == 0, res.output


def test_fit_template_names_a_bad_folder(tmp_path: Path):
    res = runner.invoke(app, ["data", "fit-template", str(tmp_path / "nope"), "--out", "x.json"])
    assert res.exit_code == 2 and "nope" in res.output


def test_synth_couples_the_walking_ankle_on_request(tmp_path: Path):
    common = ["data", "synth", "--subjects", "3", "--speeds", "1.2", "--no-ramps", "--seed", "1"]
    assert runner.invoke(app, [*common, "--out", str(tmp_path / "a")]).exit_code == 0
    res = runner.invoke(
        app, [*common, "--out", str(tmp_path / "b"), "--ankle-shank-coupling", "-1.1"]
    )
    assert res.exit_code == 0, res.output
    a, b = read_dataset(tmp_path / "a"), read_dataset(tmp_path / "b")
    assert "--ankle-shank-coupling -1.1" in b.provenance["command"]
    assert b.provenance["ankle_shank_coupling"] == -1.1
    shift = (b.frame["ankle_angle_deg"] - a.frame["ankle_angle_deg"]).abs()
    assert shift.max() > 0.01
    assert (b.frame["shank_angle_sagittal_deg"] == a.frame["shank_angle_sagittal_deg"]).all()

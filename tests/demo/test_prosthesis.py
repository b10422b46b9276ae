"""The demo's prosthesis stage on small settings: spec, field test, sweep, and its sections."""

from __future__ import annotations

from pathlib import Path

import pytest

from anklegait.demo.prosthesis import ProsthesisSettings, run_prosthesis
from anklegait.report import Report
from anklegait.report.sections.prosthesis import add_prosthesis_sections


def test_stage_and_sections(tmp_path: Path) -> None:
    settings = ProsthesisSettings(
        field_cycles=2,
        sweep_cycles=2,
        speeds_mps=(1.2,),
        stiffnesses=(None, 22.5),
        drive_train_teeth=(83,),
        drive_train_voltages=(24.0,),
        drive_train_cycles=2,
    )
    res = run_prosthesis(settings, seed=0, model_dir=tmp_path / "no-model")
    assert set(res.suite) == {(1.2, "rigid"), (1.2, "sea"), (1.2, "rigid+pid-ff"),
                              (1.2, "sea+cascade"), (1.2, "rigid+impedance"),
                              (1.2, "sea+impedance")} and res.net_model is None  # fmt: skip
    assert len(res.points) == 2
    out = res.to_json()
    assert set(out) == {"spec", "field_test", "sweep", "drive_train", "wall_s"}
    assert len(out["drive_train"]["runs"]) == 4  # rigid and SEA at 1.2 and 3.9 m/s
    assert set(out["field_test"]) == {"1.2_rigid", "1.2_sea", "1.2_rigid+pid-ff",
                                      "1.2_sea+cascade", "1.2_rigid+impedance",
                                      "1.2_sea+impedance"}  # fmt: skip
    report = Report(tmp_path / "rep", title="t")
    add_prosthesis_sections(report, res)
    html = report.write().read_text()
    assert "--cycles 2 --seed 0` for S in 1.2 m/s" in html
    assert "Least energy per stride" in html and "Table 1" in html
    assert "1.2 m/s sea+cascade" in html and "1.2 m/s sea+impedance" in html
    assert "the drive train as a design question" in html and "At 3.9 m/s" in html


def test_presets_and_validation() -> None:
    assert ProsthesisSettings.preset().sweep_cycles == 8
    assert ProsthesisSettings.preset(full=True).sweep_cycles == 30
    assert ProsthesisSettings.preset(tiny=True) == ProsthesisSettings.preset()
    with pytest.raises(ValueError):
        ProsthesisSettings(field_cycles=0)
    with pytest.raises(ValueError):
        ProsthesisSettings(stiffnesses=(-1.0,))

"""The drive-train sweep: grid, verdicts against the stated targets, reproducible from a seed."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import pytest
from typer.testing import CliRunner

from anklegait.cli import app
from anklegait.control.drivetrain import (
    WALK_TARGETS,
    DriveTrainError,
    Run,
    answer_at,
    grid,
    sweep,
    to_json,
    verdicts,
)
from anklegait.control.fieldtest import FieldTestConfig

runner = CliRunner()


def _small() -> list[Run]:
    configs = grid((83, 108), (24.0,), (None, 22.5), (75.0,))
    return sweep(configs, (1.2, 3.9), cycles=3, seed=2, backend="serial")


def test_sweep_is_reproducible_and_in_grid_order() -> None:
    a, b = _small(), _small()
    assert a == b
    assert [(r.config.belt_driven_teeth, r.config.stiffness_nm_per_deg, r.speed_mps)
            for r in a[:4]] == [(83, None, 1.2), (83, None, 3.9), (83, 22.5, 1.2),
                                (83, 22.5, 3.9)]  # fmt: skip
    # the belt changes the drive train: another ratio, another run
    assert a[0].energy_per_stride_j != a[4].energy_per_stride_j


def test_verdicts_follow_the_stated_targets() -> None:
    runs = _small()
    r = runs[0]
    good = replace(r, delay_pct_cycle=0.5, peak_angle_error_pct=-2.0, angle_rms_error_deg=0.9,
                   torque_rms_error_pct=2.9)  # fmt: skip
    assert good.meets and not replace(good, angle_rms_error_deg=1.01).meets
    assert set(WALK_TARGETS) <= set(vars(good))
    fast = runs[1]
    assert fast.running
    assert replace(fast, delay_pct_cycle=1.0, work_fraction_delivered=0.96).meets
    assert not replace(fast, delay_pct_cycle=1.0, work_fraction_delivered=0.5).meets
    v = verdicts(runs)
    assert len(v) == 4 and all(x.walking_ok == runs[2 * i].meets for i, x in enumerate(v))
    assert "3.9 m/s" in answer_at(runs, 3.9, 75.0)
    assert json.loads(json.dumps(to_json(runs)))["runs"][0]["meets"] in (True, False)


def test_config_applies_belt_and_voltage() -> None:
    p = FieldTestConfig(belt_driven_teeth=108, bus_voltage_v=48.0).prosthesis()
    assert p.ratio == pytest.approx(9 * 108 / 18) and p.battery.voltage_v == 48.0
    with pytest.raises(DriveTrainError):
        grid((), (24.0,), (None,), (75.0,))


def test_cli_writes_json_map_and_report(tmp_path: Path) -> None:
    res = runner.invoke(app, ["drive-train", "--out", str(tmp_path), "--speeds", "1.2,3.2",
                              "--belt-teeth", "83", "--voltages", "24", "--stiffnesses",
                              "rigid", "--body-masses", "75", "--cycles", "2",
                              "--backend", "serial"])  # fmt: skip
    assert res.exit_code == 0, res.output
    data = json.loads((tmp_path / "drive_train.json").read_text())
    assert len(data["runs"]) == 2 and len(data["verdicts"]) == 1
    assert (tmp_path / "report" / "drive_train_map.png").stat().st_size > 1000
    assert "At 3.2 m/s" in res.output
    bad = runner.invoke(app, ["drive-train", "--out", str(tmp_path), "--voltages", "x"])
    assert bad.exit_code == 2 and "--voltages" in bad.output


def test_replay_noise_reaches_the_runs() -> None:
    """0 isolates the drive train from the estimator: the same runs track closer."""
    configs = grid((83,), (24.0,), (None,), (75.0,))
    noisy = sweep(configs, (1.2,), cycles=3, seed=2, backend="serial")
    quiet = sweep(configs, (1.2,), cycles=3, seed=2, backend="serial", replay_noise_deg=0.0)
    assert quiet[0].angle_rms_error_deg < noisy[0].angle_rms_error_deg - 0.2

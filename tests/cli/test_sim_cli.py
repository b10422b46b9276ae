"""``anklegait spec`` and ``anklegait simulate``: the JSON contracts other tools read."""

from __future__ import annotations

import json
from pathlib import Path

from typer.testing import CliRunner

from anklegait.cli import app

runner = CliRunner()


def test_spec_json(tmp_path: Path) -> None:
    out = tmp_path / "spec.json"
    res = runner.invoke(app, ["spec", "--json", str(out)])
    assert res.exit_code == 0, res.output
    data = json.loads(out.read_text())
    assert abs(data["continuous_torque_paper_ratio_nm"] - 82.8) < 1e-9
    assert abs(data["peak_torque_nm"] - 220.8) / 220.8 < 0.005
    for key in ("continuous_torque_nm", "torque_constant_nm_per_a", "peak_speed_rad_s"):
        assert isinstance(data[key], float)
    assert "82.8" in res.output and "Kt used" in res.output


def test_spec_with_the_papers_kt(tmp_path: Path) -> None:
    out = tmp_path / "spec.json"
    assert runner.invoke(app, ["spec", "--kt", "0.16", "--json", str(out)]).exit_code == 0
    assert json.loads(out.read_text())["torque_constant_nm_per_a"] == 0.16


def test_simulate_json(tmp_path: Path) -> None:
    out = tmp_path / "sim.json"
    res = runner.invoke(app, ["simulate", "--speed", "1.2", "--actuator", "sea", "--cycles",
                              "3", "--seed", "1", "--json", str(out)])  # fmt: skip
    assert res.exit_code == 0, res.output
    data = json.loads(out.read_text())
    for key in ("delay_pct_cycle", "peak_angle_error_pct", "torque_rms_error_pct",
                "power_rms_error_pct", "peak_current_a", "energy_per_stride_j",
                "battery_time_h", "realtime_factor"):  # fmt: skip
        assert isinstance(data[key], float), key
    assert data["torque_constant_nm_per_a"] > 0
    assert data["controller"] == "pid" and data["estimator"] == "network"  # the shipped model
    assert data["config"]["model_path"].endswith("default")
    rep = tmp_path / "rep.json"
    res = runner.invoke(app, ["simulate", "--cycles", "3", "--estimator", "replay",
                              "--json", str(rep)])  # fmt: skip
    assert res.exit_code == 0, res.output
    assert json.loads(rep.read_text())["estimator"] == "replay"
    assert json.loads(rep.read_text())["config"]["model_path"] is None
    for key in ("angle_rms_error_deg", "work_fraction_delivered"):
        assert isinstance(data[key], float), key
    assert set(data["vs_reference"]) == {"delay_pct_cycle", "peak_angle_error_pct",
                                         "angle_rms_error_deg"}  # fmt: skip


def test_simulate_controller_json(tmp_path: Path) -> None:
    out = tmp_path / "sim.json"
    res = runner.invoke(app, ["simulate", "--actuator", "sea", "--controller", "cascade",
                              "--cycles", "3", "--seed", "1", "--json", str(out)])  # fmt: skip
    assert res.exit_code == 0, res.output
    data = json.loads(out.read_text())
    assert data["controller"] == "cascade" and len(data["controller_gains"]) == 3
    assert data["optimisation"]["objective"] <= data["optimisation"]["start_objective"]


def test_simulate_bad_controller_is_one_line_error() -> None:
    res = runner.invoke(app, ["simulate", "--controller", "cascade"])  # rigid: no spring
    assert res.exit_code == 2
    assert "error: cascade: needs the SEA" in res.output


def test_simulate_bad_speed_is_one_line_error() -> None:
    res = runner.invoke(app, ["simulate", "--speed", "12"])
    assert res.exit_code == 2
    assert "error: speed" in res.output


def test_simulate_replay_noise_reaches_the_replay(tmp_path: Path) -> None:
    rms = {}
    for noise in ("0", "4"):
        out = tmp_path / f"n{noise}.json"
        args = ["simulate", "--cycles", "3", "--seed", "1", "--estimator", "replay",
                "--replay-noise", noise, "--json", str(out)]  # fmt: skip
        res = runner.invoke(app, args)
        assert res.exit_code == 0, res.output
        data = json.loads(out.read_text())
        assert data["config"]["replay_noise_deg"] == float(noise)
        rms[noise] = data["angle_rms_error_deg"]
    assert rms["4"] > rms["0"] + 1.0
    assert "idle current: calibrated without load" in res.output
    bad = runner.invoke(app, ["simulate", "--estimator", "replay", "--replay-noise", "-1"])
    assert bad.exit_code != 0 and "replay noise" in bad.output

"""``anklegait export``: files, report.json fields, errors."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from anklegait.cli import app
from tests.runtime.export.export_models import random_model

KEYS = (
    "weight_bytes",
    "ram_bytes",
    "macs_per_step",
    "m4f_instructions_per_step",
    "m4f_cycles_per_step",
    "m4f_step_ms",
    "host_max_abs_error",
    "m4f_max_abs_error",
    "host_max_scaled_error",
    "m4f_max_scaled_error",
)


def test_export_c_writes_sources_and_report(arm_gcc: Path, tmp_path: Path) -> None:
    model = random_model(32).save(tmp_path / "m.npz")
    out = tmp_path / "c"
    res = CliRunner().invoke(
        app,
        [
            *("export", "--model", str(model), "--format", "c", "--out", str(out)),
            *("--samples", "300", "--m4f-samples", "4"),
        ],
    )
    assert res.exit_code == 0, res.output
    assert (out / "anklegait_model.h").is_file() and (out / "anklegait_model.c").is_file()
    report = json.loads((out / "report.json").read_text())
    for key in KEYS:
        assert report[key] is not None and report[key] >= 0, key
    assert report["m4f_step_ms"] == report["m4f_cycles_per_step"] / 180e6 * 1e3
    assert report["fits_board"] is True
    assert "fits the board: yes" in res.output


def test_export_rejects_a_bad_format(tmp_path: Path) -> None:
    model = random_model(8).save(tmp_path / "m.npz")
    res = CliRunner().invoke(
        app, ["export", "--model", str(model), "--format", "vhdl", "--out", str(tmp_path / "o")]
    )
    assert res.exit_code == 2
    assert "error: --format" in res.output


def test_export_onnx_writes_the_file_and_its_check(tmp_path: Path) -> None:
    model = random_model(8).save(tmp_path / "m.npz")
    out = tmp_path / "onnx"
    res = CliRunner().invoke(
        app, ["export", "--model", str(model), "--format", "onnx", "--out", str(out)]
    )
    assert res.exit_code == 0, res.output
    assert (out / "anklegait_model.onnx").is_file()
    report = json.loads((out / "report.json").read_text())
    assert max(report["max_abs_error"].values()) < 1e-3


def test_scaled_error_is_absolute_below_one_and_relative_above() -> None:
    import numpy as np

    from anklegait.runtime.export.report import max_scaled_error

    ref = np.array([[99.99, 0.5, 2.0, 500.0, 0.0], [0.01, 1.0, -3.0, -400.0, 0.0]])
    out = ref.copy()
    out[0, 0] = 0.01  # 0.02 % across the wrap: absolute
    assert max_scaled_error(out, ref) == pytest.approx(0.02, abs=1e-9)
    out = ref.copy()
    out[0, 3] += 0.05  # 0.05 deg/s of 500: 1e-4 relative
    out[1, 1] += 5e-5  # 5e-5 m/s of 1 m/s: absolute
    assert max_scaled_error(out, ref) == pytest.approx(1e-4)
    out[1, 4] = 1e3  # the phase rate (5th column) is not a checked value
    assert max_scaled_error(out, ref) == pytest.approx(1e-4)

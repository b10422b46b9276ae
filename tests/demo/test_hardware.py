"""The demo's hardware stage: a short simulated run with a fault, tabulated and plotted."""

from __future__ import annotations

from pathlib import Path

import pytest

from anklegait.demo.hardware import HardwareSettings, run_hardware
from anklegait.report import Report
from anklegait.report.sections.hardware import add_hardware_section


def test_hardware_stage_and_section(tmp_path: Path) -> None:
    settings = HardwareSettings(duration_s=4.0, fault="imu-silence@2.5")
    result = run_hardware(settings, tmp_path / "work")
    (f,) = result.summary.faults
    assert f.kind == "imu-silence" and f.detected_s is not None
    assert result.model_dir is None  # no trained model: the labels replay
    report = Report(tmp_path / "report", title="t")
    add_hardware_section(report, result)
    assert (tmp_path / "report" / "hardware_run.png").stat().st_size > 10_000
    html = report.write().read_text()
    assert "Hardware: the 100 Hz loop" in html and "imu-silence" in html
    assert "--duration 4 --inject imu-silence@2.5" in html


def test_presets_and_validation() -> None:
    assert HardwareSettings.preset() == HardwareSettings(20.0, "imu-silence@10")
    assert HardwareSettings.preset(full=True) == HardwareSettings.preset()
    assert HardwareSettings.preset(tiny=True) == HardwareSettings(5.0, "imu-silence@3")
    with pytest.raises(ValueError):
        HardwareSettings(duration_s=0.0)
    with pytest.raises(ValueError):
        HardwareSettings(fault="no-such-fault@1")

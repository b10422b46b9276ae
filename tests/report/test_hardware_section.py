"""The demo's hardware section: a short simulated run with a fault, tabulated and plotted."""

from __future__ import annotations

from pathlib import Path

from anklegait.report import Report
from anklegait.report.sections.hardware import hardware_section


def test_hardware_section(tmp_path: Path) -> None:
    report = Report(tmp_path / "report", title="t")
    s = hardware_section(report, tmp_path / "work", duration_s=4.0, fault="imu-silence@2.5")
    assert (tmp_path / "report" / "hardware_run.png").stat().st_size > 10_000
    (f,) = s["faults"]
    assert f["kind"] == "imu-silence" and f["detected_s"] is not None
    html = report.write().read_text()
    assert "Hardware: the 100 Hz loop" in html and "imu-silence" in html

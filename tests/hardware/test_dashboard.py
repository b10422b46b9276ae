"""The live dashboard renders the loop's latest tick."""

from __future__ import annotations

import io

from rich.console import Console

from anklegait.hardware.dashboard import Dashboard, render
from anklegait.hardware.loop import TickView


def test_render_and_update() -> None:
    v = TickView(t_s=1.5, phase_pct=42.0, speed_mps=1.2, desired_deg=5.0, measured_deg=4.5,
                 current_a=-3.0, temperature_c=31.0, health="degraded", state="safe",
                 reason="imu-stale")  # fmt: skip
    buf = io.StringIO()
    console = Console(file=buf, width=80, force_terminal=False)
    console.print(render(v))
    text = buf.getvalue()
    assert "42.0" in text and "+5.0" in text and "imu-stale" in text and "degraded" in text
    with Dashboard(console) as d:
        for _ in range(40):
            d.on_tick(v)
    assert "1.50 s" in buf.getvalue()

"""``run --controller``: pid-ff sends the estimate previewed; impedance sends the fitted
phase-indexed impedance to the driver's MIT mode and tracks the wearer's angle better than
the seed's PID in the simulated prosthesis; cascade is refused."""

from __future__ import annotations

import json
import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from anklegait.control.controllers.impedance import impedance_setpoint
from anklegait.control.reference import preview
from anklegait.control.ticktable import TickTable
from anklegait.hardware.devices import CONTROL_MODES
from anklegait.hardware.loop import ControlLoop, LoopConfig
from anklegait.hardware.safety import LoopState
from anklegait.sim.ankle_load import load_ankle_load


def _loop(controller: str, latency_s: float) -> ControlLoop:
    est = SimpleNamespace(latency_s=latency_s)
    return ControlLoop(None, None, est, LoopConfig(controller=controller))  # type: ignore[arg-type]


def test_pid_ff_previews_by_the_latency_and_one_tick() -> None:
    e = SimpleNamespace(phase_pct=50.0, speed_mps=1.2, ankle_angle_deg=3.0,
                        ankle_velocity_dps=-150.0)  # fmt: skip
    plain, ff = _loop("pid", 0.02), _loop("pid-ff", 0.02)
    plain._estimate = ff._estimate = e
    assert plain._previewed()[2] == 3.0
    row = np.array([[50.0, 1.2, 3.0, -150.0]])
    want = preview(row, load_ankle_load(), 0.03)[0, 2]
    assert ff._previewed()[2] == pytest.approx(want, abs=0.05)  # the loop's table, to its grid
    assert ff._previewed()[2] < 3.0 - 1.0  # push-off: 30 ms ahead the ankle is lower


def test_cascade_is_refused_for_the_serial_motor() -> None:
    with pytest.raises(ValueError, match="1 kHz torque loop"):
        LoopConfig(controller="cascade")
    with pytest.raises(ValueError, match="body_mass_kg"):
        LoopConfig(controller="impedance", body_mass_kg=5.0)


class _Motor:
    """Records what the loop asks of the motor."""

    def __init__(self) -> None:
        self.mode = CONTROL_MODES.POSITION
        self.calls: list[tuple[float, ...]] = []

    def set_control_mode(self, mode: CONTROL_MODES) -> None:
        self.mode = mode

    def set_output_impedance(self, *args: float) -> bool:
        assert self.mode is CONTROL_MODES.IMPEDANCE
        self.calls.append(args)
        return True


def test_impedance_sends_the_fitted_setpoint_in_mit_mode() -> None:
    loop = _loop("impedance", 0.02)
    motor = _Motor()
    loop.motor = motor  # type: ignore[assignment]
    e = SimpleNamespace(phase_pct=20.0, speed_mps=1.2, ankle_angle_deg=4.0,
                        ankle_velocity_dps=30.0)  # fmt: skip
    loop._estimate = e
    assert loop._lead_s == pytest.approx(0.02 + 0.015)  # latency + a tick + half a tick
    assert loop._send_impedance(5.0, loop._previewed())
    ctrl = loop._impedance
    sp = impedance_setpoint(ctrl, TickTable(load_ankle_load()), 75.0,  # type: ignore[arg-type]
                            (20.0, 1.2, 4.0, 30.0), loop._lead_s)  # fmt: skip
    ((pos, vel, k, b, ff),) = motor.calls
    assert pos == pytest.approx(math.radians(5.0))  # the limited equilibrium
    assert vel == pytest.approx(math.radians(sp.velocity_dps))
    assert (k, b) == (sp.stiffness_nm_per_rad, sp.damping_nm_s_per_rad)
    assert sp.region == 0 and k == ctrl.gains_[0]  # type: ignore[union-attr]
    # early stance: the wearer's moment dorsiflexes, the feed-forward plantarflexes
    assert ff == pytest.approx(sp.feedforward_nm) and ff < -10.0


def _truth_rms(controller: str, tmp_path: Path) -> float:
    from typer.testing import CliRunner

    from anklegait.cli import app
    from anklegait.hardware.log import read_log

    out = tmp_path / f"{controller}.json"
    res = CliRunner().invoke(app, ["run", "--sim", "--duration", "7", "--seed", "1",
                                   "--controller", controller, "--no-dashboard", "--json",
                                   str(out)])  # fmt: skip
    assert res.exit_code == 0, res.output
    f = read_log(json.loads(out.read_text())["log"]).frame
    f = f[(f.t_s > 2.5) & (f.state == LoopState.RUN.value)]
    assert len(f) > 300
    return float(np.sqrt(np.nanmean((f.measured_deg - f.truth_ankle_angle_deg) ** 2)))


def test_impedance_tracks_the_wearer_better_than_the_seeds_pid(tmp_path: Path) -> None:
    """In real time against the simulated prosthesis (the driver closes MIT mode at 1 kHz):
    the ankle's RMS error against the trial's angle, 2.5-7 s (measured 1.7° against 3.8°
    over 15 s)."""
    pid, imp = _truth_rms("pid", tmp_path), _truth_rms("impedance", tmp_path)
    assert imp < 0.75 * pid, (imp, pid)

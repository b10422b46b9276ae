"""Tests of the C3D reader on the shared raw files (and its error messages)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from anklegait.cli import app
from anklegait.data.opensim.c3d import c3d_heel_strikes, foot_strike_events, read_c3d
from anklegait.data.opensim.events import grf_heel_strikes
from anklegait.data.opensim.storage import read_storage
from anklegait.data.schema import DataFormatError
from tests.data.opensim._opensim_synth import SHARED

pytest.importorskip("ezc3d")


def _c3d_files() -> list[Path]:
    if not SHARED.is_dir():
        pytest.skip(f"shared data not found at {SHARED}")
    files = sorted(SHARED.glob("*/*/c3d/*.c3d"))
    if not files:
        pytest.skip(f"no C3D files under {SHARED}")
    return files


def test_bad_c3d_files(tmp_path: Path) -> None:
    with pytest.raises(DataFormatError, match="file not found"):
        read_c3d(tmp_path / "none.c3d")
    junk = tmp_path / "junk.c3d"
    junk.write_bytes(b"\x00" * 100)
    with pytest.raises(DataFormatError, match="not a readable C3D"):
        read_c3d(junk)


def test_c3d_plate_strikes_match_grf_files_and_stored_events() -> None:
    for path in _c3d_files():
        rec = read_c3d(path)
        assert rec.analog_rate_hz > rec.point_rate_hz > 0 and len(rec.plate_forces_n) == 2
        strikes = c3d_heel_strikes(rec)
        subject, trial = path.stem.split("_", 1)
        grf = read_storage(path.parents[1] / "grf" / f"{subject}_{trial}_grf.mot")
        stored = np.concatenate([foot_strike_events(rec, c) for c in ("Right", "Left")])
        assert sorted(strikes) == [1, 2], strikes  # both plates, none left out
        for plate, times in strikes.items():
            assert times.size >= 1, f"{path.name} plate {plate}: no strike"
            mot = grf_heel_strikes(grf.time_s, grf.column(f"ground_force_{plate}_vy"))
            np.testing.assert_allclose(times, mot, atol=0.005)  # same plate, same onset
            # every plate strike has a stored 'Foot Strike' event within 3 frames
            gap = np.min(np.abs(stored[:, None] - times[None, :]), axis=0) * rec.point_rate_hz
            assert gap.max() <= 3.0, f"{path.name} plate {plate}: {gap}"


def test_cli_c3d_events() -> None:
    path = _c3d_files()[0]
    res = CliRunner().invoke(app, ["data", "c3d-events", str(path)])
    assert res.exit_code == 0, res.output
    assert "plate 1" in res.output and "Foot Strike" in res.output


def test_imported_heel_strikes_match_c3d_foot_strike_events(shared_import: object) -> None:
    """The whole event pipeline (plates given to the right foot + kinematic strikes) against
    the 'Foot Strike' events stored in the raw C3D files, side by side."""
    frame = shared_import.dataset.frame  # type: ignore[attr-defined]
    for path in _c3d_files():
        subject, trial = path.stem.split("_", 1)
        rec = read_c3d(path)
        for side, context in (("right", "Right"), ("left", "Left")):
            rows = frame[(frame.subject == subject) & (frame.trial == trial) & (frame.side == side)]
            ours = rows.time_s[rows.heel_strike].to_numpy()
            stored = foot_strike_events(rec, context)
            assert ours.size == stored.size >= 2, f"{path.name} {side}: {ours} vs {stored}"
            gap_frames = np.abs(ours - stored) * rec.point_rate_hz
            assert gap_frames.max() <= 5.0, f"{path.name} {side}: {ours} vs {stored}"

"""Tests of the .mot/.sto reader: both header dialects, units and every bad-input case."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from anklegait.data.opensim.storage import read_storage
from anklegait.data.schema import DataFormatError
from tests.data.opensim._opensim_synth import SHARED, gait, write_storage


def test_storage_dialect_degrees_yes(tmp_path: Path) -> None:
    t, q = gait(seconds=1.0)
    s = read_storage(write_storage(tmp_path / "a.mot", t, q, in_degrees="yes"))
    assert s.dialect == "storage" and s.in_degrees is True and s.angles_in_degrees
    assert s.rate_hz == pytest.approx(100.0)
    np.testing.assert_allclose(s.column("hip_flexion_r"), q["hip_flexion_r"], atol=1e-7)


def test_storage_dialect_radians(tmp_path: Path) -> None:
    t, q = gait(seconds=1.0)
    s = read_storage(write_storage(tmp_path / "a.sto", t, q, in_degrees="no"))
    assert s.in_degrees is False and not s.angles_in_degrees


def test_absent_in_degrees_means_degrees(tmp_path: Path) -> None:
    t, q = gait(seconds=1.0)
    s = read_storage(write_storage(tmp_path / "a.mot", t, q, in_degrees=None))
    assert s.in_degrees is None and s.angles_in_degrees


def test_simm_dialect_with_marker_columns(tmp_path: Path) -> None:
    t, q = gait(seconds=1.0, rate_hz=120.0)
    s = read_storage(write_storage(tmp_path / "a.mot", t, q, dialect="simm", extra=True))
    assert s.dialect == "simm" and s.in_degrees is None
    assert s.has("RASI_tx") and s.rate_hz == pytest.approx(120.0)


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "bad.mot"
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("version=1\ntime\ta\n0\t1\n", "no 'endheader'"),
        ("inDegrees=maybe\nendheader\ntime\ta\n0\t1\n", "unknown unit 'inDegrees=maybe'"),
        ("units=mm\nendheader\ntime\ta\n0\t1\n", "unknown unit 'units=mm'"),
        ("nRows=3\nendheader\ntime\ta\n0\t1\n0.01\t2\n", "announces 3 rows but only 2"),
        ("endheader\ntime\ta\tb\n0\t1\t2\n0.01\t2\n", "data row 2 (line 4) has 2 values"),
        ("endheader\ntime\ta\n0\tx\n", "non-numeric"),
        ("endheader\nframe\ta\n0\t1\n", "expected 'time'"),
        ("endheader\ntime\ta\n", "no data rows"),
        ("endheader\ntime\ta\n0\t1\n0\t2\n", "not strictly increasing"),
        ("endheader\ntime\ta\ta\n0\t1\t1\n", "duplicate column"),
    ],
)
def test_bad_input_names_file_and_problem(tmp_path: Path, text: str, message: str) -> None:
    path = _write(tmp_path, text)
    with pytest.raises(DataFormatError) as err:
        read_storage(path)
    assert str(path) in str(err.value) and message in str(err.value)


def test_missing_column_and_missing_file(tmp_path: Path) -> None:
    t, q = gait(seconds=1.0)
    s = read_storage(write_storage(tmp_path / "a.mot", t, q))
    with pytest.raises(DataFormatError, match="missing column 'knee_angle_x'"):
        s.column("knee_angle_x")
    with pytest.raises(DataFormatError, match="file not found"):
        read_storage(tmp_path / "nope.mot")


def test_shared_files_parse() -> None:
    if not SHARED.is_dir():
        pytest.skip(f"shared data not found at {SHARED}")
    ham = read_storage(SHARED / "HamnerDelp2013/subject01/ik/Run_2.mot")
    assert ham.dialect == "simm" and ham.angles_in_degrees and ham.has("LASI_tx")
    sch = read_storage(SHARED / "SchreiberMoissenet2019/2014001/ik/2014001_C1_01_ik_fulltrial.mot")
    assert sch.in_degrees is True and sch.rate_hz == pytest.approx(100.0)
    grf = read_storage(SHARED / "HamnerDelp2013/subject01/grf/Run_2_grf.mot")
    assert grf.rate_hz == pytest.approx(1000.0) and grf.has("R_ground_force_vy")

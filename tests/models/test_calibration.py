"""Clinic calibration: the speed line from belt speeds, the shank-based ankle offset, JSON."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from anklegait.data.schema import DataFormatError
from anklegait.models.calibration import (
    ClinicCalibration,
    fit_clinic_calibration,
    load_calibration,
    midstance_constant,
    save_calibration,
)
from tests.models.models_toydata import toy_trial


def _walk() -> pd.DataFrame:
    return pd.concat(
        [toy_trial("w", v, duration_s=3.0) for v in (1.0, 2.0, 3.0)], ignore_index=True
    )


def test_speed_line_recovers_a_gain_and_offset() -> None:
    walk = _walk()
    rng = np.random.default_rng(0)
    pred = pd.DataFrame(
        {
            "phase_pct": walk["phase_pct"],
            "speed_mps": (walk["speed_mps"] - 0.2) / 1.25 + rng.normal(0, 0.02, len(walk)),
            "ankle_angle_deg": walk["ankle_angle_deg"],
        }
    )
    cal = fit_clinic_calibration(walk.drop(columns=["phase_pct", "ankle_angle_deg"]), pred)
    assert cal.speed_gain == pytest.approx(1.25, abs=0.03)
    assert cal.speed_offset_mps == pytest.approx(0.2, abs=0.05)
    assert cal.speeds_mps == (1.0, 2.0, 3.0) and cal.ankle_offset_deg == 0.0
    fixed = cal.apply(pred)
    assert np.sqrt(np.mean((fixed["speed_mps"] - walk["speed_mps"]) ** 2)) < 0.05


def test_one_speed_fits_an_offset_only_and_ankle_offset_follows_the_shank() -> None:
    ref = _walk()
    k0, k1 = midstance_constant(ref)
    walk = toy_trial("w", 2.0, duration_s=3.0)
    walk["shank_angle_sagittal_deg"] -= 3.0  # this wearer leans the shank 3 deg further
    pred = pd.DataFrame({"phase_pct": walk["phase_pct"], "speed_mps": 1.9, "ankle_angle_deg": 0.0})
    truth_free = walk.drop(columns=["phase_pct", "ankle_angle_deg", "ankle_velocity_dps"])
    cal = fit_clinic_calibration(truth_free, pred, (k0, k1))
    assert cal.speed_gain == 1.0 and cal.speed_offset_mps == pytest.approx(0.1)
    base = fit_clinic_calibration(
        truth_free.assign(shank_angle_sagittal_deg=walk["shank_angle_sagittal_deg"] + 3.0),
        pred,
        (k0, k1),
    )
    assert cal.ankle_offset_deg - base.ankle_offset_deg == pytest.approx(3.0, abs=1e-6)


def test_json_round_trip_and_bad_files(tmp_path: Path) -> None:
    cal = ClinicCalibration(1.1, -0.05, 2.0, (1.0, 2.0))
    assert load_calibration(save_calibration(cal, tmp_path / "c.json")) == cal
    (tmp_path / "bad.json").write_text("{}")
    with pytest.raises(DataFormatError, match=r"bad\.json"):
        load_calibration(tmp_path / "bad.json")
    with pytest.raises(DataFormatError, match="speed_mps"):
        fit_clinic_calibration(_walk().drop(columns=["speed_mps"]), _walk())

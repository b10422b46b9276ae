import numpy as np
import pandas as pd
import pytest

from anklegait.data.schema import REQUIRED_COLUMNS, DataFormatError, validate_frame


def test_valid_frame_passes_unchanged(tiny_frame):
    before = tiny_frame.copy()
    validate_frame(tiny_frame)
    pd.testing.assert_frame_equal(tiny_frame, before)  # validation never edits the data


def test_missing_column_is_named(tiny_frame):
    with pytest.raises(DataFormatError, match=r"missing column.*speed_mps"):
        validate_frame(tiny_frame.drop(columns=["speed_mps"]), where="x.parquet")


def test_nan_in_imu_names_column_and_row(tiny_frame):
    tiny_frame.loc[7, "shank_rate_coronal_dps"] = np.nan
    with pytest.raises(DataFormatError, match=r"shank_rate_coronal_dps.*first at row 7"):
        validate_frame(tiny_frame)


def test_nan_label_allowed_only_outside_valid_strides(tiny_frame):
    invalid_row = int(np.flatnonzero(~tiny_frame["stride_valid"].to_numpy())[0])
    tiny_frame.loc[invalid_row, "ankle_angle_deg"] = np.nan
    validate_frame(tiny_frame)
    valid_row = int(np.flatnonzero(tiny_frame["stride_valid"].to_numpy())[0])
    tiny_frame.loc[valid_row, "ankle_angle_deg"] = np.inf
    with pytest.raises(DataFormatError, match="ankle_angle_deg"):
        validate_frame(tiny_frame)


def test_phase_range_and_categories(tiny_frame):
    bad = tiny_frame.copy()
    bad.loc[bad["stride_valid"], "phase_pct"] += 150
    with pytest.raises(DataFormatError, match="phase_pct"):
        validate_frame(bad)
    bad = tiny_frame.copy()
    bad["task"] = "hop"
    with pytest.raises(DataFormatError, match="task"):
        validate_frame(bad)


def test_required_columns_are_the_public_contract():
    assert REQUIRED_COLUMNS[:5] == ("subject", "trial", "task", "side", "time_s")
    assert "stride_valid" in REQUIRED_COLUMNS and len(REQUIRED_COLUMNS) == 16

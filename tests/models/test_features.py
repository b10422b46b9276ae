"""Phase rate, normalisation, input checks."""

from __future__ import annotations

import numpy as np
import pytest

from anklegait.data.schema import IMU_COLUMNS, DataFormatError
from anklegait.models.features import Normalizer, check_frame, phase_rate_pct_s
from tests.models.models_toydata import toy_trial


def test_phase_rate_is_cadence_times_100() -> None:
    frame = toy_trial("a", 2.0)
    rate = phase_rate_pct_s(frame)
    assert np.allclose(rate, 100 * (0.7 + 0.25 * 2.0), rtol=1e-6)


def test_normalizer_round_trip_and_constant_column() -> None:
    values = np.column_stack([np.arange(10.0), np.full(10, 3.0)])
    norm = Normalizer.fit(values)
    z = norm.apply(values)
    assert abs(float(z[:, 0].mean())) < 1e-6 and norm.scale[1] == 1.0
    assert np.allclose(norm.invert(z), values, atol=1e-5)
    assert Normalizer.from_dict(norm.to_dict()) == norm


def test_check_frame_names_the_problem() -> None:
    frame = toy_trial("a", 1.0)
    with pytest.raises(DataFormatError, match=r"missing column.*shank_rate_sagittal_dps"):
        check_frame(frame.drop(columns=[IMU_COLUMNS[3]]))
    bad = frame.copy()
    bad.loc[7, IMU_COLUMNS[1]] = np.inf
    with pytest.raises(DataFormatError, match=r"shank_angle_coronal_deg.*first at row 7"):
        check_frame(bad)
    with pytest.raises(DataFormatError, match="no samples"):
        check_frame(frame.iloc[:0])

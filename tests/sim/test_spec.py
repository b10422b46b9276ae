"""Table 1 from the components, and the demand check."""

from __future__ import annotations

import numpy as np
import pytest

from anklegait.sim.ankle_load import load_ankle_load
from anklegait.sim.components import default_prosthesis
from anklegait.sim.spec import demands, derive_spec, envelope_ok


def test_table1_torques_match_the_paper() -> None:
    s = derive_spec(default_prosthesis())
    assert s.continuous_torque_paper_ratio_nm == pytest.approx(82.8)
    assert s.peak_torque_paper_ratio_nm == pytest.approx(220.8)
    # exact 83/18 ratio: 0.24 % above the paper's rounding
    assert s.continuous_torque_nm == pytest.approx(82.8, rel=0.005)
    assert s.peak_torque_nm == pytest.approx(220.8, rel=0.005)


def test_torque_constant_and_speed() -> None:
    s = derive_spec(default_prosthesis())
    assert s.kv_rpm_per_v == pytest.approx(100.0)
    # KV100 at 24 V: 2400 rpm / 41.5 = 6.06 rad/s no-load; the paper's 5.65 lies between
    # the no-load and the rated-torque speeds
    assert s.peak_speed_rad_s == pytest.approx(2400 * 2 * np.pi / 60 / (9 * 83 / 18), rel=1e-9)
    assert s.speed_at_rated_torque_rad_s < 5.75 < s.peak_speed_rad_s
    paper = derive_spec(default_prosthesis().with_kt(0.16))
    assert paper.torque_constant_nm_per_a == 0.16
    assert paper.peak_speed_rad_s < 4.0  # the paper's Kt cannot give its own peak speed


def test_envelope() -> None:
    p = default_prosthesis()
    s = derive_spec(p)
    ok = envelope_ok(p, np.array([0.0, 100.0, 0.0, 300.0]),
                     np.array([0.0, 1.0, s.peak_speed_rad_s * 1.01, 0.0]))  # fmt: skip
    assert ok.tolist() == [True, True, False, False]


def test_demands_consistent() -> None:
    p = default_prosthesis()
    dem = demands(p, load_ankle_load(), 75.0, speeds_mps=(1.2, 3.9))
    s = derive_spec(p)
    for d in dem:
        assert d.meets_peak_torque == (d.peak_torque_nm <= s.peak_torque_nm)
        assert d.meets_peak_speed == (d.peak_speed_rad_s <= s.peak_speed_rad_s)
        assert 0.0 <= d.envelope_fraction <= 1.0
    heavy = demands(p, load_ankle_load(), 150.0, speeds_mps=(1.2,))[0]
    assert heavy.peak_torque_nm == pytest.approx(2 * dem[0].peak_torque_nm)

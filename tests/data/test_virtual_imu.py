import numpy as np
import pytest

from anklegait.data.rotations import rot
from anklegait.data.schema import IMU_COLUMNS
from anklegait.data.virtual_imu import TYPICAL_NOISE, ImuNoise, VirtualImu


def _swing(n=500, rate_hz=100.0):
    t = np.arange(n) / rate_hz
    sag = np.deg2rad(25 * np.sin(2 * np.pi * t))
    cor = np.deg2rad(3 * np.sin(2 * np.pi * t + 1))
    R = rot("z", sag) @ rot("x", cor)
    return t, R, np.rad2deg(sag), np.rad2deg(cor)


def test_sagittal_swing_is_read_back():
    t, R, sag, cor = _swing()
    out = VirtualImu().measure(R, t)
    assert list(out) == list(IMU_COLUMNS)
    np.testing.assert_allclose(out["shank_angle_sagittal_deg"], sag, atol=1e-9)
    np.testing.assert_allclose(out["shank_angle_coronal_deg"], cor, atol=1e-9)
    expected_rate = np.gradient(sag, t)
    interior = slice(5, -5)
    assert np.max(np.abs(out["shank_rate_sagittal_dps"] - expected_rate)[interior]) < 3.0


def test_heading_is_removed():
    t, R, sag, _ = _swing()
    heading = np.deg2rad(87.0)
    turned = rot("y", heading) @ R
    out = VirtualImu().measure(turned, t, heading_rad=heading)
    np.testing.assert_allclose(out["shank_angle_sagittal_deg"], sag, atol=1e-9)


def test_left_leg_is_mirrored():
    t, R, _, _ = _swing()
    M = np.diag([1.0, 1.0, -1.0])
    right = VirtualImu().measure(R, t, side="right")
    left = VirtualImu().measure(M @ R @ M, t, side="left")
    for name in IMU_COLUMNS:
        np.testing.assert_allclose(left[name], right[name], atol=1e-9)
    with pytest.raises(ValueError, match="side"):
        VirtualImu().measure(R, t, side="middle")


def test_mounting_rotation_offsets_angles():
    t, _, sag, _ = _swing()
    R = rot("z", np.deg2rad(sag))  # a pure sagittal swing: the mounting pitch simply adds
    out = VirtualImu(mount_zxy_deg=(5.0, 0.0, 0.0)).measure(R, t)
    np.testing.assert_allclose(out["shank_angle_sagittal_deg"], sag + 5.0, atol=1e-9)


def test_noise_is_seeded_and_validated():
    t, R, sag, _ = _swing()
    imu = VirtualImu(noise=TYPICAL_NOISE)
    a = imu.measure(R, t, rng=np.random.default_rng(3))
    b = imu.measure(R, t, rng=np.random.default_rng(3))
    np.testing.assert_array_equal(a["shank_rate_sagittal_dps"], b["shank_rate_sagittal_dps"])
    err = a["shank_angle_sagittal_deg"] - sag
    assert 0.05 < err.std() < 1.0
    with pytest.raises(ValueError, match="Generator"):
        imu.measure(R, t)
    with pytest.raises(ValueError, match="rate_noise_dps"):
        ImuNoise(rate_noise_dps=-1.0)

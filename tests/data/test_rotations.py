import numpy as np

from anklegait.data.rotations import axis_angle, body_angular_velocity, euler_zxy, rot, so3_log


def test_euler_zxy_inverts_composition():
    rng = np.random.default_rng(0)
    angles = rng.uniform(-1.2, 1.2, (50, 3))
    R = rot("z", angles[:, 0]) @ rot("x", angles[:, 1]) @ rot("y", angles[:, 2])
    np.testing.assert_allclose(euler_zxy(R), angles, atol=1e-12)


def test_axis_angle_matches_principal_rotations():
    np.testing.assert_allclose(axis_angle(np.array([0, 0, 2.0]), 0.3), rot("z", 0.3), atol=1e-12)
    np.testing.assert_allclose(so3_log(rot("x", 0.7)), [0.7, 0, 0], atol=1e-12)


def test_body_rate_of_constant_spin():
    t = np.linspace(0, 1, 101)
    R = rot("y", 0.4) @ rot("z", 2.0 * t)  # body-frame spin about z at 2 rad/s
    omega = body_angular_velocity(R, t)
    np.testing.assert_allclose(omega, np.tile([0, 0, 2.0], (101, 1)), atol=1e-9)

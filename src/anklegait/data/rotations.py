"""Vectorised rotation helpers (OpenSim conventions: X forward, Y up, Z to the right)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from anklegait.errors import ParameterError

Array = NDArray[np.float64]


def rot(axis: str, angle_rad: Array | float) -> Array:
    """Rotation matrices about a principal axis ``'x'``, ``'y'`` or ``'z'``; shape (..., 3, 3)."""
    a = np.asarray(angle_rad, dtype=float)
    c, s = np.cos(a), np.sin(a)
    one, zero = np.ones_like(a), np.zeros_like(a)
    if axis == "x":
        rows = [[one, zero, zero], [zero, c, -s], [zero, s, c]]
    elif axis == "y":
        rows = [[c, zero, s], [zero, one, zero], [-s, zero, c]]
    elif axis == "z":
        rows = [[c, -s, zero], [s, c, zero], [zero, zero, one]]
    else:
        raise ParameterError(f"axis must be 'x', 'y' or 'z', got {axis!r}")
    return np.stack([np.stack(r, axis=-1) for r in rows], axis=-2)


def axis_angle(axis: Array, angle_rad: Array | float) -> Array:
    """Rotation about an arbitrary unit ``axis`` (3,) by ``angle_rad`` (...,) (Rodrigues)."""
    k = np.asarray(axis, dtype=float)
    k = k / np.linalg.norm(k)
    a = np.asarray(angle_rad, dtype=float)[..., None, None]
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + np.sin(a) * K + (1.0 - np.cos(a)) * (K @ K)


def euler_zxy(R: Array) -> Array:
    """Body-fixed Z-X-Y angles (rad) with ``R = Rz(a) @ Rx(b) @ Ry(c)``; returns (..., 3)."""
    b = np.arcsin(np.clip(R[..., 2, 1], -1.0, 1.0))
    a = np.arctan2(-R[..., 0, 1], R[..., 1, 1])
    c = np.arctan2(-R[..., 2, 0], R[..., 2, 2])
    return np.stack([a, b, c], axis=-1)


def so3_log(R: Array) -> Array:
    """Rotation vectors (rad) of rotation matrices (..., 3, 3)."""
    cos = np.clip((np.trace(R, axis1=-2, axis2=-1) - 1.0) / 2.0, -1.0, 1.0)
    angle = np.arccos(cos)
    vee = np.stack(
        [R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], R[..., 1, 0] - R[..., 0, 1]],
        axis=-1,
    )
    sin = np.sin(angle)
    small = sin < 1e-9
    scale = np.where(small, 0.5, angle / (2.0 * np.where(small, 1.0, sin)))
    return vee * scale[..., None]


def body_angular_velocity(R: Array, time_s: Array) -> Array:
    """Angular velocity (rad/s) in the body frame of orientations ``R`` (N, 3, 3) sampled at
    ``time_s`` (N,): what a gyroscope fixed to the body reports. Central differences of the
    relative rotation, one-sided at the ends."""
    n = R.shape[0]
    if n < 2:
        return np.zeros((n, 3))
    A, B = R[:-1], R[1:]
    # relative rotation rel = A^T B; only its trace and skew part are needed (elementwise,
    # much faster than a batched 3x3 product)
    trace = np.einsum("nij,nij->n", A, B)

    def rel(i: int, j: int) -> Array:
        return A[:, 0, i] * B[:, 0, j] + A[:, 1, i] * B[:, 1, j] + A[:, 2, i] * B[:, 2, j]

    vee = np.stack([rel(2, 1) - rel(1, 2), rel(0, 2) - rel(2, 0), rel(1, 0) - rel(0, 1)], axis=-1)
    angle = np.arccos(np.clip((trace - 1.0) / 2.0, -1.0, 1.0))
    sin = np.sin(angle)
    small = sin < 1e-9
    scale = np.where(small, 0.5, angle / (2.0 * np.where(small, 1.0, sin)))
    dt = np.diff(np.asarray(time_s, dtype=float))
    omega_mid = vee * (scale / dt)[:, None]
    omega = np.empty((n, 3))
    omega[0] = omega_mid[0]
    omega[-1] = omega_mid[-1]
    omega[1:-1] = 0.5 * (omega_mid[:-1] + omega_mid[1:])
    return omega

"""Forward kinematics of the leg from the pelvis to the tibia (OpenSim axes: x forward,
y up, z right), as for a right leg:

    R_travel_tibia = Rz(tilt) Rx(list) Ry(rotation) Rz(hip_flexion) Rx(hip_adduction)
                     Ry(hip_rotation) Rz(-knee_flexion) R_offset

``R_offset`` is a constant rotation absorbing the difference between this simple chain and a
musculoskeletal model's tibia frame (joint-axis tilts, the knee's coupled motion).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from anklegait.data.rotations import rot
from anklegait.errors import ParameterError

Array = NDArray[np.float64]

#: The optional dataset columns holding the chain's joint angles (deg), in chain order.
CHAIN_COLUMNS: tuple[str, ...] = (
    "pelvis_tilt_deg",
    "pelvis_list_deg",
    "pelvis_rotation_deg",
    "hip_flexion_deg",
    "hip_adduction_deg",
    "hip_rotation_deg",
    "knee_angle_deg",
)
_AXES = ("z", "x", "y", "z", "x", "y", "z")
_SIGNS = (1.0, 1.0, 1.0, 1.0, 1.0, 1.0, -1.0)


def offset_matrix(offset_zxy_deg: tuple[float, float, float] | Array) -> Array:
    """The tibia offset rotation ``Rz(a) Rx(b) Ry(c)`` from Z-X-Y angles (deg), (3,) or (N, 3)."""
    a, b, c = np.moveaxis(np.deg2rad(np.asarray(offset_zxy_deg, dtype=float)), -1, 0)
    return rot("z", a) @ rot("x", b) @ rot("y", c)


def _post_rotate(R: Array, axis: str, angle_rad: Array, tmp: Array) -> None:
    """In place ``R <- R @ R_axis(angle)`` for ``R`` laid out (3, 3, N): two columns change
    (``tmp`` is scratch of shape (3, N))."""
    i, j = {"x": (1, 2), "y": (2, 0), "z": (0, 1)}[axis]
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    old_i = R[:, i].copy()
    R[:, i] *= c
    np.multiply(R[:, j], s, out=tmp)
    R[:, i] += tmp
    R[:, j] *= c
    np.multiply(old_i, s, out=tmp)
    R[:, j] -= tmp


def _chain(q_rad: Array, n_joints: int, extra: Array | None = None) -> Array:
    """Compose the chain's first ``n_joints`` rotations (then ``extra`` Z-X-Y angles, rad,
    (N, 3)); returns (N, 3, 3)."""
    n = q_rad.shape[0]
    R = np.zeros((3, 3, n))
    c, s = np.cos(q_rad[:, 0]), np.sin(q_rad[:, 0])  # the first rotation, Rz, directly
    R[0, 0], R[0, 1], R[1, 0], R[1, 1], R[2, 2] = c, -s, s, c, 1.0
    tmp = np.empty((3, n))
    for k in range(1, n_joints):
        _post_rotate(R, _AXES[k], _SIGNS[k] * q_rad[:, k], tmp)
    if extra is not None:
        for k, axis in enumerate("zxy"):
            _post_rotate(R, axis, extra[:, k], tmp)
    return np.ascontiguousarray(R.transpose(2, 0, 1))


def thigh_orientation(chain_deg: Array) -> Array:
    """Femur orientations (N, 3, 3) in the travel frame from chain angles (N, >=6) in deg."""
    return _chain(np.deg2rad(np.asarray(chain_deg, dtype=float)), 6)


def tibia_orientation(
    chain_deg: Array, offset_zxy_deg: tuple[float, float, float] | Array = (0.0, 0.0, 0.0)
) -> Array:
    """Tibia orientations (N, 3, 3) in the travel frame from the seven chain angles
    (N, 7) in deg (order :data:`CHAIN_COLUMNS`, knee flexion positive); the offset is (3,)
    or per sample (N, 3)."""
    q = np.asarray(chain_deg, dtype=float)
    if q.ndim != 2 or q.shape[1] != 7:
        raise ParameterError(f"chain angles must have shape (N, 7), got {q.shape}")
    off = np.deg2rad(np.asarray(offset_zxy_deg, dtype=float))
    if not off.any():
        return _chain(np.deg2rad(q), 7)
    return _chain(np.deg2rad(q), 7, np.broadcast_to(off, (q.shape[0], 3)))

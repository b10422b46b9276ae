"""A virtual shank IMU: what a sensor strapped to the tibia reports, from its orientation.

Conventions (documented in ``docs/data-format.md``): the travel frame has x along the
direction of travel, y up, z to the right. The shank angles are body-fixed Z-X-Y Euler
angles of the sensor in the travel frame:

- sagittal (about z): positive when the distal end of the shank is ahead of the knee;
- coronal (about x): positive when the distal end moves medially;
- transverse (about the shank's long axis y): positive for internal rotation.

The rates are the gyroscope's body-frame angular velocity (deg/s) about the same sensor
axes. Left-leg signals are mirrored about the sagittal plane so both legs read alike.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from anklegait.data.rotations import body_angular_velocity, euler_zxy, rot
from anklegait.data.schema import IMU_COLUMNS
from anklegait.errors import ParameterError

Array = NDArray[np.float64]


@dataclass(frozen=True)
class ImuNoise:
    """Sensor error model; all zero means an ideal sensor.

    - ``angle_noise_deg``: white noise (sd, deg) on each fused angle;
    - ``rate_noise_dps``: gyroscope white noise (sd, deg/s);
    - ``rate_bias_dps``: sd of a constant per-trial gyroscope bias (deg/s);
    - ``yaw_drift_dps``: sd of a constant per-trial drift rate (deg/s) of the transverse
      angle, since a 6-axis fusion has no heading reference;
    - ``angle_bias_deg``: sd of a constant per-trial angle offset (deg), e.g. from strapping.
    """

    angle_noise_deg: float = 0.0
    rate_noise_dps: float = 0.0
    rate_bias_dps: float = 0.0
    yaw_drift_dps: float = 0.0
    angle_bias_deg: float = 0.0

    def __post_init__(self) -> None:
        for name, value in self.__dict__.items():
            if not np.isfinite(value) or value < 0:
                raise ParameterError(f"ImuNoise.{name} must be finite and >= 0, got {value}")

    @property
    def is_ideal(self) -> bool:
        """True when every error term is zero."""
        return all(v == 0 for v in self.__dict__.values())


#: A consumer-grade IMU such as the CMP10A at 100 Hz (datasheet-order figures).
TYPICAL_NOISE = ImuNoise(
    angle_noise_deg=0.2,
    rate_noise_dps=0.5,
    rate_bias_dps=0.3,
    yaw_drift_dps=0.05,
    angle_bias_deg=1.0,
)


@dataclass(frozen=True)
class VirtualImu:
    """Converts tibia orientations in ground into the six shank IMU signals.

    ``mount_zxy_deg`` is the sensor's orientation on the tibia (Z-X-Y Euler, deg).
    """

    mount_zxy_deg: tuple[float, float, float] = (0.0, 0.0, 0.0)
    noise: ImuNoise = field(default_factory=ImuNoise)

    def mount_matrix(self) -> Array:
        """Rotation of the sensor frame relative to the tibia frame."""
        a, b, c = np.deg2rad(self.mount_zxy_deg)
        return rot("z", a) @ rot("x", b) @ rot("y", c)

    def measure(
        self,
        R_ground_tibia: Array,
        time_s: Array,
        heading_rad: Array | float = 0.0,
        side: str = "right",
        rng: np.random.Generator | None = None,
    ) -> dict[str, Array]:
        """The six signals for orientations (N, 3, 3) at ``time_s`` (N,).

        ``heading_rad`` is the direction of travel as a rotation about ground y (0 = +x).
        """
        R_gs = np.asarray(R_ground_tibia, dtype=float) @ self.mount_matrix()
        heading = np.asarray(heading_rad, dtype=float)
        if heading.ndim == 0:  # one heading for the whole trial: one matrix, broadcast
            R_ts = rot("y", float(heading)).T @ R_gs
        else:
            R_ts = np.swapaxes(rot("y", heading), -1, -2) @ R_gs
        angles = np.rad2deg(np.unwrap(euler_zxy(R_ts), axis=0))
        rates = np.rad2deg(body_angular_velocity(R_ts, time_s))
        # sensor axes x (forward), y (long axis), z (lateral) -> planes coronal, transverse,
        # sagittal; order both as (sagittal, coronal, transverse)
        rates = rates[:, [2, 0, 1]]
        if side == "left":
            angles[:, 1:] *= -1.0
            rates[:, 1:] *= -1.0
        elif side != "right":
            raise ParameterError(f"side must be 'right' or 'left', got {side!r}")
        if not self.noise.is_ideal:
            angles, rates = self._add_noise(angles, rates, np.asarray(time_s, float), rng)
        signals = np.concatenate([angles, rates], axis=1)
        return {name: signals[:, i] for i, name in enumerate(IMU_COLUMNS)}

    def _add_noise(
        self, angles: Array, rates: Array, time_s: Array, rng: np.random.Generator | None
    ) -> tuple[Array, Array]:
        if rng is None:
            raise ParameterError("a seeded numpy Generator is required when the noise model is on")
        nz = self.noise
        n = angles.shape[0]
        angles = (
            angles
            + rng.normal(0.0, nz.angle_bias_deg, 3)
            + rng.normal(0.0, nz.angle_noise_deg, (n, 3))
        )
        angles[:, 2] += rng.normal(0.0, nz.yaw_drift_dps) * (time_s - time_s[0])
        rates = (
            rates
            + rng.normal(0.0, nz.rate_bias_dps, 3)
            + rng.normal(0.0, nz.rate_noise_dps, (n, 3))
        )
        return angles, rates

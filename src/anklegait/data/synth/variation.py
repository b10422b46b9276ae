"""Inter-subject and stride-to-stride variation of the synthetic gait.

Variation acts on *channels*: in the sagittal plane on segment angles (pelvis tilt, thigh =
tilt + hip flexion, shank = thigh - knee flexion) and the ankle angle, so that an offset of
the shank does not also tilt the pelvis; out of the sagittal plane on the joint angles.
Each channel ``c`` of a subject/stride becomes ``mean_c + gain * (c - mean_c) + offset``,
with ``mean_c`` its cycle mean at that speed. Timing varies by a phase shift of all curves
(subject and stride), a per-subject cadence factor (leg length by Froude scaling and a
residual) and a per-stride duration factor. Stride values are held over a stride and blend
smoothly into the next stride's over the last ``STRIDE_BLEND`` of the cycle (late swing).
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any

import numpy as np
from numpy.typing import NDArray

from anklegait.errors import ParameterError

Array = NDArray[np.float64]
FloatArray = NDArray[np.floating[Any]]

#: Variation channels (see module docstring).
CHANNELS: tuple[str, ...] = (
    "pelvis_tilt",
    "thigh",
    "shank",
    "ankle",
    "pelvis_list",
    "pelvis_rotation",
    "hip_adduction",
    "hip_rotation",
)
#: Fraction of the cycle (its end) over which one stride's values blend into the next's.
STRIDE_BLEND = 0.2
_PER_CHANNEL = (
    "subject_offset_sd_deg",
    "subject_gain_sd",
    "stride_offset_sd_deg",
    "stride_gain_sd",
)


_NOT_SCALED = {
    "leg_length_mean_m",
    "leg_length_sd_m",
    "stride_slow_speed_mps",
    "stride_slow_gain",
    "stride_fast_speed_mps",
    "stride_fast_gain",
}


def _channel_tuple(value: Any, name: str) -> tuple[float, ...]:
    vals = tuple(float(v) for v in value)
    if len(vals) != len(CHANNELS):
        raise ParameterError(f"VariationModel.{name} needs {len(CHANNELS)} values ({CHANNELS})")
    return vals


@dataclass(frozen=True)
class VariationModel:
    """Standard deviations of the variation model (units in the names; gains are fractions).

    Per channel (order :data:`CHANNELS`): subject offset (deg) and gain, stride offset (deg)
    and gain. Timing: subject and stride phase shift (% of the cycle), leg length (m, mean and
    sd; cadence scales as ``sqrt(L0 / L)`` at the Froude-equivalent speed), residual subject
    cadence factor and stride duration (coefficients of variation).
    """

    subject_offset_sd_deg: tuple[float, ...] = (2.5, 2.5, 2.5, 3.0, 1.0, 1.5, 1.5, 3.0)
    subject_gain_sd: tuple[float, ...] = (0.1, 0.08, 0.06, 0.12, 0.15, 0.15, 0.15, 0.2)
    stride_offset_sd_deg: tuple[float, ...] = (0.5, 0.8, 0.8, 1.0, 0.4, 0.8, 0.6, 1.0)
    stride_gain_sd: tuple[float, ...] = (0.05, 0.03, 0.03, 0.05, 0.06, 0.06, 0.06, 0.08)
    subject_phase_shift_sd_pct: float = 1.0
    stride_phase_shift_sd_pct: float = 0.7
    leg_length_mean_m: float = 0.9
    leg_length_sd_m: float = 0.045
    subject_cadence_cv: float = 0.03
    stride_duration_cv: float = 0.015
    stride_slow_speed_mps: float = 1.0
    stride_slow_gain: float = 0.0
    stride_fast_speed_mps: float = 4.0
    stride_fast_gain: float = 0.0

    def __post_init__(self) -> None:
        for name in _PER_CHANNEL:
            vals = _channel_tuple(getattr(self, name), name)
            if any(not np.isfinite(v) or v < 0 for v in vals):
                raise ParameterError(f"VariationModel.{name} must be finite and >= 0")
            object.__setattr__(self, name, vals)
        for f in fields(self):
            if f.name in _PER_CHANNEL:
                continue
            value = float(getattr(self, f.name))
            if not np.isfinite(value) or value < 0:
                raise ParameterError(
                    f"VariationModel.{f.name} must be finite and >= 0, got {value}"
                )
        if self.leg_length_mean_m <= 0.3:
            raise ParameterError("VariationModel.leg_length_mean_m must be > 0.3 m")
        if self.stride_duration_cv > 0.2 or self.subject_cadence_cv > 0.3:
            raise ParameterError(
                "VariationModel: cadence/duration variation must be small (< 20 %)"
            )

    def stride_multiplier(self, speed_mps: Array) -> Array:
        """Factor on the stride-to-stride sds: ``1 + g_slow * max(0, 1 - v / v_slow)
        + g_fast * max(0, v / v_fast - 1)``."""
        v = np.asarray(speed_mps, dtype=float)
        slow = np.maximum(0.0, 1.0 - v / max(self.stride_slow_speed_mps, 1e-6))
        fast = np.maximum(0.0, v / max(self.stride_fast_speed_mps, 1e-6) - 1.0)
        return np.asarray(1.0 + self.stride_slow_gain * slow + self.stride_fast_gain * fast)

    def scaled(self, factor: float) -> VariationModel:
        """The same model with every standard deviation except leg length times ``factor``."""
        data = self.to_dict()
        for key, value in data.items():
            if key in _NOT_SCALED:
                continue
            data[key] = [v * factor for v in value] if isinstance(value, list) else value * factor
        return VariationModel.from_dict(data)

    def array(self, name: str) -> Array:
        """A per-channel field as an array (len(CHANNELS),)."""
        return np.asarray(getattr(self, name), dtype=float)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready representation."""
        return {
            f.name: list(getattr(self, f.name)) if f.name in _PER_CHANNEL else getattr(self, f.name)
            for f in fields(self)
        }

    @staticmethod
    def from_dict(data: dict[str, Any], where: str = "variation") -> VariationModel:
        """Build from :meth:`to_dict` output (missing fields take the defaults)."""
        known = {f.name for f in fields(VariationModel)}
        unknown = set(data) - known
        if unknown:
            raise ParameterError(f"{where}: unknown variation field(s) {sorted(unknown)}")
        kwargs: dict[str, Any] = {
            k: tuple(v) if k in _PER_CHANNEL else float(v) for k, v in data.items()
        }
        return VariationModel(**kwargs)


#: The linear map joints (template order) -> channels: pt, pt + hf, pt + hf - knee, ankle,
#: list, rotation, hip adduction, hip rotation.
JOINTS_TO_CHANNELS = np.array(
    [
        [1, 0, 0, 0, 0, 0, 0, 0],
        [1, 0, 0, 1, 0, 0, 0, 0],
        [1, 0, 0, 1, 0, 0, -1, 0],
        [0, 0, 0, 0, 0, 0, 0, 1],
        [0, 1, 0, 0, 0, 0, 0, 0],
        [0, 0, 1, 0, 0, 0, 0, 0],
        [0, 0, 0, 0, 1, 0, 0, 0],
        [0, 0, 0, 0, 0, 1, 0, 0],
    ],
    dtype=float,
)
CHANNELS_TO_JOINTS = np.linalg.inv(JOINTS_TO_CHANNELS)


def joints_to_channels(q: Array) -> Array:
    """Joint angles (8, ...) in template order -> variation channels (8, ...) (row layout)."""
    return np.asarray(np.tensordot(JOINTS_TO_CHANNELS.astype(q.dtype), q, axes=1))


def channels_to_joints(c: Array) -> Array:
    """Inverse of :func:`joints_to_channels`."""
    return np.asarray(np.tensordot(CHANNELS_TO_JOINTS.astype(c.dtype), c, axes=1))


def stride_blend(frac: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Weight of the next stride's values within a stride (0 until 1 - STRIDE_BLEND, then a
    smoothstep to 1 at the next heel strike) and its derivative wrt phase (per cycle)."""
    f = np.asarray(frac)
    f = f if f.dtype in (np.float32, np.float64) else f.astype(float)
    x = np.clip((f - (1.0 - STRIDE_BLEND)) / STRIDE_BLEND, 0, 1)
    return x * x * (3.0 - 2.0 * x), 6.0 * x * (1.0 - x) / STRIDE_BLEND

"""One recording's IK coordinates on the output grid, its heading and its pelvis speed."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from anklegait.data.opensim.kinematics import BodyPose
from anklegait.data.opensim.legs import PELVIS_COORDS, Leg
from anklegait.data.opensim.manifest import TrialSpec
from anklegait.data.opensim.model import OsimModel
from anklegait.data.opensim.options import ImportOptions
from anklegait.data.opensim.signals import lowpass, resample, uniform_grid
from anklegait.data.opensim.storage import Storage, read_storage
from anklegait.data.schema import DataFormatError

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Recording:
    """IK coordinates of one recording resampled onto the output grid."""

    time_s: Array
    q: dict[str, Array]  # SI units (rad, m), resampled
    q_deg: dict[str, Array]  # rotational coordinates in degrees, resampled
    native_rate_hz: float


def coordinates_si(storage: Storage, model: OsimModel) -> dict[str, Array]:
    """Model coordinates present in the IK file, in rad (rotational) and m (translational);
    non-coordinate columns (markers ...) are left out."""
    out: dict[str, Array] = {}
    for name in storage.columns:
        coord = model.coordinates.get(name)
        if coord is None:
            continue
        values = storage.column(name)
        if coord.motion_type == "rotational" and storage.angles_in_degrees:
            values = np.deg2rad(values)
        out[name] = values
    return out


def load_recording(
    spec: TrialSpec, model: OsimModel, legs: list[Leg], opt: ImportOptions
) -> Recording:
    """Read, check, low-pass and resample the IK coordinates of ``spec``."""
    storage = read_storage(spec.ik)
    needed = [*PELVIS_COORDS, *[c for leg in legs for c in leg.coordinates]]
    missing = [c for c in needed if not storage.has(c)]
    if missing:
        raise DataFormatError(f"{spec.ik}: missing coordinate column(s) {', '.join(missing)}")
    if storage.time_s.size < 10:
        raise DataFormatError(f"{spec.ik}: only {storage.time_s.size} rows; too short")
    q_native = coordinates_si(storage, model)
    rate = storage.rate_hz
    grid = uniform_grid(storage.time_s, opt.rate_hz)
    q: dict[str, Array] = {}
    for name, values in q_native.items():
        rotational = model.coordinates[name].motion_type == "rotational"
        v = np.unwrap(values) if rotational else values
        cutoff = (
            opt.lowpass_hz if opt.lowpass_hz is None else min(opt.lowpass_hz, 0.45 * opt.rate_hz)
        )
        q[name] = resample(storage.time_s, lowpass(v, rate, cutoff), grid)
    q_deg = {
        k: np.rad2deg(v) for k, v in q.items() if model.coordinates[k].motion_type == "rotational"
    }
    return Recording(grid, q, q_deg, rate)


def heading_from_pelvis(
    pelvis: BodyPose, treadmill: bool, min_travel_m: float
) -> tuple[float, str]:
    """Direction of travel (rad about ground y, 0 = +x) and how it was found."""
    disp = pelvis.p[-1] - pelvis.p[0]
    travel = float(np.hypot(disp[0], disp[2]))
    if not treadmill and travel >= min_travel_m:
        return float(np.arctan2(-disp[2], disp[0])), "pelvis displacement"
    forward = pelvis.R[:, :, 0]  # pelvis x axis in ground
    yaw = np.arctan2(-forward[:, 2], forward[:, 0])
    return float(np.angle(np.mean(np.exp(1j * yaw)))), "pelvis forward axis"


def pelvis_speed(pelvis: BodyPose, rate_hz: float) -> float:
    """Mean horizontal speed (m/s) of the pelvis origin (positions low-passed at 2 Hz to
    remove the step-to-step sway before differentiating)."""
    xz = lowpass(pelvis.p[:, [0, 2]], rate_hz, 2.0)
    v = np.gradient(xz, 1.0 / rate_hz, axis=0)
    return float(np.mean(np.hypot(v[:, 0], v[:, 1])))

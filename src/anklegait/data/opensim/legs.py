"""Names of the leg's coordinates and bodies in an OpenSim gait model, and sign detection.

The defaults follow the naming shared by Gait2392, Rajagopal 2016, Lai-Arnold and Hamner
models (``hip_flexion_r``, ``tibia_r``, ``calcn_r`` ...); the tibia and foot are found
through the joints that own the knee and ankle coordinates, so renamed bodies still work.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from anklegait.data.opensim.model import OsimModel
from anklegait.data.schema import DataFormatError

PELVIS_COORDS: tuple[str, ...] = (
    "pelvis_tilt",
    "pelvis_list",
    "pelvis_rotation",
    "pelvis_tx",
    "pelvis_ty",
    "pelvis_tz",
)


@dataclass(frozen=True)
class Leg:
    """Coordinate and body names of one leg of a model."""

    side: str
    hip_flexion: str
    hip_adduction: str
    hip_rotation: str
    knee: str
    ankle: str
    pelvis: str
    tibia: str
    foot: str
    knee_flexion_sign: float

    @property
    def coordinates(self) -> tuple[str, ...]:
        """The coordinates the importer needs from the IK file for this leg."""
        return (self.hip_flexion, self.hip_adduction, self.hip_rotation, self.knee, self.ankle)


def leg_of(model: OsimModel, side: str) -> Leg:
    """Resolve the names of ``side`` ('right'/'left') in ``model``."""
    s = {"right": "r", "left": "l"}[side]
    names = {
        "hip_flexion": f"hip_flexion_{s}",
        "hip_adduction": f"hip_adduction_{s}",
        "hip_rotation": f"hip_rotation_{s}",
        "knee": f"knee_angle_{s}",
        "ankle": f"ankle_angle_{s}",
    }
    for coord in [*names.values(), *PELVIS_COORDS]:
        if coord not in model.coordinates:
            raise DataFormatError(f"{model.path}: model has no coordinate '{coord}'")
    tibia = model.joint_of(names["knee"]).child
    talus = model.joint_of(names["ankle"]).child
    foot = f"calcn_{s}" if f"calcn_{s}" in model.joints else talus
    pelvis = model.joint_of("pelvis_tilt").child
    sign = knee_flexion_sign(model, names["knee"], tibia)
    return Leg(side=side, pelvis=pelvis, tibia=tibia, foot=foot, knee_flexion_sign=sign, **names)


def knee_flexion_sign(model: OsimModel, knee: str, tibia: str) -> float:
    """+1 when a positive knee coordinate flexes the knee (the tibia's distal end moves
    backwards relative to the femur), -1 otherwise (e.g. Gait2392)."""
    joint = model.joints[tibia]
    femur = joint.parent
    n = 2
    q = {knee: np.array([0.0, 0.5])}
    R_t, _ = model.transform_in_ground(tibia, q, n)
    R_f, _ = model.transform_in_ground(femur, q, n)
    distal = np.einsum("nji,njk,k->ni", R_f, R_t, np.array([0.0, -1.0, 0.0]))
    # forward is +x of the femur (pelvis) frame in all OpenSim gait models
    return 1.0 if distal[1, 0] < distal[0, 0] else -1.0

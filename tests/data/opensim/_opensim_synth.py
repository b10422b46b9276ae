"""Small synthetic OpenSim files for the importer tests (written into tmp folders)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tests.conftest import SHARED_OPENSIM

SHARED = SHARED_OPENSIM  # the shared recordings beside the repo (tests/conftest.py)


def _axis(name: str, coord: str | None, axis: str, func: str | None = None) -> str:
    if func is None:
        func = (
            "<LinearFunction><coefficients>1 0</coefficients></LinearFunction>"
            if coord
            else "<Constant><value>0</value></Constant>"
        )
    return (
        f'<TransformAxis name="{name}"><coordinates>{coord or ""}</coordinates>'
        f"<axis>{axis}</axis>{func}</TransformAxis>"
    )


def _coords(names: list[str]) -> str:
    return "".join(
        f'<Coordinate name="{n}"><default_value>0</default_value></Coordinate>' for n in names
    )


def _frames(parent: str, child: str, t: str = "0 0 0", o: str = "0 0 0") -> str:
    return (
        f'<frames><PhysicalOffsetFrame name="{parent}_offset"><socket_parent>/bodyset/{parent}'
        f"</socket_parent><translation>{t}</translation><orientation>{o}</orientation>"
        f'</PhysicalOffsetFrame><PhysicalOffsetFrame name="{child}_offset"><socket_parent>'
        f"/bodyset/{child}</socket_parent><translation>0 0 0</translation>"
        f"<orientation>0 0 0</orientation></PhysicalOffsetFrame></frames>"
    )


def model_xml(knee_sign: float = -1.0, knee_orientation: str = "0 0 0") -> str:
    """A pelvis + two-leg model. ``knee_sign`` -1: knee negative in flexion (Gait2392)."""
    pelvis = (
        '<CustomJoint name="ground_pelvis"><socket_parent_frame>/ground</socket_parent_frame>'
        "<socket_child_frame>/bodyset/pelvis</socket_child_frame><coordinates>"
        + _coords([f"pelvis_{c}" for c in ("tilt", "list", "rotation", "tx", "ty", "tz")])
        + "</coordinates><SpatialTransform>"
        + _axis("rotation1", "pelvis_tilt", "0 0 1")
        + _axis("rotation2", "pelvis_list", "1 0 0")
        + _axis("rotation3", "pelvis_rotation", "0 1 0")
        + _axis("translation1", "pelvis_tx", "1 0 0")
        + _axis("translation2", "pelvis_ty", "0 1 0")
        + _axis("translation3", "pelvis_tz", "0 0 1")
        + "</SpatialTransform></CustomJoint>"
    )
    joints = [pelvis]
    for s, z in (("r", 1.0), ("l", -1.0)):
        m = "" if s == "r" else "-"
        joints.append(
            f'<CustomJoint name="hip_{s}"><socket_parent_frame>pelvis_offset</socket_parent_frame>'
            f"<socket_child_frame>femur_{s}_offset</socket_child_frame><coordinates>"
            + _coords([f"hip_flexion_{s}", f"hip_adduction_{s}", f"hip_rotation_{s}"])
            + "</coordinates>"
            + _frames("pelvis", f"femur_{s}", f"-0.07 -0.07 {0.08 * z}")
            + "<SpatialTransform>"
            + _axis("rotation1", f"hip_flexion_{s}", "0 0 1")
            + _axis("rotation2", f"hip_adduction_{s}", f"{m}1 0 0")
            + _axis("rotation3", f"hip_rotation_{s}", f"0 {m}1 0")
            + "</SpatialTransform></CustomJoint>"
        )
        spline = "<SimmSpline><x>-2 -1 0 1 2</x><y>0.01 0.02 0.0 -0.01 0.0</y></SimmSpline>"
        joints.append(
            f'<CustomJoint name="knee_{s}"><socket_parent_frame>femur_{s}_offset'
            f"</socket_parent_frame><socket_child_frame>tibia_{s}_offset</socket_child_frame>"
            f"<coordinates>{_coords([f'knee_angle_{s}'])}</coordinates>"
            + _frames(f"femur_{s}", f"tibia_{s}", "0 -0.4 0", knee_orientation)
            + "<SpatialTransform>"
            + _axis(
                "rotation1",
                f"knee_angle_{s}",
                "0 0 1",
                f"<LinearFunction><coefficients>{-knee_sign} 0</coefficients></LinearFunction>",
            )
            + _axis("rotation2", f"knee_angle_{s}", "1 0 0", spline)
            + _axis("rotation3", None, "0 1 0")
            + "</SpatialTransform></CustomJoint>"
        )
        joints.append(
            f'<PinJoint name="ankle_{s}"><socket_parent_frame>tibia_{s}_offset2'
            f"</socket_parent_frame><socket_child_frame>/bodyset/calcn_{s}</socket_child_frame>"
            f"<coordinates>{_coords([f'ankle_angle_{s}'])}</coordinates>"
            f'<frames><PhysicalOffsetFrame name="tibia_{s}_offset2"><socket_parent>'
            f"/bodyset/tibia_{s}</socket_parent><translation>0 -0.43 0</translation>"
            f"<orientation>0 0 0</orientation></PhysicalOffsetFrame></frames></PinJoint>"
        )
    bodies = "".join(
        f'<Body name="{b}"/>'
        for b in ("pelvis", "femur_r", "tibia_r", "calcn_r", "femur_l", "tibia_l", "calcn_l")
    )
    return (
        '<?xml version="1.0" encoding="UTF-8" ?><OpenSimDocument Version="40000">'
        f'<Model name="synthetic"><BodySet><objects>{bodies}</objects></BodySet>'
        f"<JointSet><objects>{''.join(joints)}</objects></JointSet></Model></OpenSimDocument>"
    )


def gait(
    rate_hz: float = 100.0, seconds: float = 4.0, speed: float = 1.2, knee_sign: float = -1.0
) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Sinusoidal walking coordinates (deg / m) at 1 Hz stride frequency along +x."""
    t = np.arange(int(seconds * rate_hz)) / rate_hz
    w = 2 * np.pi * 1.0
    q: dict[str, np.ndarray] = {
        "pelvis_tilt": 2 * np.sin(2 * w * t),
        "pelvis_list": 3 * np.sin(w * t),
        "pelvis_rotation": 4 * np.sin(w * t),
        "pelvis_tx": speed * t,
        "pelvis_ty": 0.95 + 0.01 * np.sin(2 * w * t),
        "pelvis_tz": 0.01 * np.sin(w * t),
    }
    for s, ph in (("r", 0.0), ("l", np.pi)):
        q[f"hip_flexion_{s}"] = 10 + 25 * np.cos(w * t + ph)
        q[f"hip_adduction_{s}"] = 3 * np.sin(w * t + ph)
        q[f"hip_rotation_{s}"] = 2 * np.sin(w * t + ph)
        q[f"knee_angle_{s}"] = knee_sign * (30 + 28 * np.sin(w * t + ph - 2.0))
        q[f"ankle_angle_{s}"] = 5 + 10 * np.sin(w * t + ph + 1.0)
    return t, q


def write_storage(
    path: Path,
    t: np.ndarray,
    q: dict[str, np.ndarray],
    dialect: str = "storage",
    in_degrees: str | None = "yes",
    extra: bool = False,
) -> Path:
    """Write a .mot file in either header dialect."""
    names = ["time", *q]
    data = np.column_stack([t, *q.values()])
    if extra:
        names += ["RASI_tx", "RASI_ty", "RASI_tz"]
        data = np.column_stack([data, np.ones((t.size, 3))])
    if dialect == "simm":
        head = [
            path.stem,
            f"nRows={t.size}",
            f"nColumns={len(names)}",
            "",
            "# SIMM Motion File Header:",
            f"name {path.stem}",
            f"datacolumns {len(names)}",
            f"datarows {t.size}",
            f"range {t[0]} {t[-1]}",
            "endheader",
        ]
    else:
        head = [path.stem, "version=1", f"nRows={t.size}", f"nColumns={len(names)}"]
        if in_degrees is not None:
            head.append(f"inDegrees={in_degrees}")
        head.append("endheader")
    body = "\n".join("\t".join(f"{v:.8f}" for v in row) for row in data)
    path.write_text("\n".join([*head, "\t".join(names), body]) + "\n")
    return path

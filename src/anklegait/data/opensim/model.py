"""A built-in reader of OpenSim ``.osim`` joint definitions, for users without OpenSim.

Only what the forward kinematics of a leg needs is read: for every joint its parent and
child body, the offset frames (``PhysicalOffsetFrame`` translation and body-fixed X-Y-Z
orientation; OpenSim 3.x ``location_in_parent``/``orientation_in_parent`` too), and the
``SpatialTransform`` of a ``CustomJoint`` (three rotation axes applied body-fixed in order,
then three translation axes expressed in the parent offset frame), each axis driven by one
coordinate through an OpenSim function (see :mod:`.functions`). ``PinJoint`` (about z),
``UniversalJoint`` (x then y) and ``WeldJoint`` are supported as well.

The joint transform is ``X_G_child = X_G_parent * X_parent_offset * X_joint(q) *
X_child_offset^-1``, as in OpenSim.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from anklegait.data.opensim import functions as fn
from anklegait.data.rotations import axis_angle, rot
from anklegait.data.schema import DataFormatError

Array = NDArray[np.float64]
MotionType = Literal["rotational", "translational", "coupled"]
GROUND = "ground"
_JOINT_TYPES = ("CustomJoint", "PinJoint", "UniversalJoint", "WeldJoint")


@dataclass(frozen=True)
class TransformAxis:
    """One axis of a spatial transform: ``value = function(coordinate)`` along/about ``axis``."""

    axis: Array
    coordinate: str | None
    function: fn.Function

    def value(self, q: dict[str, Array], n: int) -> Array:
        """The axis value (rad or m) for ``n`` samples of coordinates ``q`` (SI units)."""
        if self.coordinate is None:
            return self.function(np.zeros(n))
        return self.function(q[self.coordinate])


@dataclass(frozen=True)
class Joint:
    """A joint: parent/child bodies, fixed offsets and the coordinate-driven transform."""

    name: str
    kind: str
    parent: str
    child: str
    parent_offset: tuple[Array, Array]  # (R, p) of the parent offset frame in the parent body
    child_offset: tuple[Array, Array]  # (R, p) of the child offset frame in the child body
    rotations: tuple[TransformAxis, ...]
    translations: tuple[TransformAxis, ...]
    coordinates: tuple[str, ...]


@dataclass(frozen=True)
class Coordinate:
    """A generalised coordinate: its joint, motion type and default value (SI units)."""

    name: str
    joint: str
    motion_type: MotionType
    default_value: float


@dataclass(frozen=True)
class OsimModel:
    """The joint tree of an ``.osim`` model (parsed without OpenSim)."""

    path: Path
    name: str
    joints: dict[str, Joint]  # by child body
    coordinates: dict[str, Coordinate]
    bodies: tuple[str, ...] = field(default=())

    def chain(self, body: str) -> list[Joint]:
        """Joints from ground down to ``body``."""
        if body != GROUND and body not in self.joints:
            raise DataFormatError(f"{self.path}: no joint moves body '{body}'")
        out: list[Joint] = []
        current = body
        while current != GROUND:
            joint = self.joints.get(current)
            if joint is None:
                raise DataFormatError(f"{self.path}: body '{current}' is not connected to ground")
            out.append(joint)
            current = joint.parent
            if len(out) > len(self.joints):
                raise DataFormatError(f"{self.path}: joint loop above body '{body}'")
        return out[::-1]

    def joint_of(self, coordinate: str) -> Joint:
        """The joint that owns ``coordinate``."""
        if coordinate not in self.coordinates:
            raise DataFormatError(f"{self.path}: model has no coordinate '{coordinate}'")
        return next(j for j in self.joints.values() if j.name == self.coordinates[coordinate].joint)

    def transform_in_ground(self, body: str, q: dict[str, Array], n: int) -> tuple[Array, Array]:
        """Orientation (n, 3, 3) and origin position (n, 3) of ``body`` in ground for ``n``
        samples of coordinates ``q`` (rad / m); absent coordinates take their default."""
        R = np.broadcast_to(np.eye(3), (n, 3, 3)).copy()
        p = np.zeros((n, 3))
        for joint in self.chain(body):
            values = self._values(joint, q, n)
            R, p = _compose(R, p, joint, values, n)
        return R, p

    def _values(self, joint: Joint, q: dict[str, Array], n: int) -> dict[str, Array]:
        out: dict[str, Array] = {}
        for name in joint.coordinates:
            value = q.get(name)
            if value is None:
                value = np.full(n, self.coordinates[name].default_value)
            out[name] = np.asarray(value, dtype=float)
        return out


def _compose(R: Array, p: Array, joint: Joint, q: dict[str, Array], n: int) -> tuple[Array, Array]:
    Rpo, ppo = joint.parent_offset
    Rco, pco = joint.child_offset
    R_f = R @ Rpo
    p_f = p + R @ ppo
    R_j = np.broadcast_to(np.eye(3), (n, 3, 3)).copy()
    for ax in joint.rotations:
        R_j = R_j @ axis_angle(ax.axis, ax.value(q, n))
    t_j = np.zeros((n, 3))
    for ax in joint.translations:
        t_j += ax.value(q, n)[:, None] * ax.axis
    R_m = R_f @ R_j
    p_m = p_f + np.einsum("nij,nj->ni", R_f, t_j)
    R_child = R_m @ Rco.T
    p_child = p_m - np.einsum("nij,j->ni", R_child, pco)
    return R_child, p_child


def _floats(path: Path, element: ET.Element | None, what: str, count: int | None = None) -> Array:
    if element is None or element.text is None:
        raise DataFormatError(f"{path}: missing <{what}>")
    try:
        values = np.array([float(v) for v in element.text.split()])
    except ValueError:
        raise DataFormatError(f"{path}: <{what}> is not a list of numbers") from None
    if count is not None and values.size != count:
        raise DataFormatError(f"{path}: <{what}> has {values.size} numbers, expected {count}")
    return values


def _xyz_rotation(angles: Array) -> Array:
    """Body-fixed X-Y-Z rotation, OpenSim's convention for frame orientations."""
    return np.asarray(rot("x", angles[0]) @ rot("y", angles[1]) @ rot("z", angles[2]))


def _offset(path: Path, el: ET.Element, t_tag: str, o_tag: str) -> tuple[Array, Array]:
    t = el.find(t_tag)
    o = el.find(o_tag)
    p = np.zeros(3) if t is None else _floats(path, t, t_tag, 3)
    R = np.eye(3) if o is None else _xyz_rotation(_floats(path, o, o_tag, 3))
    return R, p


def _function(path: Path, where: str, el: ET.Element) -> fn.Function:
    tag = el.tag
    if tag == "function":  # OpenSim 3.x wraps the function in <function>
        if len(el) == 0:
            raise DataFormatError(f"{path}: {where}: empty <function>")
        return _function(path, where, el[0])
    if tag == "LinearFunction":
        c = _floats(path, el.find("coefficients"), f"{where}/coefficients")
        return fn.Linear(float(c[0]), float(c[1]) if c.size > 1 else 0.0)
    if tag == "Constant":
        return fn.Constant(float(_floats(path, el.find("value"), f"{where}/value", 1)[0]))
    if tag == "PolynomialFunction":
        c = _floats(path, el.find("coefficients"), f"{where}/coefficients")
        return fn.Polynomial(tuple(float(v) for v in c))
    if tag in ("SimmSpline", "NaturalCubicSpline"):
        x = _floats(path, el.find("x"), f"{where}/x")
        y = _floats(path, el.find("y"), f"{where}/y")
        try:
            return fn.simm_spline(x, y) if tag == "SimmSpline" else fn.natural_spline(x, y)
        except ValueError as exc:
            raise DataFormatError(f"{path}: {where}: {exc}") from exc
    if tag == "MultiplierFunction":
        inner = el.find("function")
        if inner is None or len(inner) == 0:
            raise DataFormatError(f"{path}: {where}: MultiplierFunction without <function>")
        scale_el = el.find("scale")
        scale = 1.0 if scale_el is None else float(_floats(path, scale_el, "scale", 1)[0])
        return fn.Multiplier(_function(path, where, inner[0]), scale)
    raise DataFormatError(f"{path}: {where}: unsupported function type <{tag}>")


def _transform_axis(path: Path, joint: str, el: ET.Element) -> TransformAxis:
    where = f"joint '{joint}' {el.get('name')}"
    coords = (el.findtext("coordinates") or "").split()
    if len(coords) > 1:
        raise DataFormatError(f"{path}: {where}: functions of several coordinates unsupported")
    axis = _floats(path, el.find("axis"), f"{where}/axis", 3)
    funcs = [c for c in el if c.tag not in ("coordinates", "axis")]
    if not funcs:
        function: fn.Function = fn.Constant(0.0) if not coords else fn.Linear(1.0)
    else:
        function = _function(path, where, funcs[0])
    return TransformAxis(axis / np.linalg.norm(axis), coords[0] if coords else None, function)


def _spatial_transform(
    path: Path, name: str, el: ET.Element
) -> tuple[tuple[TransformAxis, ...], tuple[TransformAxis, ...]]:
    st = el.find("SpatialTransform")
    if st is None:
        raise DataFormatError(f"{path}: CustomJoint '{name}' has no <SpatialTransform>")
    axes = {ax.get("name"): ax for ax in st.findall("TransformAxis")}
    rots = tuple(
        _transform_axis(path, name, axes[k])
        for k in ("rotation1", "rotation2", "rotation3")
        if k in axes
    )
    trans = tuple(
        _transform_axis(path, name, axes[k])
        for k in ("translation1", "translation2", "translation3")
        if k in axes
    )
    return rots, trans


def _simple_axes(kind: str, coords: list[str]) -> tuple[TransformAxis, ...]:
    e = np.eye(3)
    if kind == "PinJoint":
        return (TransformAxis(e[2], coords[0], fn.Linear(1.0)),)
    if kind == "UniversalJoint":
        return (
            TransformAxis(e[0], coords[0], fn.Linear(1.0)),
            TransformAxis(e[1], coords[1], fn.Linear(1.0)),
        )
    return ()


def _last(path_text: str) -> str:
    return path_text.strip().rstrip("/").split("/")[-1]


def _resolve_frame(
    path: Path, joint: str, socket: str, frames: dict[str, ET.Element]
) -> tuple[str, tuple[Array, Array]]:
    """Body name and offset (R, p) of a joint socket frame (4.x format)."""
    name = _last(socket)
    R, p = np.eye(3), np.zeros(3)
    seen = 0
    while name in frames:
        el = frames[name]
        R_o, p_o = _offset(path, el, "translation", "orientation")
        p = p_o + R_o @ p
        R = R_o @ R
        parent = el.findtext("socket_parent")
        if parent is None:
            raise DataFormatError(f"{path}: joint '{joint}' frame '{name}' has no socket_parent")
        name = _last(parent)
        seen += 1
        if seen > 8:
            raise DataFormatError(f"{path}: joint '{joint}': offset frames form a loop")
    return name, (R, p)


def _coordinates(el: ET.Element) -> list[ET.Element]:
    found = el.find("coordinates")
    if found is None:
        found = el.find("CoordinateSet/objects")
    return [] if found is None else found.findall("Coordinate")


def _parse_joint(
    path: Path, el: ET.Element, child_3x: str | None
) -> tuple[Joint, list[ET.Element]]:
    name = el.get("name", "?")
    kind = el.tag
    coord_els = _coordinates(el)
    coords = [c.get("name", "?") for c in coord_els]
    if child_3x is not None:  # OpenSim 3.x: the joint lives inside its child body
        parent = _last(el.findtext("parent_body") or "")
        child = child_3x
        p_off = _offset(path, el, "location_in_parent", "orientation_in_parent")
        c_off = _offset(path, el, "location", "orientation")
    else:
        frames = {f.get("name", ""): f for f in el.findall("frames/PhysicalOffsetFrame")}
        sp = el.findtext("socket_parent_frame") or el.findtext("socket_parent_frame_connection")
        sc = el.findtext("socket_child_frame") or el.findtext("socket_child_frame_connection")
        if not sp or not sc:
            raise DataFormatError(f"{path}: joint '{name}' lacks its parent or child frame")
        parent, p_off = _resolve_frame(path, name, sp, frames)
        child, c_off = _resolve_frame(path, name, sc, frames)
    if kind == "CustomJoint":
        rots, trans = _spatial_transform(path, name, el)
    else:
        needed = {"PinJoint": 1, "UniversalJoint": 2}.get(kind, 0)
        if len(coords) < needed:
            raise DataFormatError(f"{path}: {kind} '{name}' needs {needed} coordinate(s)")
        rots, trans = _simple_axes(kind, coords), ()
    joint = Joint(name, kind, parent, child, p_off, c_off, rots, trans, tuple(coords))
    return joint, coord_els


def _motion_type(joint: Joint, coordinate: str) -> MotionType:
    def uses(axes: tuple[TransformAxis, ...]) -> list[TransformAxis]:
        return [a for a in axes if a.coordinate == coordinate]

    rot_axes, trans_axes = uses(joint.rotations), uses(joint.translations)
    if rot_axes and isinstance(rot_axes[0].function, fn.Linear):
        return "rotational"
    if trans_axes and not rot_axes and isinstance(trans_axes[0].function, fn.Linear):
        return "translational"
    return "coupled"


def _joint_elements(root: ET.Element) -> list[tuple[ET.Element, str | None]]:
    model = root.find("Model")
    if model is None:
        return []
    out: list[tuple[ET.Element, str | None]] = []
    for kind in _JOINT_TYPES:
        out += [(j, None) for j in model.findall(f"JointSet/objects/{kind}")]
    for body in model.findall("BodySet/objects/Body"):  # OpenSim 3.x layout
        for kind in _JOINT_TYPES:
            out += [(j, body.get("name", "?")) for j in body.findall(f"Joint/{kind}")]
    return out


def parse_osim(file: Path) -> ET.Element:
    """The XML root of the ``.osim`` file; :class:`DataFormatError` naming the file when it
    is missing or not XML."""
    try:
        return ET.parse(file).getroot()
    except FileNotFoundError:
        raise DataFormatError(f"{file}: model file not found") from None
    except ET.ParseError as exc:
        raise DataFormatError(f"{file}: not a valid .osim XML file ({exc})") from exc


def load_model(path: str | Path) -> OsimModel:
    """Parse an ``.osim`` file; :class:`DataFormatError` naming the file on bad input."""
    file = Path(path)
    root = parse_osim(file)
    model_el = root.find("Model")
    if root.tag != "OpenSimDocument" or model_el is None:
        raise DataFormatError(f"{file}: not an OpenSim model (no OpenSimDocument/Model)")
    joints: dict[str, Joint] = {}
    coordinates: dict[str, Coordinate] = {}
    for el, child in _joint_elements(root):
        joint, coord_els = _parse_joint(file, el, child)
        joints[joint.child] = joint
        for c in coord_els:
            cname = c.get("name", "?")
            default = float((c.findtext("default_value") or "0").split()[0])
            coordinates[cname] = Coordinate(cname, joint.name, _motion_type(joint, cname), default)
    if not joints:
        raise DataFormatError(f"{file}: no supported joints found in the model")
    bodies = tuple(b.get("name", "?") for b in model_el.findall("BodySet/objects/Body"))
    return OsimModel(file, model_el.get("name", file.stem), joints, coordinates, bodies)

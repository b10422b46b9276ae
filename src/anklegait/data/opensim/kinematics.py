"""Body orientations and positions in ground from IK coordinates.

Two engines give the same answer: ``"opensim"`` uses the OpenSim package (coordinates set
on a state without enforcing constraints, ``model.realizePosition``, then
``body.getTransformInGround``), ``"builtin"`` the numpy forward kinematics of
:mod:`.model`, vectorised over frames. ``"auto"`` takes OpenSim when it is installed.
"""

from __future__ import annotations

import importlib.util
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from anklegait._extras import require
from anklegait.data.opensim.model import OsimModel, load_model
from anklegait.data.schema import DataFormatError
from anklegait.errors import ParameterError

Array = NDArray[np.float64]
Engine = Literal["auto", "opensim", "builtin"]
ENGINES: tuple[str, ...] = ("auto", "opensim", "builtin")


@dataclass(frozen=True)
class BodyPose:
    """Orientation ``R`` (N, 3, 3) and origin position ``p`` (N, 3, m) of a body in ground."""

    R: Array
    p: Array


def opensim_available() -> bool:
    """True when the ``opensim`` package can be imported."""
    return importlib.util.find_spec("opensim") is not None


def resolve_engine(engine: str) -> Literal["opensim", "builtin"]:
    """``"auto"`` -> ``"opensim"`` if installed else ``"builtin"``; validates the name."""
    if engine == "auto":
        return "opensim" if opensim_available() else "builtin"
    if engine == "opensim":
        require("opensim", "opensim")
        return "opensim"
    if engine == "builtin":
        return "builtin"
    raise ParameterError(f"engine must be one of {ENGINES}, got {engine!r}")


def poses_builtin(
    model: OsimModel, q: dict[str, Array], bodies: tuple[str, ...], n: int
) -> dict[str, BodyPose]:
    """Poses of ``bodies`` with the built-in forward kinematics (coordinates in rad / m)."""
    out: dict[str, BodyPose] = {}
    for body in bodies:
        R, p = model.transform_in_ground(body, q, n)
        out[body] = BodyPose(R, p)
    return out


def poses_opensim(
    model_path: str | Path, q: dict[str, Array], bodies: tuple[str, ...], n: int
) -> dict[str, BodyPose]:
    """Poses of ``bodies`` computed by OpenSim, one ``realizePosition`` per frame."""
    osim = require("opensim", "opensim")
    osim.Logger.setLevelString("error")  # missing .vtp geometry is irrelevant here
    try:
        model = osim.Model(str(model_path))
        state = model.initSystem()
    except Exception as exc:  # OpenSim raises its own exception types
        raise DataFormatError(f"{model_path}: OpenSim cannot load the model ({exc})") from exc
    coord_set = model.getCoordinateSet()
    coords = [
        (coord_set.get(name), values) for name, values in q.items() if coord_set.contains(name)
    ]
    body_set = model.getBodySet()
    handles = []
    for body in bodies:
        if not body_set.contains(body):
            raise DataFormatError(f"{model_path}: model has no body '{body}'")
        handles.append(body_set.get(body))
    R = np.empty((len(bodies), n, 3, 3))
    p = np.empty((len(bodies), n, 3))
    for k in range(n):
        for coord, values in coords:
            coord.setValue(state, float(values[k]), False)
        model.realizePosition(state)
        for b, handle in enumerate(handles):
            T = handle.getTransformInGround(state)
            rm, pv = T.R(), T.p()
            R[b, k] = [[rm.get(i, j) for j in range(3)] for i in range(3)]
            p[b, k] = [pv.get(i) for i in range(3)]
    return {body: BodyPose(R[b], p[b]) for b, body in enumerate(bodies)}


def body_poses(
    model: OsimModel,
    q: dict[str, Array],
    bodies: tuple[str, ...],
    engine: str = "auto",
) -> tuple[dict[str, BodyPose], str]:
    """Poses of ``bodies`` for coordinates ``q`` (rad / m), and the engine that was used."""
    n = len(next(iter(q.values())))
    used = resolve_engine(engine)
    if used == "opensim":
        return poses_opensim(model.path, q, bodies, n), used
    return poses_builtin(model, q, bodies, n), used


def model_for(path: str | Path) -> OsimModel:
    """Parse a model (cached per path and modification time)."""
    file = Path(path)
    try:
        key = (str(file.resolve()), file.stat().st_mtime_ns)
    except FileNotFoundError:
        raise DataFormatError(f"{file}: model file not found") from None
    cached = _CACHE.get(key)
    if cached is None:
        cached = load_model(file)
        _CACHE[key] = cached
    return cached


_CACHE: dict[tuple[str, int], OsimModel] = {}

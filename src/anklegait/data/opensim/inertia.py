"""Mass properties of the bodies of an ``.osim`` model (built-in reader, no OpenSim needed).

OpenSim 4.x ``<Body>`` elements carry ``<mass>`` (kg), ``<mass_center>`` (m, in the body
frame) and ``<inertia>`` (kg m², ``Ixx Iyy Izz Ixy Ixz Iyz`` about the mass centre in the
body frame); OpenSim 3.x writes ``inertia_xx`` ... instead, which is read too.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from anklegait.data.opensim.model import parse_osim
from anklegait.data.schema import DataFormatError

Array = NDArray[np.float64]
_INERTIA_3X = ("inertia_xx", "inertia_yy", "inertia_zz", "inertia_xy", "inertia_xz", "inertia_yz")


@dataclass(frozen=True)
class BodyInertia:
    """Mass (kg), mass centre (m, body frame) and inertia about it (kg m², body frame)."""

    name: str
    mass_kg: float
    com_m: Array
    inertia_kgm2: Array


def _numbers(path: Path, body: str, el: ET.Element, tag: str, count: int) -> Array:
    text = el.findtext(tag)
    if text is None:
        raise DataFormatError(f"{path}: body '{body}' has no <{tag}>")
    try:
        values = np.array([float(v) for v in text.split()])
    except ValueError:
        raise DataFormatError(f"{path}: body '{body}' <{tag}> is not numeric") from None
    if values.size != count or not np.all(np.isfinite(values)):
        raise DataFormatError(f"{path}: body '{body}' <{tag}> needs {count} finite numbers")
    return values


def _inertia(path: Path, name: str, el: ET.Element) -> Array:
    if el.find("inertia") is not None:
        i = _numbers(path, name, el, "inertia", 6)
    else:
        i = np.array([_numbers(path, name, el, tag, 1)[0] for tag in _INERTIA_3X])
    return np.array([[i[0], i[3], i[4]], [i[3], i[1], i[5]], [i[4], i[5], i[2]]])


def body_inertias(path: str | Path) -> dict[str, BodyInertia]:
    """Mass properties of every body of the model at ``path``."""
    file = Path(path)
    root = parse_osim(file)
    out: dict[str, BodyInertia] = {}
    for el in root.findall("Model/BodySet/objects/Body"):
        name = el.get("name", "?")
        if name == "ground":
            continue
        mass = float(_numbers(file, name, el, "mass", 1)[0])
        if mass < 0:
            raise DataFormatError(f"{file}: body '{name}' has a negative mass")
        com = _numbers(file, name, el, "mass_center", 3)
        out[name] = BodyInertia(name, mass, com, _inertia(file, name, el))
    if not out:
        raise DataFormatError(f"{file}: no bodies with mass properties")
    return out


def model_mass_kg(path: str | Path) -> float:
    """Total body mass of the model (kg), the normalisation of the joint moments."""
    return float(sum(b.mass_kg for b in body_inertias(path).values()))

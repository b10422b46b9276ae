"""The ground reaction wrench on each foot, with every plate contact given to the foot that
made it.

A plate's column name says which plate it is, not which foot stepped on it (in the shared
Schreiber trials ``ground_force_1`` is the right foot in some trials and the left in
others, see ``docs/importing.md``). So each contact on each plate (vertical force above
``on_n`` with hysteresis down to ``off_n``, as the importer's strike detector) goes to the
foot whose calcaneus origin is horizontally nearest the centre of pressure over the
contact; outside contacts the plate's force is set to zero (noise). A foot on two plates
at once gets the sum of both wrenches.

The wrench is kept as force ``F`` (N) and moment about the ground origin ``M = p × F + T``
(N m, COP ``p`` and free torque ``T``), both in ground, so summing plates is exact.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from anklegait.data.opensim.events import GrfThresholds
from anklegait.data.opensim.storage import Storage
from anklegait.data.schema import DataFormatError

Array = NDArray[np.float64]


@dataclass(frozen=True)
class FootLoad:
    """Ground reaction on one foot at ``time_s``: force (N, 3) and moment about the ground
    origin (N m, 3), in ground; ``contact`` marks samples inside an assigned contact."""

    time_s: Array
    force_n: Array
    moment_origin_nm: Array
    contact: NDArray[np.bool_]

    def at(self, time_s: Array) -> tuple[Array, Array]:
        """Force and moment linearly interpolated at ``time_s`` (zero outside the record)."""
        f = np.stack([np.interp(time_s, self.time_s, c, 0, 0) for c in self.force_n.T], 1)
        m = np.stack([np.interp(time_s, self.time_s, c, 0, 0) for c in self.moment_origin_nm.T], 1)
        return f, m

    def cop_and_torque(self, plane_y_m: float = 0.0) -> tuple[Array, Array]:
        """Centre of pressure on the plane ``y = plane_y_m`` and the free torque (about y),
        as OpenSim's ``ExternalForce`` wants them; zero where the foot is unloaded."""
        F, M = self.force_n, self.moment_origin_nm
        fy = np.where(self.contact, F[:, 1], 1.0)
        px = (M[:, 2] + plane_y_m * F[:, 0]) / fy
        pz = (plane_y_m * F[:, 2] - M[:, 0]) / fy
        p = np.stack([px, np.full_like(px, plane_y_m), pz], axis=1)
        p[~self.contact] = 0.0
        ty = M[:, 1] - (pz * F[:, 0] - px * F[:, 2])
        torque = np.zeros_like(F)
        torque[:, 1] = np.where(self.contact, ty, 0.0)
        return p, torque


@dataclass(frozen=True)
class Plate:
    """Column names of one plate in a GRF storage."""

    force: tuple[str, str, str]
    point: tuple[str, str, str]
    torque: tuple[str, str, str] | None


def plate_of(storage: Storage, vy_column: str) -> Plate:
    """The plate whose vertical-force column is ``vy_column`` (``…_vy``): force ``…_v[xyz]``,
    COP ``…_p[xyz]``, free torque ``…_m[xyz]`` or ``…torque_[xyz]`` when present."""
    if not vy_column.endswith("vy"):
        raise DataFormatError(f"{storage.path}: GRF column '{vy_column}' does not end in 'vy'")
    stem = vy_column[:-2]
    force = (f"{stem}vx", f"{stem}vy", f"{stem}vz")
    point = (f"{stem}px", f"{stem}py", f"{stem}pz")
    missing = [c for c in (*force, *point) if not storage.has(c)]
    if missing:
        raise DataFormatError(f"{storage.path}: missing GRF column(s) {', '.join(missing)}")
    torque: tuple[str, str, str] | None = None
    for cand in (f"{stem}m", stem.replace("force", "torque")):
        names = (f"{cand}x", f"{cand}y", f"{cand}z")
        if all(storage.has(c) for c in names):
            torque = names
            break
    return Plate(force, point, torque)


def contacts(force_y_n: Array, thresholds: GrfThresholds) -> list[tuple[int, int]]:
    """Index ranges ``[start, stop)`` where the vertical force is above ``off_n`` and
    reaches ``on_n`` (the importer's hysteresis)."""
    above = force_y_n > thresholds.off_n
    edges = np.flatnonzero(np.diff(np.r_[0, above.astype(np.int8), 0]))
    out = []
    for a, b in zip(edges[::2], edges[1::2], strict=True):
        if np.max(force_y_n[a:b]) > thresholds.on_n:
            out.append((int(a), int(b)))
    return out


@dataclass
class AssignedLoads:
    """Per-foot loads and what the assignment did (notes name the plate and time)."""

    loads: dict[str, FootLoad]
    notes: list[str] = field(default_factory=list)
    plane_y_m: float = 0.0


def assign_plates(
    storage: Storage,
    plates: dict[str, str],
    heel_time_s: Array,
    heel_m: dict[str, Array],
    thresholds: GrfThresholds | None = None,
) -> AssignedLoads:
    """Foot loads from the plates ``{nominal side: vy column}``; ``heel_m`` holds each
    foot's calcaneus origin in ground (n, 3) at ``heel_time_s``."""
    th = thresholds or GrfThresholds()
    t = storage.time_s
    n = t.size
    F = {s: np.zeros((n, 3)) for s in heel_m}
    M = {s: np.zeros((n, 3)) for s in heel_m}
    touch = {s: np.zeros(n, dtype=bool) for s in heel_m}
    notes: list[str] = []
    heights: list[float] = []
    for nominal, column in plates.items():
        plate = plate_of(storage, column)
        f = np.stack([storage.column(c) for c in plate.force], axis=1)
        p = np.stack([storage.column(c) for c in plate.point], axis=1)
        tq = np.zeros_like(f)
        if plate.torque is not None:
            tq = np.stack([storage.column(c) for c in plate.torque], axis=1)
        m = np.cross(p, f) + tq
        for a, b in contacts(f[:, 1], th):
            heights.append(float(np.median(p[a:b, 1])))
            dist = {}
            for side, heel in heel_m.items():
                hx = np.interp(t[a:b], heel_time_s, heel[:, 0])
                hz = np.interp(t[a:b], heel_time_s, heel[:, 2])
                dist[side] = float(np.median(np.hypot(p[a:b, 0] - hx, p[a:b, 2] - hz)))
            foot = min(dist, key=lambda s: dist[s])
            if foot != nominal:
                notes.append(f"{storage.path.name}: contact {t[a]:.3f}-{t[b - 1]:.3f} s on "
                             f"'{column}' is the {foot} foot (COP {dist[foot]:.2f} m from its "
                             f"heel, {dist[nominal]:.2f} m from the {nominal})")  # fmt: skip
            F[foot][a:b] += f[a:b]
            M[foot][a:b] += m[a:b]
            touch[foot][a:b] = True
    loads = {s: FootLoad(t, F[s], M[s], touch[s]) for s in heel_m}
    return AssignedLoads(loads, notes, float(np.median(heights)) if heights else 0.0)

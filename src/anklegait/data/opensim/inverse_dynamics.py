"""Net ankle moment of a recording by inverse dynamics (IK + GRF + scaled model).

Two engines:

- ``"opensim"``: OpenSim's ``InverseDynamicsTool`` (the ``opensim`` extra) on the IK
  coordinates, with the ground reaction of each foot applied to its calcaneus through an
  ``ExternalLoads`` file written here (each plate contact given to the foot that made it,
  :mod:`.foot_loads`), muscles and actuators excluded, and the tool's low-pass of the
  coordinates at ``lowpass_hz`` (6 Hz, the usual choice for gait kinematics, e.g. Winter
  2009). Its ``ankle_angle_{r,l}_moment`` output is the ankle coordinate's generalised force.
- ``"builtin"``: Newton–Euler of the foot subtree (every body distal to the ankle joint:
  talus, calcaneus, toes), numpy only: the moment about the ankle joint centre ``A``

      M_A = Σ_i [(c_i − A) × m_i (a_i − g) + dH_i/dt] − [(p − A) × F + T]

  (body mass centres ``c_i``, masses and inertias from the ``.osim`` file, ``H_i = R I Rᵀ
  ω``; GRF ``F`` at COP ``p`` with free torque ``T``), projected on the ankle axis; the
  coordinates are low-passed at ``lowpass_hz`` (zero-lag 4th-order Butterworth) and
  differentiated by central differences of the forward kinematics.

Both give the generalised force of OpenSim's ``ankle_angle`` (dorsiflexion positive); this
module returns the **plantarflexion-positive** moment (its negative).
"""

from __future__ import annotations

import contextlib
import os
import sys
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from anklegait._extras import require
from anklegait.data.opensim.foot_loads import AssignedLoads, FootLoad, assign_plates
from anklegait.data.opensim.inertia import BodyInertia, body_inertias
from anklegait.data.opensim.kinematics import model_for, resolve_engine
from anklegait.data.opensim.legs import leg_of
from anklegait.data.opensim.manifest import TrialSpec
from anklegait.data.opensim.model import OsimModel
from anklegait.data.opensim.recording import coordinates_si
from anklegait.data.opensim.signals import lowpass
from anklegait.data.opensim.storage import read_storage
from anklegait.data.rotations import axis_angle
from anklegait.data.schema import DataFormatError

Array = NDArray[np.float64]
GRAVITY_MPS2 = np.array([0.0, -9.80665, 0.0])
DEFAULT_LOWPASS_HZ = 6.0


@dataclass(frozen=True)
class Segment:
    """One rigid body of the foot subtree over time: mass (kg), inertia about the mass centre
    (kg m², body frame), orientation (N, 3, 3) and mass-centre position in ground (N, 3, m)."""

    mass_kg: float
    inertia_kgm2: Array
    R: Array
    com_m: Array


def _vee(S: Array) -> Array:
    """Vector of the antisymmetric part of (N, 3, 3) matrices."""
    A = 0.5 * (S - np.swapaxes(S, 1, 2))
    return np.stack([A[:, 2, 1], A[:, 0, 2], A[:, 1, 0]], axis=1)


def newton_euler_moment(
    time_s: Array,
    segments: list[Segment],
    joint_centre_m: Array,
    axis: Array,
    force_n: Array,
    moment_origin_nm: Array,
) -> Array:
    """Generalised force (N m) about unit ``axis`` (N, 3) at ``joint_centre_m`` (N, 3) that
    the proximal segment must apply to ``segments`` loaded by the ground wrench (force and
    moment about the ground origin, N and N m); positive about ``axis``."""
    A = joint_centre_m
    total = np.zeros_like(A)
    for seg in segments:
        acc = np.gradient(np.gradient(seg.com_m, time_s, axis=0), time_s, axis=0)
        Rdot = np.gradient(seg.R, time_s, axis=0)
        omega = _vee(Rdot @ np.swapaxes(seg.R, 1, 2))
        I_g = seg.R @ seg.inertia_kgm2 @ np.swapaxes(seg.R, 1, 2)
        H = np.einsum("nij,nj->ni", I_g, omega)
        dH = np.gradient(H, time_s, axis=0)
        total += np.cross(seg.com_m - A, seg.mass_kg * (acc - GRAVITY_MPS2)) + dH
    grf_about_a = moment_origin_nm - np.cross(A, force_n)
    return np.asarray(np.einsum("ni,ni->n", total - grf_about_a, axis))


def distal_bodies(model: OsimModel, ankle_coordinate: str) -> list[str]:
    """Bodies whose chain to ground passes through the joint of ``ankle_coordinate``."""
    joint = model.joint_of(ankle_coordinate)
    return [b for b in model.joints if any(j.name == joint.name for j in model.chain(b))]


def ankle_frame(
    model: OsimModel, ankle_coordinate: str, q: dict[str, Array], n: int
) -> tuple[Array, Array]:
    """Joint centre (N, 3, m) and rotation axis (N, 3, unit) of ``ankle_coordinate`` in ground
    (the child offset frame's origin; the axis as the spatial transform applies it)."""
    joint = model.joint_of(ankle_coordinate)
    R_p, _ = model.transform_in_ground(joint.parent, q, n)
    R_f = R_p @ joint.parent_offset[0]
    R_c, p_c = model.transform_in_ground(joint.child, q, n)
    centre = p_c + np.einsum("nij,j->ni", R_c, joint.child_offset[1])
    values = model._values(joint, q, n)
    for ax in joint.rotations:
        if ax.coordinate == ankle_coordinate:
            return centre, np.einsum("nij,j->ni", R_f, ax.axis)
        R_f = R_f @ axis_angle(ax.axis, ax.value(values, n))
    raise DataFormatError(f"{model.path}: coordinate '{ankle_coordinate}' rotates no axis")


def builtin_ankle_moment(
    model: OsimModel,
    inertias: dict[str, BodyInertia],
    ankle_coordinate: str,
    time_s: Array,
    q: dict[str, Array],
    load: FootLoad,
) -> Array:
    """Ankle generalised force (N m, positive about the coordinate's axis) by foot
    Newton–Euler, for coordinates ``q`` (already filtered) at ``time_s``."""
    n = time_s.size
    segments = []
    for body in distal_bodies(model, ankle_coordinate):
        inertia = inertias.get(body)
        if inertia is None or inertia.mass_kg <= 0:
            continue
        R, p = model.transform_in_ground(body, q, n)
        com = p + np.einsum("nij,j->ni", R, inertia.com_m)
        segments.append(Segment(inertia.mass_kg, inertia.inertia_kgm2, R, com))
    centre, axis = ankle_frame(model, ankle_coordinate, q, n)
    force, moment = load.at(time_s)
    return newton_euler_moment(time_s, segments, centre, axis, force, moment)


@dataclass(frozen=True)
class AnkleKinetics:
    """Ankle moments of one recording at the IK frame times ``time_s`` (s): per side the
    plantarflexion-positive moment (N m), the foot's vertical GRF (N) and its contact flag."""

    trial_id: str
    time_s: Array
    moment_nm: dict[str, Array]
    force_y_n: dict[str, Array]
    contact: dict[str, NDArray[np.bool_]]
    body_mass_kg: float
    engine: str
    lowpass_hz: float
    notes: list[str] = field(default_factory=list)


def _write_storage(path: Path, name: str, time_s: Array, columns: dict[str, Array],
                   in_degrees: bool) -> None:  # fmt: skip
    """An OpenSim Storage (``.mot``) file."""
    names = ["time", *columns]
    data = np.column_stack([time_s, *columns.values()])
    head = (f"{name}\nversion=1\nnRows={data.shape[0]}\nnColumns={data.shape[1]}\n"
            f"inDegrees={'yes' if in_degrees else 'no'}\nendheader\n")  # fmt: skip
    body = "\n".join("\t".join(f"{v:.8g}" for v in row) for row in data)
    path.write_text(head + "\t".join(names) + "\n" + body + "\n")


_EXTERNAL_FORCE = """<ExternalForce name="{side}">
<applied_to_body>{body}</applied_to_body>
<force_expressed_in_body>ground</force_expressed_in_body>
<point_expressed_in_body>ground</point_expressed_in_body>
<force_identifier>{side}_force_v</force_identifier>
<point_identifier>{side}_force_p</point_identifier>
<torque_identifier>{side}_torque_</torque_identifier>
</ExternalForce>"""

_SETUP = """<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000"><InverseDynamicsTool name="anklegait_id">
<results_directory>{out}</results_directory>
<model_file>{model}</model_file>
<time_range>{t0:.6f} {t1:.6f}</time_range>
<forces_to_exclude>Muscles Actuators</forces_to_exclude>
<external_loads_file>{ext}</external_loads_file>
<coordinates_file>{coords}</coordinates_file>
<lowpass_cutoff_frequency_for_coordinates>{cutoff}</lowpass_cutoff_frequency_for_coordinates>
<output_gen_force_file>id.sto</output_gen_force_file>
</InverseDynamicsTool></OpenSimDocument>
"""


@contextlib.contextmanager
def _quiet_stdout() -> Iterator[None]:
    """Silence the C++ side's stdout (OpenSim prints the model summary there)."""
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 1)
            yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)


def opensim_ankle_moments(
    spec: TrialSpec,
    model: OsimModel,
    time_s: Array,
    q: dict[str, Array],
    in_degrees: bool,
    assigned: AssignedLoads,
    feet: dict[str, str],
    lowpass_hz: float,
) -> dict[str, Array]:
    """``ankle_angle_{r,l}_moment`` (N m, dorsiflexion positive) from OpenSim's
    ``InverseDynamicsTool`` for the IK file's own (unfiltered) coordinate columns ``q`` at
    ``time_s`` (rotational ones in degrees when ``in_degrees``)."""
    osim = require("opensim", "opensim")
    osim.Logger.setLevelString("error")
    osim.Logger.removeFileSink()  # no opensim.log in the working directory
    with tempfile.TemporaryDirectory(prefix="anklegait_id_") as tmp:
        d = Path(tmp)
        _write_storage(d / "coords.mot", "coordinates", time_s, q, in_degrees)
        grf_cols: dict[str, Array] = {}
        t_grf = next(iter(assigned.loads.values())).time_s
        for side, load in assigned.loads.items():
            p, tq = load.cop_and_torque(assigned.plane_y_m)
            for k, ax in enumerate("xyz"):
                grf_cols[f"{side}_force_v{ax}"] = load.force_n[:, k]
                grf_cols[f"{side}_force_p{ax}"] = p[:, k]
                grf_cols[f"{side}_torque_{ax}"] = tq[:, k]
        _write_storage(d / "grf.mot", "grf", t_grf, grf_cols, False)
        forces = "\n".join(_EXTERNAL_FORCE.format(side=s, body=b) for s, b in feet.items())
        (d / "ext.xml").write_text(
            '<?xml version="1.0" encoding="UTF-8" ?>\n<OpenSimDocument Version="40000">'
            f'<ExternalLoads name="loads"><objects>{forces}</objects>'
            f"<datafile>{d / 'grf.mot'}</datafile></ExternalLoads></OpenSimDocument>\n"
        )
        setup = _SETUP.format(out=d, model=Path(spec.model).resolve(), t0=time_s[0],
                              t1=time_s[-1], ext=d / "ext.xml", coords=d / "coords.mot",
                              cutoff=lowpass_hz)  # fmt: skip
        (d / "setup.xml").write_text(setup)
        try:
            with _quiet_stdout():
                ok = osim.InverseDynamicsTool(str(d / "setup.xml")).run()
        except Exception as exc:  # OpenSim raises its own exception types
            raise DataFormatError(
                f"{spec.trial_id}: OpenSim inverse dynamics failed ({exc})"
            ) from exc
        if not ok or not (d / "id.sto").is_file():
            raise DataFormatError(f"{spec.trial_id}: OpenSim inverse dynamics wrote no output")
        out = read_storage(d / "id.sto")
        result = {}
        for side in feet:
            coord = leg_of(model, side).ankle
            result[side] = np.interp(time_s, out.time_s, out.column(f"{coord}_moment"))
        return result


def ankle_kinetics(
    spec: TrialSpec, engine: str = "auto", lowpass_hz: float = DEFAULT_LOWPASS_HZ
) -> AnkleKinetics:
    """Ankle moments of both feet of one recording (see the module docstring)."""
    if spec.grf is None or not (spec.grf_right_vy or spec.grf_left_vy):
        raise DataFormatError(f"{spec.trial_id}: no GRF file or plate columns; no kinetics")
    used = resolve_engine(engine)
    model = model_for(spec.model)
    ik = read_storage(spec.ik)
    q_raw = {k: (np.unwrap(v) if model.coordinates[k].motion_type == "rotational" else v)
             for k, v in coordinates_si(ik, model).items()}  # fmt: skip
    t = ik.time_s
    q = {k: lowpass(v, ik.rate_hz, lowpass_hz) for k, v in q_raw.items()}
    legs = {s: leg_of(model, s) for s in ("right", "left")}
    heels = {s: model.transform_in_ground(lg.foot, q, t.size)[1] for s, lg in legs.items()}
    grf = read_storage(spec.grf)
    plates = {s: c for s, c in (("right", spec.grf_right_vy), ("left", spec.grf_left_vy)) if c}
    assigned = assign_plates(grf, plates, t, heels)
    if used == "opensim":
        feet = {s: lg.foot for s, lg in legs.items()}
        raw = {k: ik.column(k) for k in q_raw}
        tau = opensim_ankle_moments(
            spec, model, t, raw, ik.angles_in_degrees, assigned, feet, lowpass_hz
        )
    else:
        inertias = body_inertias(spec.model)
        tau = {s: builtin_ankle_moment(model, inertias, lg.ankle, t, q, assigned.loads[s])
               for s, lg in legs.items()}  # fmt: skip
    fy = {s: assigned.loads[s].at(t)[0][:, 1] for s in legs}
    contact = {
        s: np.interp(t, assigned.loads[s].time_s, assigned.loads[s].contact.astype(float)) > 0.5
        for s in legs
    }
    mass = float(sum(b.mass_kg for b in body_inertias(spec.model).values()))
    return AnkleKinetics(spec.trial_id, t, {s: -v for s, v in tau.items()}, fy, contact, mass,
                         used, lowpass_hz, assigned.notes)  # fmt: skip


def compare_engines(spec: TrialSpec, lowpass_hz: float = DEFAULT_LOWPASS_HZ) -> dict[str, Any]:
    """OpenSim's ``InverseDynamicsTool`` against the built-in foot Newton–Euler on one
    recording: per side the RMS and largest difference (Nm/kg) over the trial (the first
    and last 5 frames, where the filters' edges differ, left out) and both peaks."""
    a = ankle_kinetics(spec, engine="builtin", lowpass_hz=lowpass_hz)
    b = ankle_kinetics(spec, engine="opensim", lowpass_hz=lowpass_hz)
    out: dict[str, Any] = {"trial_id": spec.trial_id, "lowpass_hz": lowpass_hz,
                           "body_mass_kg": a.body_mass_kg}  # fmt: skip
    for side in a.moment_nm:
        x, y = a.moment_nm[side][5:-5] / a.body_mass_kg, b.moment_nm[side][5:-5] / b.body_mass_kg
        out[side] = {
            "rms_difference_nm_per_kg": float(np.sqrt(np.mean((x - y) ** 2))),
            "max_difference_nm_per_kg": float(np.max(np.abs(x - y))),
            "peak_builtin_nm_per_kg": float(x.max()),
            "peak_opensim_nm_per_kg": float(y.max()),
        }
    return out

"""Heel strikes of one recording: plate strikes given to the foot that made them, kinematic
strikes, and the choice between them (see :mod:`.events` and ``docs/importing.md``)."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from anklegait.data.opensim import events as ev
from anklegait.data.opensim.manifest import TrialSpec
from anklegait.data.opensim.options import ImportOptions
from anklegait.data.opensim.recording import Recording
from anklegait.data.opensim.storage import read_storage

Array = NDArray[np.float64]


def plate_strikes(
    spec: TrialSpec, time_s: Array, ahead: dict[str, Array], opt: ImportOptions
) -> tuple[dict[str, Array] | None, list[str]]:
    """Plate heel strikes per side, each checked against the kinematics: the striking foot
    is the one whose heel is ahead (by more than ``plate_side_margin_m``); a strike the
    kinematics put on the other foot is moved there, with a note (a plate's column name
    says which plate it is, not which foot stepped on it)."""
    columns = {"right": spec.grf_right_vy, "left": spec.grf_left_vy}
    if spec.grf is None or not any(columns.values()):
        return None, []
    grf = read_storage(spec.grf)
    out: dict[str, list[float]] = {"right": [], "left": []}
    notes: list[str] = []
    diff = ahead["right"] - ahead["left"]
    for side, column in columns.items():
        if column is None:
            continue
        for t in ev.grf_heel_strikes(grf.time_s, grf.column(column), opt.grf):
            d = float(np.interp(t, time_s, diff))
            foot = side
            if abs(d) > opt.plate_side_margin_m:
                foot = "right" if d > 0 else "left"
            if foot != side:
                notes.append(
                    f"{spec.trial_id}: strike at {t:.3f} s on '{column}' is the {foot} foot "
                    f"(its heel is {abs(d):.2f} m ahead); moved to the {foot} side"
                )
            out[foot].append(float(t))
    return {k: np.sort(np.asarray(v)) for k, v in out.items()}, notes


def leg_events(
    rec: Recording, ahead: Array, height: Array, opt: ImportOptions, plate: Array | None
) -> tuple[Array, Array | None, Array, dict[str, Any]]:
    """Kinematic strikes, in-range plate strikes, their kinematic-minus-plate errors (s)."""
    kin = ev.heel_landing_strikes(rec.time_s, ahead, height, opt.kinematic)
    info: dict[str, Any] = {
        "kinematic_strikes": int(kin.size),
        "kinematic_method": opt.kinematic.method,
    }
    if plate is None:
        return kin, None, np.zeros(0), info
    t0, t1 = rec.time_s[0], rec.time_s[-1]
    plate = plate[(plate >= t0) & (plate <= t1)]
    err, _ = ev.match_events(plate, kin, opt.kinematic.match_tolerance_s)
    info["plate_strikes"] = int(plate.size)
    info["kinematic_minus_plate_frames"] = [float(e * opt.rate_hz) for e in err if np.isfinite(e)]
    return kin, plate, err[np.isfinite(err)], info


def choose_strikes(
    rec: Recording,
    kin: Array,
    plate: Array | None,
    bias_s: float,
    opt: ImportOptions,
    info: dict[str, Any],
) -> Array:
    """Plates alone where they cover every stride the kinematics see; else plates plus the
    kinematic strikes no plate strike is near, shifted by ``-bias_s``."""
    if plate is None:
        info["event_source"] = "kinematics"
        return kin
    t0, t1 = rec.time_s[0], rec.time_s[-1]
    _, back = ev.match_events(kin, plate, opt.kinematic.match_tolerance_s)
    edge = (kin < t0 + 0.1) | (kin > t1 - 0.1)
    if bool(np.all((back >= 0) | edge)) and plate.size >= 2:
        info["event_source"] = "plates"
        return plate
    info["event_source"] = "plates + kinematics"
    info["kinematic_bias_s"] = bias_s
    return ev.merge_strikes(plate, kin, opt.kinematic.match_tolerance_s, bias_s)

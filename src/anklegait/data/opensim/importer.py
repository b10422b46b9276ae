"""Import OpenSim recordings (IK + model + GRF) into an anklegait :class:`Dataset`.

One output trial per (subject, trial, side). See ``docs/importing.md`` for every
convention; in short, for each recording:

1. the IK coordinates are read (degrees converted for rotational coordinates), low-passed
   (zero-lag, ``lowpass_hz``) and resampled to ``rate_hz``;
2. pelvis, tibia and foot poses in ground come from the model (OpenSim or built-in);
3. the direction of travel (heading) is the pelvis's net horizontal displacement, or on a
   treadmill (or when the pelvis moves less than ``min_travel_m``) the mean horizontal
   direction of the pelvis's forward axis;
4. the :class:`VirtualImu` turns the tibia orientation into the six shank signals;
5. heel strikes come from the GRF plates and, where plates miss strides, from kinematics;
   the phase is linear between strikes of the same leg.
"""

from __future__ import annotations

import hashlib
import time
import warnings
import zlib
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, TypedDict, Unpack

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from anklegait import __version__
from anklegait.data.dataset import Dataset
from anklegait.data.opensim import events as ev
from anklegait.data.opensim.kinematics import (
    BodyPose,
    body_poses,
    model_for,
    resolve_engine,
)
from anklegait.data.opensim.legs import Leg, leg_of
from anklegait.data.opensim.manifest import TrialSpec, read_manifest
from anklegait.data.opensim.options import ImportOptions
from anklegait.data.opensim.recording import (
    Recording,
    heading_from_pelvis,
    load_recording,
    pelvis_speed,
)
from anklegait.data.opensim.signals import derivative
from anklegait.data.opensim.trial_events import choose_strikes, leg_events, plate_strikes
from anklegait.data.rotations import euler_zxy, rot
from anklegait.data.schema import REQUIRED_COLUMNS, DataFormatError, validate_frame
from anklegait.data.virtual_imu import VirtualImu

Array = NDArray[np.float64]


@dataclass
class ImportResult:
    """The imported dataset, the trials that were skipped (trial id, reason), one report
    per imported recording (heading, speed, events, timing) and every warning raised while
    importing a trial (trial id, message), collected instead of printed."""

    dataset: Dataset
    skipped: list[tuple[str, str]] = field(default_factory=list)
    reports: list[dict[str, Any]] = field(default_factory=list)
    warnings: list[tuple[str, str]] = field(default_factory=list)


class ImportKwargs(TypedDict, total=False):
    """The keyword arguments of :func:`import_specs` that :func:`import_manifest` and
    :func:`import_trial` pass on (defaults there)."""

    engine: str
    rate_hz: float
    sides: Sequence[str]
    imu: VirtualImu | None
    seed: int
    options: ImportOptions | None
    progress: Callable[[TrialSpec, str | None], None] | None


def _side_frame(
    spec: TrialSpec,
    leg: Leg,
    rec: Recording,
    poses: dict[str, BodyPose],
    heading: float,
    speed: float,
    strikes: Array,
    other_strikes: Array,
    imu: VirtualImu,
    rng: np.random.Generator,
    opt: ImportOptions,
) -> pd.DataFrame:
    t = rec.time_s
    signals = imu.measure(poses[leg.tibia].R, t, heading, leg.side, rng)
    ph = ev.phase_from_strikes(t, strikes, opt.max_stride_s, other_strikes)
    ankle = rec.q_deg[leg.ankle]
    R_tp = rot("y", -heading) @ poses[leg.pelvis].R
    pelvis = np.rad2deg(np.unwrap(euler_zxy(R_tp), axis=0))
    mirror = -1.0 if leg.side == "left" else 1.0
    n = t.size
    cols: dict[str, Any] = {
        "subject": np.full(n, spec.subject, dtype=object),
        "trial": np.full(n, spec.trial, dtype=object),
        "task": np.full(n, spec.task_label, dtype=object),
        "side": np.full(n, leg.side, dtype=object),
        "time_s": t,
        **signals,
        "phase_pct": ph.phase_pct,
        "speed_mps": np.full(n, speed),
        "ankle_angle_deg": ankle,
        "ankle_velocity_dps": derivative(ankle, opt.rate_hz),
        "stride_valid": ph.stride_valid,
        "source": np.full(n, spec.dataset, dtype=object),
        "sample_rate_hz": np.full(n, opt.rate_hz),
        "stride_index": ph.stride_index,
        "heel_strike": ph.heel_strike,
        "pelvis_tilt_deg": pelvis[:, 0],
        "pelvis_list_deg": mirror * pelvis[:, 1],
        "pelvis_rotation_deg": mirror * pelvis[:, 2],
        "hip_flexion_deg": rec.q_deg[leg.hip_flexion],
        "hip_adduction_deg": rec.q_deg[leg.hip_adduction],
        "hip_rotation_deg": rec.q_deg[leg.hip_rotation],
        "knee_angle_deg": leg.knee_flexion_sign * rec.q_deg[leg.knee],
    }
    frame = pd.DataFrame(cols)
    validate_frame(frame, where=f"{spec.trial_id} ({leg.side})")
    return frame


def _file_info(spec: TrialSpec) -> dict[str, dict[str, Any]]:
    """Path, size and SHA-256 of each input file (provenance)."""
    out: dict[str, dict[str, Any]] = {}
    for role, path in (("ik", spec.ik), ("model", spec.model), ("grf", spec.grf)):
        if path is not None and path.is_file():
            digest = hashlib.sha256(path.read_bytes()).hexdigest()
            out[role] = {"path": str(path), "bytes": path.stat().st_size, "sha256": digest}
    return out


def _rng(seed: int, spec: TrialSpec) -> np.random.Generator:
    return np.random.default_rng([seed, zlib.crc32(spec.trial_id.encode())])


def import_spec(
    spec: TrialSpec,
    options: ImportOptions | None = None,
    imu: VirtualImu | None = None,
    seed: int = 0,
) -> tuple[list[pd.DataFrame], dict[str, Any]]:
    """Import one recording: one frame per requested side, and a report dict."""
    opt = options or ImportOptions()
    imu = imu or VirtualImu()
    start = time.perf_counter()
    model = model_for(spec.model)
    task = spec.task_label
    both = {side: leg_of(model, side) for side in ("right", "left")}
    legs = [both[side] for side in opt.sides]
    rec = load_recording(spec, model, list(both.values()), opt)
    pelvis_body = legs[0].pelvis
    bodies = tuple(
        dict.fromkeys([pelvis_body, *[b for lg in both.values() for b in (lg.tibia, lg.foot)]])
    )
    poses, engine = body_poses(model, rec.q, bodies, opt.engine)
    heading, heading_how = heading_from_pelvis(poses[pelvis_body], spec.treadmill, opt.min_travel_m)
    report: dict[str, Any] = {
        "trial_id": spec.trial_id,
        "files": _file_info(spec),
        "task": task,
        "engine": engine,
        "heading_deg": float(np.rad2deg(heading)),
        "heading_from": heading_how,
        "ik_rate_hz": rec.native_rate_hz,
        "warnings": [],
    }
    speed = _trial_speed(spec, poses[pelvis_body], opt, report)
    h = np.array([np.cos(heading), 0.0, -np.sin(heading)])
    ahead = {s: (poses[lg.foot].p - poses[pelvis_body].p) @ h for s, lg in both.items()}
    plates, notes = plate_strikes(spec, rec.time_s, ahead, opt)
    report["plate_side_fixes"] = notes
    rng = _rng(seed, spec)
    found = {}
    for side in both:
        plate = None if plates is None else plates[side]
        found[side] = leg_events(rec, ahead[side], poses[both[side].foot].p[:, 1], opt, plate)
    errors = np.concatenate([f[2] for f in found.values()])
    bias = float(np.median(errors)) if errors.size else 0.0
    strikes: dict[str, Array] = {}
    for side, (kin, plate, _, info) in found.items():
        strikes[side] = choose_strikes(rec, kin, plate, bias, opt, info)
    frames = []
    for leg in legs:
        other = strikes["left" if leg.side == "right" else "right"]
        frame = _side_frame(
            spec, leg, rec, poses, heading, speed, strikes[leg.side], other, imu, rng, opt
        )
        info = found[leg.side][3]
        info["valid_strides"] = int(frame["stride_index"].max() + 1)
        report[leg.side] = info
        frames.append(frame)
    report["seconds"] = time.perf_counter() - start
    return frames, report


def _trial_speed(
    spec: TrialSpec, pelvis: BodyPose, opt: ImportOptions, report: dict[str, Any]
) -> float:
    measured = pelvis_speed(pelvis, opt.rate_hz)
    report["pelvis_speed_mps"] = measured
    report["manifest_speed_mps"] = spec.speed_mps
    if spec.treadmill:
        if spec.speed_mps is None:
            raise DataFormatError(f"{spec.trial_id}: treadmill trial without a speed")
        report["speed_from"] = "manifest (treadmill belt)"
        return spec.speed_mps
    report["speed_from"] = "pelvis translation"
    if spec.speed_mps is not None and abs(measured - spec.speed_mps) > opt.speed_warn_mps:
        msg = (
            f"{spec.trial_id}: pelvis speed {measured:.2f} m/s differs from the given "
            f"{spec.speed_mps:.2f} m/s"
        )
        warnings.warn(msg, stacklevel=2)
        report["warnings"].append(msg)
    return measured


def import_specs(
    specs: Sequence[TrialSpec],
    *,
    engine: str = "auto",
    rate_hz: float = 100.0,
    sides: Sequence[str] = ("right", "left"),
    imu: VirtualImu | None = None,
    seed: int = 0,
    options: ImportOptions | None = None,
    progress: Callable[[TrialSpec, str | None], None] | None = None,
) -> ImportResult:
    """Import several recordings; a failing one is listed in ``skipped`` and the rest go on.
    Warnings raised while importing a trial go to ``ImportResult.warnings``."""
    opt = options or ImportOptions(engine=engine, rate_hz=rate_hz, sides=tuple(sides))
    resolve_engine(opt.engine)  # a missing OpenSim package fails once, naming the pip extra
    imu = imu or VirtualImu()
    frames: list[pd.DataFrame] = []
    result = ImportResult(Dataset(pd.DataFrame(columns=list(REQUIRED_COLUMNS))))
    for spec in specs:
        error: str | None = None
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                parts, report = import_spec(spec, opt, imu, seed)
                frames += parts
                result.reports.append(report)
            except DataFormatError as exc:
                error = str(exc)
                result.skipped.append((spec.trial_id, error))
            except Exception as exc:  # one bad trial must never abort the others
                error = f"{type(exc).__name__}: {exc} (while importing {spec.ik})"
                result.skipped.append((spec.trial_id, error))
        for msg in dict.fromkeys(str(w.message) for w in caught):  # once each, in order
            result.warnings.append((spec.trial_id, msg))
        if progress is not None:
            progress(spec, error)
    if frames:
        frame = pd.concat(frames, ignore_index=True)
        result.dataset = Dataset(frame, _provenance(opt, imu, seed, result))
    return result


def _provenance(
    opt: ImportOptions, imu: VirtualImu, seed: int, result: ImportResult
) -> dict[str, Any]:
    errors = [
        e
        for r in result.reports
        for s in ("right", "left")
        if s in r
        for e in r[s].get("kinematic_minus_plate_frames", [])
    ]
    return {
        "importer": "anklegait.data.opensim",
        "anklegait_version": __version__,
        "options": {k: v for k, v in asdict(opt).items()},
        "virtual_imu": asdict(imu),
        "seed": seed,
        "trials": result.reports,
        "skipped": [{"trial": t, "reason": r} for t, r in result.skipped],
        "warnings": [{"trial": t, "message": m} for t, m in result.warnings],
        "kinematic_event_error_frames": {
            "n": len(errors),
            "mean": float(np.mean(errors)) if errors else None,
            "mean_abs": float(np.mean(np.abs(errors))) if errors else None,
            "max_abs": float(np.max(np.abs(errors))) if errors else None,
        },
    }


def import_manifest(
    root: str | Path, *, allow_outside: bool = False, **kwargs: Unpack[ImportKwargs]
) -> ImportResult:
    """Import every trial of ``root/MANIFEST.tsv`` (see :mod:`.manifest`; files outside the
    root only with ``allow_outside``); the other keyword arguments are :func:`import_specs`'."""
    result = import_specs(read_manifest(root, allow_outside=allow_outside), **kwargs)
    result.dataset.provenance["root"] = str(Path(root).resolve())
    return result


def import_trial(
    ik: str | Path,
    model: str | Path,
    *,
    grf: str | Path | None = None,
    speed_mps: float | None = None,
    subject: str = "subject",
    trial: str | None = None,
    task: str = "walk",
    dataset: str = "opensim",
    grf_right_vy: str | None = None,
    grf_left_vy: str | None = None,
    treadmill: bool | None = None,
    **kwargs: Unpack[ImportKwargs],
) -> ImportResult:
    """Import one recording from explicit files. With ``speed_mps`` and ``treadmill`` not
    false, the trial is treated as a treadmill trial at that speed; otherwise the speed is the
    pelvis's. The other keyword arguments are :func:`import_specs`'. Unlike
    :func:`import_manifest` a bad file raises :class:`DataFormatError`."""
    on_treadmill = speed_mps is not None if treadmill is None else treadmill
    task_text = f"{'treadmill' if on_treadmill else 'overground'} {task}"
    spec = TrialSpec(
        dataset=dataset,
        subject=subject,
        trial=trial or Path(ik).stem,
        task=task_text,
        ik=Path(ik),
        model=Path(model),
        grf=Path(grf) if grf else None,
        speed_mps=speed_mps,
        grf_right_vy=grf_right_vy,
        grf_left_vy=grf_left_vy,
    )
    result = import_specs([spec], **kwargs)
    if result.skipped:
        raise DataFormatError(result.skipped[0][1])
    return result

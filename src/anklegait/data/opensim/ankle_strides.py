"""Per-stride ankle moment curves of real recordings, for the ankle-load template.

Strides come from the importer (heel strikes from the plates and, where they miss strides,
from kinematics; :mod:`.importer`); a stride counts for kinetics only when its heel strike
is a plate contact of that foot (onset within ``onset_tolerance_s``), the contact ends
(toe-off) inside the stride and no other contact of that foot starts before the next heel
strike: then the foot's load is known over the whole stride (stance on the plate, swing in
the air). In the shared overground trials that is about one stride per foot and trial; on
the instrumented treadmill every complete stride.

Each stride's moment (Nm per kg body mass, plantarflexion positive) is resampled on the
stance fraction ``s = (t - t_hs) / (t_to - t_hs)`` and the swing fraction ``s' = (t - t_to)
/ (t_hs,next - t_to)`` (midpoints of ``n_stance`` / ``n_swing`` bins) and on the cycle
phase (``n_phase`` points); the ankle angle (deg, dorsiflexion positive) on the cycle phase.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from anklegait.data.opensim.importer import import_spec
from anklegait.data.opensim.inverse_dynamics import (
    DEFAULT_LOWPASS_HZ,
    AnkleKinetics,
    ankle_kinetics,
)
from anklegait.data.opensim.manifest import TrialSpec
from anklegait.data.opensim.options import ImportOptions
from anklegait.data.schema import DataFormatError

Array = NDArray[np.float64]
OFF_N = 20.0  # the importer's contact-off threshold (N)


def bin_centres(n: int) -> Array:
    """Midpoints of ``n`` equal bins of [0, 1]."""
    return np.asarray((np.arange(n) + 0.5) / n)


@dataclass(frozen=True)
class KineticStrides:
    """Stride curves (rows = strides) and their metadata."""

    trial_id: NDArray[np.str_]
    subject: NDArray[np.str_]
    side: NDArray[np.str_]
    task: NDArray[np.str_]
    speed_mps: Array
    duration_s: Array
    toe_off_frac: Array
    peak_moment_nm_per_kg: Array
    stance_moment: Array
    swing_moment: Array
    moment: Array
    angle_deg: Array
    body_mass_kg: Array

    @property
    def n_strides(self) -> int:
        """Number of strides."""
        return int(self.speed_mps.size)

    def select(self, mask: NDArray[np.bool_]) -> KineticStrides:
        """The strides where ``mask`` is true."""
        m = np.asarray(mask, dtype=bool)
        return KineticStrides(**{k: v[m] for k, v in self.__dict__.items()})

    @staticmethod
    def concatenate(parts: Sequence[KineticStrides]) -> KineticStrides:
        """All strides of ``parts`` (at least one)."""
        keys = KineticStrides.__dataclass_fields__
        return KineticStrides(**{k: np.concatenate([getattr(p, k) for p in parts]) for k in keys})


@dataclass
class TrialReport:
    """What one trial gave: strides per side, why others were left out, plate notes."""

    trial_id: str
    engine: str
    body_mass_kg: float
    strides: dict[str, int] = field(default_factory=dict)
    rejected: dict[str, int] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        return dict(self.__dict__)


def _edges(mask: NDArray[np.bool_]) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """Indices where ``mask`` turns on and where it turns off (first False sample)."""
    d = np.diff(mask.astype(np.int8))
    return np.flatnonzero(d == 1) + 1, np.flatnonzero(d == -1) + 1


def _toe_off_time(t: Array, fy: Array, stop: int) -> float:
    """Time (s) the vertical force falls through ``OFF_N`` just before sample ``stop``."""
    j = max(stop, 1)
    f0, f1 = fy[j - 1], fy[min(j, fy.size - 1)]
    frac = (f0 - OFF_N) / (f0 - f1) if f0 != f1 else 0.0
    return float(t[j - 1] + np.clip(frac, 0.0, 1.0) * (t[min(j, t.size - 1)] - t[j - 1]))


def stride_windows(
    kin: AnkleKinetics, side: str, frame: pd.DataFrame, onset_tolerance_s: float = 0.04
) -> tuple[list[tuple[float, float, float]], int]:
    """(heel strike, toe-off, next heel strike) times of the strides of ``frame`` (one
    imported side) whose load is known, and how many complete strides were left out."""
    t = frame["time_s"].to_numpy(float)
    sid = frame["stride_index"].to_numpy(int)
    on, off = _edges(kin.contact[side])
    t_on, t_k = kin.time_s[on], kin.time_s
    out, rejected = [], 0
    for k in np.unique(sid[sid >= 0]):
        idx = np.flatnonzero(sid == k)
        if idx[-1] + 1 >= t.size:
            continue
        t0, t1 = t[idx[0]], t[idx[-1] + 1]
        near = np.flatnonzero(np.abs(t_on - t0) <= onset_tolerance_s)
        later = off[off > on[near[0]]] if near.size else off[:0]
        if not near.size or not later.size:
            rejected += 1
            continue
        t_off = _toe_off_time(t_k, kin.force_y_n[side], int(later[0]))
        again = (t_on > t_on[near[0]] + 0.05) & (t_on < t1 - onset_tolerance_s)
        if t_off >= t1 - 0.02 or t_off - t0 < 0.1 or np.any(again):
            rejected += 1
            continue
        out.append((float(t0), t_off, float(t1)))
    return out, rejected


def trial_strides(
    spec: TrialSpec,
    engine: str = "auto",
    lowpass_hz: float = DEFAULT_LOWPASS_HZ,
    n_stance: int = 60,
    n_swing: int = 40,
    n_phase: int = 100,
) -> tuple[KineticStrides | None, TrialReport]:
    """Kinetic strides of one recording (``None`` when it has none) and its report."""
    kin = ankle_kinetics(spec, engine=engine, lowpass_hz=lowpass_hz)
    frames, _ = import_spec(spec, ImportOptions(engine="builtin"))
    report = TrialReport(spec.trial_id, kin.engine, kin.body_mass_kg, notes=list(kin.notes))
    rows: dict[str, list[Any]] = {k: [] for k in KineticStrides.__dataclass_fields__}
    s_st, s_sw, grid = bin_centres(n_stance), bin_centres(n_swing), np.arange(n_phase) / n_phase
    for frame in frames:
        side = str(frame["side"].iloc[0])
        windows, rejected = stride_windows(kin, side, frame)
        report.strides[side], report.rejected[side] = len(windows), rejected
        moment = kin.moment_nm[side] / kin.body_mass_kg
        ft, fa = frame["time_s"].to_numpy(float), frame["ankle_angle_deg"].to_numpy(float)
        for t0, t_to, t1 in windows:
            inside = (kin.time_s >= t0) & (kin.time_s <= t_to)
            rows["stance_moment"].append(np.interp(t0 + s_st * (t_to - t0), kin.time_s, moment))
            rows["swing_moment"].append(np.interp(t_to + s_sw * (t1 - t_to), kin.time_s, moment))
            rows["moment"].append(np.interp(t0 + grid * (t1 - t0), kin.time_s, moment))
            rows["angle_deg"].append(np.interp(t0 + grid * (t1 - t0), ft, fa))
            rows["peak_moment_nm_per_kg"].append(float(moment[inside].max()))
            rows["toe_off_frac"].append((t_to - t0) / (t1 - t0))
            rows["duration_s"].append(t1 - t0)
            rows["speed_mps"].append(float(frame["speed_mps"].iloc[0]))
            rows["body_mass_kg"].append(kin.body_mass_kg)
            for key, value in (("trial_id", spec.trial_id), ("subject", spec.subject),
                               ("side", side), ("task", spec.task_label)):  # fmt: skip
                rows[key].append(value)
    if not rows["speed_mps"]:
        return None, report
    arrays = {k: np.asarray(v) for k, v in rows.items()}
    return KineticStrides(**arrays), report


def collect_strides(
    specs: Sequence[TrialSpec],
    engine: str = "auto",
    lowpass_hz: float = DEFAULT_LOWPASS_HZ,
    progress: Any = None,
) -> tuple[KineticStrides, list[TrialReport], list[tuple[str, str]]]:
    """Kinetic strides of every recording; a failing one is listed as (trial, reason)."""
    parts, reports, skipped = [], [], []
    for spec in specs:
        try:
            strides, report = trial_strides(spec, engine, lowpass_hz)
        except DataFormatError as exc:
            skipped.append((spec.trial_id, str(exc)))
            continue
        reports.append(report)
        if strides is not None:
            parts.append(strides)
        if progress is not None:
            progress(spec)
    if not parts:
        raise DataFormatError("no recording gave a stride with a known ankle load")
    return KineticStrides.concatenate(parts), reports, skipped

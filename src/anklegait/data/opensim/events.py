"""Heel strikes and gait phase.

- From force plates: a hysteresis detector on the vertical GRF. Contact starts when the
  force rises above ``on_n`` and ends when it falls below ``off_n``; the strike time is the
  last upward crossing of ``off_n`` before the ``on_n`` crossing (linearly interpolated).
  A strike counts only after the foot was seen off the plate (a foot already on the plate
  when the recording starts is not a strike), and contacts shorter than
  ``min_contact_s`` are ignored.
- From kinematics (for strides the plates miss), in two steps: each stride is found where
  the heel (calcaneus origin) reaches its most anterior position relative to the pelvis
  along the direction of travel (Zeni, Richards & Higginson 2008, Gait Posture 27:710);
  the strike is then placed where the heel's descent ends: after the minimum of the
  heel's vertical velocity that follows that peak, the first time the velocity rises above
  ``-landing_speed_mps`` (``method="heel_landing"``, the default). ``method="heel_forward"``
  keeps the Zeni peak itself. On the shared data the landing is closer to the plate
  onsets in walking and varies less in both walking and running (``docs/importing.md``).
- Phase rises linearly 0 -> 100 % between consecutive strikes of the same leg; samples
  before the first and after the last strike, strides longer than ``max_stride_s`` and
  strides holding two or more strikes of the other leg (a strike was missed) are not valid
  strides: NaN phase, ``stride_valid`` false.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import pairwise

import numpy as np
from numpy.typing import NDArray
from scipy.signal import find_peaks

from anklegait.errors import ParameterError

Array = NDArray[np.float64]


@dataclass(frozen=True)
class GrfThresholds:
    """Hysteresis thresholds (N) and minimum durations (s) of the plate detector."""

    on_n: float = 50.0
    off_n: float = 20.0
    min_contact_s: float = 0.05
    min_swing_s: float = 0.05

    def __post_init__(self) -> None:
        if not (0.0 < self.off_n < self.on_n):
            raise ParameterError(f"need 0 < off_n < on_n, got off={self.off_n}, on={self.on_n}")
        if self.min_contact_s < 0 or self.min_swing_s < 0:
            raise ParameterError("minimum durations must be >= 0")


@dataclass(frozen=True)
class KinematicEventParams:
    """Peak picking of the heel-ahead-of-pelvis distance (m, s)."""

    min_step_interval_s: float = 0.35
    min_prominence_m: float = 0.03
    match_tolerance_s: float = 0.15
    method: str = "heel_landing"
    landing_speed_mps: float = 0.05
    landing_search_s: float = 0.3

    def __post_init__(self) -> None:
        if self.method not in ("heel_landing", "heel_forward"):
            raise ParameterError(
                f"method must be 'heel_landing' or 'heel_forward', got {self.method!r}"
            )


@dataclass(frozen=True)
class Phase:
    """Per-sample phase (%, NaN outside strides), stride index (-1 outside) and strike flags."""

    phase_pct: Array
    stride_index: NDArray[np.int64]
    stride_valid: NDArray[np.bool_]
    heel_strike: NDArray[np.bool_]


def grf_heel_strikes(
    time_s: Array, force_n: Array, thresholds: GrfThresholds | None = None
) -> Array:
    """Heel-strike times (s) from a vertical force signal with hysteresis."""
    th = thresholds or GrfThresholds()
    f = np.asarray(force_n, dtype=float)
    t = np.asarray(time_s, dtype=float)
    strikes: list[float] = []
    contact_start: float | None = None
    seen_off = False
    last_off = -np.inf
    in_contact = False
    for i in range(f.size):
        if not in_contact:
            if f[i] < th.off_n:
                seen_off = True
            elif f[i] > th.on_n and seen_off:
                in_contact = True
                contact_start = _upward_crossing(t, f, i, th.off_n)
        elif f[i] < th.off_n:
            in_contact = False
            assert contact_start is not None
            long_contact = t[i] - contact_start >= th.min_contact_s
            long_swing = contact_start - last_off >= th.min_swing_s
            if long_contact and long_swing:
                strikes.append(contact_start)
            last_off = float(t[i])
    if in_contact and contact_start is not None and t[-1] - contact_start >= th.min_contact_s:
        strikes.append(contact_start)
    return np.asarray(strikes, dtype=float)


def _upward_crossing(t: Array, f: Array, i: int, level: float) -> float:
    j = i
    while j > 0 and f[j - 1] >= level:
        j -= 1
    if j == 0:
        return float(t[0])
    f0, f1 = f[j - 1], f[j]
    frac = (level - f0) / (f1 - f0) if f1 != f0 else 0.0
    return float(t[j - 1] + frac * (t[j] - t[j - 1]))


def kinematic_heel_strikes(
    time_s: Array, heel_ahead_m: Array, params: KinematicEventParams | None = None
) -> Array:
    """Heel-strike times (s): maxima of the heel's forward distance from the pelvis (m)."""
    pr = params or KinematicEventParams()
    t = np.asarray(time_s, dtype=float)
    if t.size < 3:
        return np.zeros(0)
    dt = float(np.median(np.diff(t)))
    distance = max(1, round(pr.min_step_interval_s / dt))
    peaks, _ = find_peaks(heel_ahead_m, distance=distance, prominence=pr.min_prominence_m)
    peaks = peaks[(peaks > 0) & (peaks < t.size - 1)]
    return _refine_peaks(t, np.asarray(heel_ahead_m, dtype=float), peaks)


def heel_landing_strikes(
    time_s: Array,
    heel_ahead_m: Array,
    heel_height_m: Array,
    params: KinematicEventParams | None = None,
) -> Array:
    """Heel-strike times (s) where the heel's descent ends after each forward peak; a peak
    whose landing is not inside the recording is dropped (a partial stride)."""
    pr = params or KinematicEventParams()
    t = np.asarray(time_s, dtype=float)
    anchors = kinematic_heel_strikes(t, heel_ahead_m, pr)
    if pr.method == "heel_forward" or anchors.size == 0:
        return anchors
    vy = np.gradient(np.asarray(heel_height_m, dtype=float), t)
    out: list[float] = []
    for anchor in anchors:
        i = int(np.searchsorted(t, anchor))
        stop = min(int(np.searchsorted(t, anchor + pr.landing_search_s)), t.size)
        if stop - i < 2:
            continue
        j = i + int(np.argmin(vy[i:stop]))
        while j < stop and vy[j] < -pr.landing_speed_mps:
            j += 1
        if j >= stop or j == 0:
            continue
        v0, v1 = vy[j - 1], vy[j]
        frac = (-pr.landing_speed_mps - v0) / (v1 - v0) if v1 != v0 else 1.0
        out.append(float(t[j - 1] + np.clip(frac, 0.0, 1.0) * (t[j] - t[j - 1])))
    return np.asarray(out)


def _refine_peaks(t: Array, y: Array, peaks: NDArray[np.intp]) -> Array:
    """Sub-sample peak times by a parabola through the three samples around each peak."""
    if peaks.size == 0:
        return np.zeros(0)
    y0, y1, y2 = y[peaks - 1], y[peaks], y[peaks + 1]
    denom = y0 - 2.0 * y1 + y2
    safe = np.where(np.abs(denom) > 1e-12, denom, 1.0)
    shift = np.where(np.abs(denom) > 1e-12, 0.5 * (y0 - y2) / safe, 0.0)
    dt = np.diff(t)[np.clip(peaks, 0, t.size - 2)]
    return np.asarray(t[peaks] + np.clip(shift, -0.5, 0.5) * dt)


def match_events(
    reference_s: Array, candidate_s: Array, tolerance_s: float
) -> tuple[Array, NDArray[np.intp]]:
    """For each reference time the signed error (candidate - reference, s) of the nearest
    candidate within ``tolerance_s`` (NaN when none) and that candidate's index (-1)."""
    ref = np.asarray(reference_s, dtype=float)
    cand = np.asarray(candidate_s, dtype=float)
    errors = np.full(ref.size, np.nan)
    index = np.full(ref.size, -1, dtype=np.intp)
    if cand.size == 0:
        return errors, index
    for k, r in enumerate(ref):
        j = int(np.argmin(np.abs(cand - r)))
        if abs(cand[j] - r) <= tolerance_s:
            errors[k] = cand[j] - r
            index[k] = j
    return errors, index


def merge_strikes(
    plate_s: Array, kinematic_s: Array, tolerance_s: float, bias_s: float = 0.0
) -> Array:
    """Plate strikes plus the kinematic strikes (shifted by ``-bias_s``) that no plate strike
    is near: plates are trusted where they exist, kinematics fill the strides they miss."""
    plate = np.asarray(plate_s, dtype=float)
    kin = np.asarray(kinematic_s, dtype=float) - bias_s
    if plate.size:
        near = np.min(np.abs(kin[:, None] - plate[None, :]), axis=1) <= tolerance_s
        kin = kin[~near]
    return np.sort(np.concatenate([plate, kin]))


def phase_from_strikes(
    time_s: Array,
    strikes_s: Array,
    max_stride_s: float = 4.0,
    contralateral_s: Array | None = None,
) -> Phase:
    """Linear phase between consecutive strikes; each strike is put on its nearest sample.

    A stride is not valid when it lasts longer than ``max_stride_s`` or, given the other
    leg's strikes, contains two or more of them (a strike of this leg was missed)."""
    other = np.zeros(0) if contralateral_s is None else np.asarray(contralateral_s, float)
    t = np.asarray(time_s, dtype=float)
    n = t.size
    phase = np.full(n, np.nan)
    stride = np.full(n, -1, dtype=np.int64)
    hs = np.zeros(n, dtype=bool)
    inside = np.asarray(strikes_s, dtype=float)
    inside = inside[(inside >= t[0] - 0.5 * _dt(t)) & (inside <= t[-1] + 0.5 * _dt(t))]
    idx = np.unique(np.clip(np.searchsorted(t, inside - 0.5 * _dt(t)), 0, n - 1))
    hs[idx] = True
    k = 0
    for a, b in pairwise(idx):
        if b - a < 2 or t[b] - t[a] > max_stride_s:
            continue
        if np.count_nonzero((other > t[a]) & (other < t[b])) >= 2:
            continue
        phase[a:b] = 100.0 * (t[a:b] - t[a]) / (t[b] - t[a])
        stride[a:b] = k
        k += 1
    return Phase(phase, stride, stride >= 0, hs)


def _dt(t: Array) -> float:
    return float(np.median(np.diff(t))) if t.size > 1 else 1.0

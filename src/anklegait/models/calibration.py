"""Clinic calibration: a per-wearer speed map and ankle offset from a short walk at known speeds.

What a clinic has: the wearer walks (or runs) on a treadmill for a short while at two or
three known belt speeds. No motion capture, so no phase or ankle labels; only the speed of
each trial and the shank IMU.

- **Speed**: per trial, the mean of the (smoothed) speed estimate after ``settle_s`` is
  compared with the belt speed; a least-squares line ``v = gain * v_hat + offset`` maps the
  estimate (two or more distinct speeds; with one speed only the offset is fitted; the gain
  is clipped to ``gain_limits``).
- **Ankle offset** (``ankle="shank"``): in mid-stance with the foot flat the ankle angle
  follows the shank's inclination, ``alpha ~ K - theta_shank`` (the sagittal shank angle is
  negative when the shank leans forward). ``K`` is the population's mean of
  ``alpha + theta_shank`` over the mid-stance window (``midstance_pct``, by the estimated
  phase), fitted on training data (:func:`midstance_constant`); the wearer's offset is the
  mean of ``K - theta_shank - alpha_hat`` over their mid-stance samples. The signal is the
  IMU's own shank inclination, which a prosthesis wearer also has; ``ankle="none"`` leaves
  the ankle alone.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from anklegait._json import write_json
from anklegait.data.dataset import TRIAL_KEY
from anklegait.data.schema import DataFormatError
from anklegait.errors import ParameterError

SHANK = "shank_angle_sagittal_deg"


@dataclass(frozen=True)
class ClinicCalibration:
    """A wearer's correction: ``v = speed_gain * v_hat + speed_offset_mps``, ankle
    ``+ ankle_offset_deg``; ``speeds_mps`` are the belt speeds it was fitted on."""

    speed_gain: float = 1.0
    speed_offset_mps: float = 0.0
    ankle_offset_deg: float = 0.0
    speeds_mps: tuple[float, ...] = ()

    def apply(self, pred: pd.DataFrame) -> pd.DataFrame:
        """The corrected copy of a prediction frame."""
        out = pred.copy()
        if "speed_mps" in out:
            out["speed_mps"] = self.speed_gain * out["speed_mps"] + self.speed_offset_mps
        if "ankle_angle_deg" in out:
            out["ankle_angle_deg"] = out["ankle_angle_deg"] + self.ankle_offset_deg
        return out

    def to_dict(self) -> dict[str, Any]:
        """JSON form."""
        return {**asdict(self), "speeds_mps": list(self.speeds_mps)}

    @staticmethod
    def from_dict(d: dict[str, Any]) -> ClinicCalibration:
        """Inverse of :meth:`to_dict`."""
        return ClinicCalibration(
            float(d["speed_gain"]),
            float(d["speed_offset_mps"]),
            float(d["ankle_offset_deg"]),
            tuple(float(v) for v in d.get("speeds_mps", ())),
        )


def _midstance(phase_pct: pd.Series | np.ndarray, window: tuple[float, float]) -> np.ndarray:
    p = np.asarray(phase_pct, dtype=float)
    return (p >= window[0]) & (p < window[1])


def midstance_constant(
    frame: pd.DataFrame, window: tuple[float, float] = (10.0, 30.0)
) -> tuple[float, float]:
    """``(k0 deg, k1 deg per m/s)``: the population's ``ankle + shank angle`` over labelled
    mid-stance samples as a line in speed (running leans the shank further than walking)."""
    ok = frame["stride_valid"].to_numpy(dtype=bool) & _midstance(frame["phase_pct"], window)
    s = (frame["ankle_angle_deg"] + frame[SHANK]).to_numpy(dtype=float)
    v = frame["speed_mps"].to_numpy(dtype=float)
    ok &= np.isfinite(s) & np.isfinite(v)
    if ok.sum() < 2:
        raise DataFormatError("midstance_constant: no labelled mid-stance samples")
    if np.ptp(v[ok]) < 0.2:
        return float(np.mean(s[ok])), 0.0
    k1, k0 = np.polyfit(v[ok], s[ok], 1)
    return float(k0), float(k1)


def fit_clinic_calibration(
    frame: pd.DataFrame,
    pred: pd.DataFrame,
    k_deg: tuple[float, float] | None = None,
    settle_s: float = 0.5,
    midstance_pct: tuple[float, float] = (10.0, 30.0),
    gain_limits: tuple[float, float] = (0.5, 1.5),
) -> ClinicCalibration:
    """Fit a wearer's :class:`ClinicCalibration` from a calibration walk.

    ``frame``: the walk (IMU, ``time_s``, per-trial ``speed_mps`` = the belt speed; nothing
    else is read); ``pred``: the estimator's (smoothed) output on it, same rows; ``k_deg``:
    :func:`midstance_constant` of the training data (``None``: no ankle offset).
    """
    if "speed_mps" not in frame or frame["speed_mps"].isna().all():
        raise DataFormatError("calibration walk: column 'speed_mps' (the belt speed) is missing")
    keys = [frame[k] for k in TRIAL_KEY]
    t = frame["time_s"].astype(float)
    late = (t - t.groupby(keys, observed=True).transform("min")) >= settle_s
    est = pred["speed_mps"].where(late)
    per = pd.DataFrame({"v": frame["speed_mps"].astype(float), "vh": est})
    per = per.groupby(keys, observed=True).mean().dropna()
    if per.empty:
        raise DataFormatError(f"calibration walk: no trial longer than settle_s={settle_s} s")
    gain, offset = _speed_line(per["vh"].to_numpy(), per["v"].to_numpy(), gain_limits)
    ankle = 0.0
    if k_deg is not None:
        ms = _midstance(pred["phase_pct"], midstance_pct) & late.to_numpy()
        k = k_deg[0] + k_deg[1] * frame["speed_mps"].astype(float)
        diff = (k - frame[SHANK] - pred["ankle_angle_deg"]).to_numpy(dtype=float)[ms]
        diff = diff[np.isfinite(diff)]
        ankle = float(np.mean(diff)) if len(diff) else 0.0
    speeds = tuple(sorted({round(float(v), 3) for v in per["v"]}))
    return ClinicCalibration(gain, offset, ankle, speeds)


def _speed_line(vh: np.ndarray, v: np.ndarray, limits: tuple[float, float]) -> tuple[float, float]:
    """Least-squares ``v = g vh + b`` with ``g`` clipped; offset only for one speed."""
    if np.ptp(v) < 0.2 or len(v) < 2:
        return 1.0, float(np.mean(v - vh))
    g = float(np.polyfit(vh, v, 1)[0])
    g = float(np.clip(g, *limits))
    return g, float(np.mean(v - g * vh))


def save_calibration(cal: ClinicCalibration, path: str | Path) -> Path:
    """Write the calibration JSON (``format: anklegait-calibration``): strict JSON, to a
    temporary name renamed when complete (:func:`anklegait._json.write_json`)."""
    return write_json(Path(path), {"format": "anklegait-calibration", **cal.to_dict()})


def load_calibration(path: str | Path) -> ClinicCalibration:
    """Read :func:`save_calibration`'s JSON; a bad file raises ``DataFormatError`` naming it."""
    path = Path(path)
    try:
        doc = json.loads(path.read_text())
        if doc.get("format") != "anklegait-calibration":
            raise ParameterError("not an anklegait-calibration file")
        return ClinicCalibration.from_dict(doc)
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise DataFormatError(f"{path}: cannot read the calibration ({exc})") from exc

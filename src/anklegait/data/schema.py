"""The public column contract of a gait dataset (see ``docs/data-format.md``).

One row is one sample of one trial. The names below are read by other tools: keep them.
Extra columns (joint angles, GRF, ...) may be added freely.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from anklegait.errors import AnkleGaitError

#: Metadata columns, constant within a trial.
META_COLUMNS: tuple[str, ...] = ("subject", "trial", "task", "side")

#: The six shank IMU signals: angles (deg) and angular rates (deg/s) in the
#: sagittal, coronal and transverse planes; the network's inputs.
IMU_COLUMNS: tuple[str, ...] = (
    "shank_angle_sagittal_deg",
    "shank_angle_coronal_deg",
    "shank_angle_transverse_deg",
    "shank_rate_sagittal_dps",
    "shank_rate_coronal_dps",
    "shank_rate_transverse_dps",
)

#: Labels: gait phase (0-100 %, 0 at ipsilateral heel strike), speed (m/s),
#: ankle angle (deg, dorsiflexion positive) and ankle angular velocity (deg/s).
LABEL_COLUMNS: tuple[str, ...] = ("phase_pct", "speed_mps", "ankle_angle_deg", "ankle_velocity_dps")

#: The plausible range of each estimated label: what the device clamps an estimate to and what
#: ``evaluate`` scores (``runtime.health.MotionLimits`` takes its defaults from here). Speed
#: 0-5.5 m/s (the seed's data reach 5 m/s); ankle ±50° (the prosthesis's motion range, seed
#: Table 1; the recordings span -36 to +32°); ankle velocity ±1500 deg/s, the wearer's, not
#: the actuator's: the recordings reach 1,097 deg/s at 5 m/s (HamnerDelp2013), and the
#: actuator's ±323.7 deg/s (Table 1) is applied where the motor is commanded (the middle
#: level's rate limit, the loop's command limiter), not to the estimate.
ESTIMATE_RANGES: dict[str, tuple[float, float]] = {
    "speed_mps": (0.0, 5.5),
    "ankle_angle_deg": (-50.0, 50.0),
    "ankle_velocity_dps": (-1500.0, 1500.0),
}

#: All required columns, in their canonical order.
REQUIRED_COLUMNS: tuple[str, ...] = (
    *META_COLUMNS,
    "time_s",
    *IMU_COLUMNS,
    *LABEL_COLUMNS,
    "stride_valid",
)

#: Optional columns with a fixed meaning when present.
OPTIONAL_COLUMNS: dict[str, str] = {
    "source": "where the trial comes from (dataset name, 'synthetic', ...)",
    "sample_rate_hz": "sampling rate of the trial (Hz)",
    "stride_index": "stride counter within the trial (-1 outside complete strides)",
    "heel_strike": "true at the sample of an ipsilateral heel strike",
    "pelvis_tilt_deg": "pelvis tilt relative to the direction of travel (deg)",
    "pelvis_list_deg": "pelvis list (deg)",
    "pelvis_rotation_deg": "pelvis rotation relative to the direction of travel (deg)",
    "hip_flexion_deg": "hip flexion of the same side (deg, flexion positive)",
    "hip_adduction_deg": "hip adduction (deg, adduction positive)",
    "hip_rotation_deg": "hip internal rotation (deg)",
    "knee_angle_deg": "knee flexion (deg, flexion positive, whatever the model's sign)",
}

TASKS: tuple[str, ...] = ("walk", "run")
SIDES: tuple[str, ...] = ("right", "left")


class DataFormatError(AnkleGaitError, ValueError):
    """A dataset or data file does not follow the documented format."""


def validate_frame(frame: pd.DataFrame, where: str = "data") -> None:
    """Check columns, dtypes and value ranges; raise :class:`DataFormatError` naming ``where``.

    NaN is allowed only in label columns outside valid strides (``stride_valid`` false).
    """
    missing = [c for c in REQUIRED_COLUMNS if c not in frame.columns]
    if missing:
        raise DataFormatError(f"{where}: missing column(s) {', '.join(missing)}")
    numeric = ["time_s", *IMU_COLUMNS, *LABEL_COLUMNS]
    numeric += [c for c in OPTIONAL_COLUMNS if c != "source" and c in frame.columns]
    for col in numeric:
        if not pd.api.types.is_numeric_dtype(frame[col]):
            raise DataFormatError(
                f"{where}: column '{col}' must be numeric, got {frame[col].dtype}"
            )
    for col in ["time_s", *IMU_COLUMNS]:
        values = frame[col].to_numpy(dtype=float)
        bad = ~np.isfinite(values)
        if bad.any():
            first = int(np.flatnonzero(bad)[0])
            raise DataFormatError(
                f"{where}: column '{col}' has {int(bad.sum())} NaN/infinite value(s), "
                f"first at row {first}"
            )
    valid = frame["stride_valid"].to_numpy(dtype=bool)
    for col in LABEL_COLUMNS:
        values = frame[col].to_numpy(dtype=float)[valid]
        bad = ~np.isfinite(values)
        if bad.any():
            raise DataFormatError(
                f"{where}: column '{col}' has {int(bad.sum())} NaN/infinite value(s) "
                "inside valid strides"
            )
    phase = frame["phase_pct"].to_numpy(dtype=float)[valid]
    if phase.size and (phase.min() < 0.0 or phase.max() > 100.0):
        raise DataFormatError(f"{where}: 'phase_pct' outside 0-100 %")
    bad_task = set(frame["task"].unique()) - set(TASKS)
    if bad_task:
        raise DataFormatError(f"{where}: unknown task(s) {sorted(bad_task)}; expected {TASKS}")
    bad_side = set(frame["side"].unique()) - set(SIDES)
    if bad_side:
        raise DataFormatError(f"{where}: unknown side(s) {sorted(bad_side)}; expected {SIDES}")

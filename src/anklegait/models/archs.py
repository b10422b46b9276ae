"""Architecture names, input sets and targets, kept free of torch so that the command line
and the runtime (:mod:`anklegait.runtime`) start without importing it."""

from anklegait.data.schema import IMU_COLUMNS

ARCHS: tuple[str, ...] = ("paper", "ours")
DEFAULT_ARCH = "ours"

#: Named IMU input sets: all six signals (the paper) or the sagittal angle and rate only.
SIGNAL_SETS: dict[str, tuple[str, ...]] = {
    "all": IMU_COLUMNS,
    "sagittal": ("shank_angle_sagittal_deg", "shank_rate_sagittal_dps"),
}

#: Training targets of each architecture, the first stage's (middle) outputs first.
TARGETS: dict[str, tuple[str, ...]] = {
    "paper": ("phase_pct", "speed_mps", "ankle_angle_deg", "ankle_velocity_dps"),
    "ours": (
        "phase_cos",
        "phase_sin",
        "speed_mps",
        "phase_rate_pct_s",
        "ankle_angle_deg",
        "ankle_velocity_dps",
        "ankle_dangle_dphase_deg_pct",
    ),
}
#: How many of :data:`TARGETS` the first stage predicts (gait phase and speed).
N_MID: dict[str, int] = {"paper": 2, "ours": 4}

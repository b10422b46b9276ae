"""The floor of the two-stage design: ankle angle and velocity from the TRUE phase and speed.

:meth:`OracleEstimator.fit` averages the training samples' ankle angle and velocity in
``n_phase_bins`` phase bins at each speed level (speeds rounded to ``speed_step_mps``);
:meth:`predict` reads those mean curves at each sample's labelled phase (periodic linear
interpolation between bin centres) and interpolates linearly between the two neighbouring
speed levels (clamped outside the trained range). A perfect stage 1 followed by the best
population stage 2 that sees only ``(p, v)`` cannot do better than this on unseen people.
"""

from __future__ import annotations

from typing import Self

import numpy as np
import pandas as pd

from anklegait.data.dataset import Dataset
from anklegait.errors import ParameterError
from anklegait.models.base import BaseEstimator
from anklegait.models.baselines._common import FloatArray, circular_mean_pct, labelled
from anklegait.models.curves import phase_bin_means, read_curves

TARGETS: tuple[str, ...] = ("ankle_angle_deg", "ankle_velocity_dps")

__all__ = ["TARGETS", "OracleEstimator", "phase_bin_means"]


class OracleEstimator(BaseEstimator):
    """Per-speed population mean curves of the ankle, read at the true phase and speed.

    n_phase_bins: phase bins of the mean curves (>= 2).
    speed_step_mps: speed levels (m/s) the training speeds are rounded to (> 0).
    """

    outputs_: tuple[str, ...] = TARGETS

    def __init__(self, *, n_phase_bins: int = 50, speed_step_mps: float = 0.1) -> None:
        self.n_phase_bins = n_phase_bins
        self.speed_step_mps = speed_step_mps

    def fit(self, dataset: Dataset) -> Self:
        """Mean curves per speed level: ``curves_[target]`` has shape (levels, bins)."""
        if self.n_phase_bins < 2 or self.speed_step_mps <= 0:
            raise ParameterError("need n_phase_bins >= 2 and speed_step_mps > 0")
        phase, speed = labelled(dataset, "phase_pct"), labelled(dataset, "speed_mps")
        values = {t: labelled(dataset, t) for t in TARGETS}
        ok = np.isfinite(phase) & np.isfinite(speed)
        for t in TARGETS:
            ok &= np.isfinite(values[t])
        if not ok.any():
            raise ParameterError("OracleEstimator: no valid labelled samples to fit on")
        level = np.round(speed[ok] / self.speed_step_mps) * self.speed_step_mps
        self.speed_levels_mps_ = np.unique(level)
        self.curves_: dict[str, FloatArray] = {}
        for t in TARGETS:
            rows = []
            for v in self.speed_levels_mps_:
                sel = level == v
                centres, means = phase_bin_means(
                    phase[ok][sel], values[t][ok][sel], self.n_phase_bins
                )
                rows.append(means)
            self.curves_[t] = np.vstack(rows)
        self.phase_centres_pct_ = centres
        self.mean_phase_pct_ = circular_mean_pct(phase[ok])
        return self

    def _read(self, curves: FloatArray, phase: FloatArray, speed: FloatArray) -> FloatArray:
        return read_curves(self.phase_centres_pct_, self.speed_levels_mps_, curves, phase, speed)

    def read(self, phase_pct: FloatArray, speed_mps: FloatArray) -> pd.DataFrame:
        """The mean curves read at any phase (%) and speed (m/s), e.g. a stage 1's
        *estimates*: the normative stage 2 (ankle angle deg, velocity deg/s; NaN where the
        phase or speed is not finite)."""
        phase = np.asarray(phase_pct, dtype=float)
        speed = np.asarray(speed_mps, dtype=float)
        ok = np.isfinite(phase) & np.isfinite(speed)
        out = {}
        for t in TARGETS:
            col = np.full(phase.size, np.nan)
            col[ok] = self._read(self.curves_[t], np.mod(phase[ok], 100.0), speed[ok])
            out[t] = col
        return pd.DataFrame(out)

    def predict(self, dataset: Dataset) -> pd.DataFrame:
        """Ankle angle (deg) and velocity (deg/s) at each row's labelled phase and speed;
        NaN where those labels are missing (outside valid strides)."""
        phase, speed = labelled(dataset, "phase_pct"), labelled(dataset, "speed_mps")
        ok = np.isfinite(phase) & np.isfinite(speed)
        out = {}
        for t in TARGETS:
            col = np.full(len(dataset.frame), np.nan)
            col[ok] = self._read(self.curves_[t], phase[ok], speed[ok])
            out[t] = col
        return pd.DataFrame(out)

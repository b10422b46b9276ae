"""Adaptive frequency oscillator (Ronsse 2011 / Righetti 2006 style) locked to the shank angle.

A bank of ``n_harmonics`` phase oscillators reconstructs the shank sagittal angle as
``a0 + sum_i a_i sin(phi_i)``; the reconstruction error drives the phases, the common
frequency and the amplitudes (Euler steps, sample by sample, so it is causal). The phase of
the fundamental, shifted (or bent) by a map learned in :meth:`fit`, is the gait phase.
All trials are integrated at once (a vector per time step), so the cost is one short Python
loop over the longest trial.
"""

from __future__ import annotations

from typing import Literal, Self

import numpy as np
import pandas as pd

from anklegait.data.dataset import Dataset
from anklegait.errors import ParameterError
from anklegait.models.base import BaseEstimator
from anklegait.models.baselines._common import (
    ANGLE,
    FloatArray,
    PhaseMap,
    labelled,
    learn_phase_map,
    require_columns,
    trial_rows,
)

TWO_PI = 2.0 * np.pi


def run_oscillator(
    signals: list[FloatArray],
    dts_s: FloatArray,
    omega0_rps: float,
    amplitude0: float,
    n_harmonics: int,
    nu_phase: float,
    nu_freq: float,
    eta: float,
) -> tuple[list[FloatArray], list[FloatArray]]:
    """Integrate one oscillator per signal from frequency ``omega0_rps`` and fundamental
    amplitude ``amplitude0`` (harmonic i starts at ``amplitude0 / i``); return the
    fundamental's phase (rad, in ``[0, 2 pi)``) and the frequency (rad/s) after every sample."""
    n, length = len(signals), max(s.size for s in signals)
    x = np.full((n, length), np.nan)
    for i, s in enumerate(signals):
        x[i, : s.size] = s
    harm = np.arange(1, n_harmonics + 1, dtype=float)
    phi = np.zeros((n, n_harmonics))
    omega = np.full(n, omega0_rps)
    a0 = x[:, 0].copy()
    amp = np.tile(amplitude0 / harm, (n, 1))
    out_phi, out_omega = np.full((n, length), np.nan), np.full((n, length), np.nan)
    for k in range(length):
        live = np.isfinite(x[:, k])
        dt = np.where(live, dts_s, 0.0)
        xk = np.where(live, x[:, k], a0)
        err = xk - a0 - np.sum(amp * np.sin(phi), axis=1)
        scaled = err / (np.sum(np.abs(amp), axis=1) + 1e-6)
        cos_phi = np.cos(phi)
        phi = phi + dt[:, None] * (harm * omega[:, None] + nu_phase * scaled[:, None] * cos_phi)
        omega = omega + dt * nu_freq * scaled * cos_phi[:, 0]
        omega = np.maximum(omega, 0.1 * omega0_rps)
        amp = amp + dt[:, None] * eta * err[:, None] * np.sin(phi)
        a0 = a0 + dt * eta * err
        phi = np.mod(phi, TWO_PI)
        out_phi[:, k], out_omega[:, k] = phi[:, 0], omega
    return (
        [out_phi[i, : s.size] for i, s in enumerate(signals)],
        [out_omega[i, : s.size] for i, s in enumerate(signals)],
    )


class AdaptiveOscillatorEstimator(BaseEstimator):
    """Gait phase from an adaptive oscillator locked to the shank sagittal angle.

    n_harmonics: oscillators in the bank (the fundamental and its harmonics).
    nu_phase, nu_freq: coupling gains of the reconstruction error into the phases and the
        frequency (1/s).
    eta: learning rate of the amplitudes and the offset (1/s).
    startup_s: lock-in time (s) at the start of each trial without an estimate.
    calibrate: ``"shift"`` (one constant offset) or ``"map"`` (an offset per raw-phase bin)
        from the oscillator phase to the labelled phase.
    n_bins: raw-phase bins of the ``"map"`` calibration.
    """

    outputs_: tuple[str, ...] = ("phase_pct",)

    def __init__(
        self,
        *,
        n_harmonics: int = 3,
        nu_phase: float = 8.0,
        nu_freq: float = 8.0,
        eta: float = 1.0,
        startup_s: float = 3.0,
        calibrate: Literal["shift", "map"] = "shift",
        n_bins: int = 20,
    ) -> None:
        self.n_harmonics = n_harmonics
        self.nu_phase = nu_phase
        self.nu_freq = nu_freq
        self.eta = eta
        self.startup_s = startup_s
        self.calibrate = calibrate
        self.n_bins = n_bins

    def _run(self, dataset: Dataset, omega0: float) -> tuple[FloatArray, FloatArray]:
        """Raw oscillator phase (%) and frequency (Hz) per row; NaN during start-up."""
        require_columns(dataset, ("time_s", ANGLE), type(self).__name__)
        frame = dataset.frame
        time, angle = frame["time_s"].to_numpy(dtype=float), frame[ANGLE].to_numpy(dtype=float)
        groups = trial_rows(frame)
        dts = np.array([np.median(np.diff(time[r])) if r.size > 1 else 0.01 for r in groups])
        phis, omegas = run_oscillator(
            [angle[r] for r in groups],
            dts,
            omega0,
            self.amplitude0_,
            self.n_harmonics,
            self.nu_phase,
            self.nu_freq,
            self.eta,
        )
        raw, freq = np.full(len(frame), np.nan), np.full(len(frame), np.nan)
        for rows, phi, om in zip(groups, phis, omegas, strict=True):
            started = time[rows] - time[rows[0]] >= self.startup_s
            raw[rows] = np.where(started, phi * 100.0 / TWO_PI, np.nan)
            freq[rows] = np.where(started, om / TWO_PI, np.nan)
        return raw, freq

    def fit(self, dataset: Dataset) -> Self:
        """Start frequency from the labelled strides; learn the phase map after lock-in."""
        if self.calibrate not in ("shift", "map"):
            raise ParameterError(f"calibrate must be 'shift' or 'map', got {self.calibrate!r}")
        require_columns(dataset, ("time_s", ANGLE, "phase_pct"), type(self).__name__)
        self.omega0_rps_ = TWO_PI / _median_stride_s(dataset)
        angle = dataset.frame[ANGLE].to_numpy(dtype=float)
        self.amplitude0_ = float(np.sqrt(2.0) * np.std(angle)) if angle.size else 1.0
        raw, _ = self._run(dataset, self.omega0_rps_)
        n_bins = 1 if self.calibrate == "shift" else self.n_bins
        self.phase_map_: PhaseMap = learn_phase_map(raw, labelled(dataset, "phase_pct"), n_bins)
        return self

    def predict(self, dataset: Dataset) -> pd.DataFrame:
        """Causal phase estimates (%), NaN during each trial's first ``startup_s``."""
        raw, _ = self._run(dataset, self.omega0_rps_)
        return pd.DataFrame({"phase_pct": self.phase_map_(raw)})

    def stride_frequency_hz(self, dataset: Dataset) -> FloatArray:
        """The oscillator's causal stride-frequency estimate (Hz) per row."""
        return self._run(dataset, self.omega0_rps_)[1]


def _median_stride_s(dataset: Dataset) -> float:
    """Median duration of the labelled strides (a phase wrap ends a stride); 1 s if none."""
    phase = labelled(dataset, "phase_pct")
    time = dataset.frame["time_s"].to_numpy(dtype=float)
    durations = []
    for rows in trial_rows(dataset.frame):
        p, t = phase[rows], time[rows]
        wraps = np.flatnonzero(np.diff(p) < -50.0) + 1
        durations.extend(np.diff(t[wraps]).tolist())
    return float(np.median(durations)) if durations else 1.0

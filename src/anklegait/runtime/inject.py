"""Seeded sensor faults for replaying recordings: noise, spikes, dropouts, NaN samples.

Per trial, with ``sd`` = each IMU signal's standard deviation over the trial:

- ``noise``: white Gaussian noise of ``noise_frac`` × sd added to every signal (default 0.1);
- ``spikes``: with probability ``spike_rate`` per sample (default 0.01, about one a second at
  100 Hz) one IMU packet is corrupt: either the three angles or the three rates (as the
  CMP10A sends them, ``hardware.md``) get ``± spike_size`` × sd (default 8, random signs);
- ``drops``: with probability ``drop_rate`` per sample (default 0.005) a dropout starts and
  ``1..drop_max`` samples (uniform, default 10 = 100 ms at 100 Hz) never arrive;
- ``nans``: with probability ``nan_rate`` per sample (default 0.002) all six values are NaN.

Every draw comes from ``numpy.random.default_rng([seed, trial number])``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from anklegait.errors import AnkleGaitError

KINDS: tuple[str, ...] = ("noise", "spikes", "drops", "nans")


class InjectionError(AnkleGaitError):
    """Bad injection parameters (the message names the parameter)."""


@dataclass(frozen=True)
class Injection:
    """Which faults to inject and how strong (see the module docstring)."""

    kinds: tuple[str, ...] = ()
    noise_frac: float = 0.1
    spike_rate: float = 0.01
    spike_size: float = 8.0
    drop_rate: float = 0.005
    drop_max: int = 10
    nan_rate: float = 0.002

    def __post_init__(self) -> None:
        unknown = [k for k in self.kinds if k not in KINDS]
        if unknown:
            raise InjectionError(f"--inject: unknown kind(s) {unknown}; choose from {KINDS}")
        for name in ("spike_rate", "drop_rate", "nan_rate"):
            if not 0.0 <= getattr(self, name) < 1.0:
                raise InjectionError(f"{name}: need [0, 1), got {getattr(self, name)}")
        if self.noise_frac < 0 or self.spike_size < 0 or self.drop_max < 1:
            raise InjectionError("noise_frac and spike_size must be >= 0, drop_max >= 1")

    @staticmethod
    def parse(text: str | None) -> Injection:
        """From a comma-separated list such as ``"noise,spikes,drops"`` (empty: none)."""
        kinds = tuple(k.strip() for k in (text or "").split(",") if k.strip())
        return Injection(kinds=kinds)

    def apply(
        self, imu: NDArray[np.floating], seed: int, trial: int
    ) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
        """Faulty copy of one trial's ``(n, 6)`` IMU samples and the mask of samples that
        arrive (false inside dropouts)."""
        rng = np.random.default_rng([seed, trial])
        x = np.array(imu, dtype=float)
        n = len(x)
        sd = np.nanstd(x, axis=0) if n else np.zeros(x.shape[1])
        arrive = np.ones(n, dtype=bool)
        if "noise" in self.kinds:
            x += rng.normal(0.0, 1.0, x.shape) * (self.noise_frac * sd)
        if "spikes" in self.kinds:
            at = np.flatnonzero(rng.random(n) < self.spike_rate)
            packet = rng.integers(0, 2, len(at))  # 0: angles (cols 0-2), 1: rates (3-5)
            signs = rng.choice([-1.0, 1.0], (len(at), 3))
            for i, p, s in zip(at, packet, signs, strict=True):
                cols = slice(3 * p, 3 * p + 3)
                x[i, cols] += s * self.spike_size * sd[cols]
        if "drops" in self.kinds:
            for i in np.flatnonzero(rng.random(n) < self.drop_rate):
                arrive[i : i + int(rng.integers(1, self.drop_max + 1))] = False
        if "nans" in self.kinds:
            x[rng.random(n) < self.nan_rate] = np.nan
        return x, arrive

"""Learned (repetitive) inertial feed-forward: the reference's acceleration from past strides.

Gait is nearly periodic and the controller knows its phase, so the acceleration of the
reference it is given can be predicted from the strides already seen: a per-phase-bin
exponential average of the reference angle (rad, the frames after the middle level), its
second derivative along the phase (rad/%², by a circular second difference of a circularly
smoothed profile) times the squared phase rate (%/s) is the acceleration (rad/s²) the
inertial term uses, in place of the load model's template (``inertial="template"``).

Causal: the profile at frame ``k`` holds frames ``0..k`` only (each frame is deposited at its
own phase before the frame's acceleration is read). Until ``warmup_strides`` strides of phase
have passed (and every bin has been visited) the template's acceleration is used.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from anklegait._jit import njit
from anklegait.errors import AnkleGaitError

Array = NDArray[np.float64]

#: The inertial feed-forward's sources (the controllers' ``inertial`` parameter).
INERTIAL_CHOICES = ("template", "learned")
#: Largest phase advance (%) between consecutive valid frames that is learned from (a
#: larger jump, or a step backwards, of the estimated phase deposits nothing).
MAX_STEP_PCT = 5.0


class LearnedInertiaError(AnkleGaitError):
    """A learned-feed-forward parameter out of range."""


@dataclass(frozen=True)
class LearnedInertia:
    """The learned profile: ``bins`` phase bins over the stride, an exponential memory of
    ``memory_strides`` strides (each stride deposits, at every bin centre it passes, the
    reference interpolated linearly between the two frames either side), circular
    Gaussian smoothing of ``smoothing_bins`` bins sd before the second difference (0 =
    none), the template until ``warmup_strides`` strides of phase have passed.

    The defaults (no smoothing, 1.5 strides) were chosen on seeds 6-10 (never the scored
    1-5) by the most runs meeting issue 21's three bounds over SEA impedance and cascade,
    rigid impedance and pid-ff, gains fitted on the replay and on the network, at 0.8, 1.2,
    1.5 m/s, among smoothing 0, 0.5, 1, 2, 4 bins and memory 1.5, 3, 6 strides."""

    bins: int = 100
    memory_strides: float = 1.5
    smoothing_bins: float = 0.0
    warmup_strides: float = 2.0

    def __post_init__(self) -> None:
        if not 8 <= self.bins <= 1000:
            raise LearnedInertiaError(f"bins: must be 8-1000, got {self.bins}")
        if not 0.1 <= self.memory_strides <= 100.0:
            raise LearnedInertiaError(f"memory: must be 0.1-100 strides, got {self.memory_strides}")
        if not 0.0 <= self.smoothing_bins <= self.bins / 6:
            raise LearnedInertiaError(
                f"smoothing: must be 0-{self.bins / 6:g} bins, got {self.smoothing_bins}"
            )
        if not 0.0 <= self.warmup_strides <= 100.0:
            raise LearnedInertiaError(f"warm-up: must be 0-100 strides, got {self.warmup_strides}")

    def kernel(self) -> Array:
        """Circular kernel (rad/%² per rad of profile) of the smoothed second derivative:
        a normalised Gaussian of ``smoothing_bins`` sd (±3 sd) convolved with
        ``[1, −2, 1] / h²``, ``h`` = the bin width (%). Odd length, centred."""
        h = 100.0 / self.bins
        half = math.ceil(3.0 * self.smoothing_bins)
        x = np.arange(-half, half + 1, dtype=np.float64)
        g = np.exp(-0.5 * (x / self.smoothing_bins) ** 2) if self.smoothing_bins > 0 else x == 0
        g = np.asarray(g, dtype=np.float64) / np.sum(g)
        return np.asarray(np.convolve(g, [1.0, -2.0, 1.0]) / (h * h), dtype=np.float64)


@njit
def _second_derivative(profile: Array, kernel: Array, phase: float, h: float) -> float:
    """The kernel's value (rad/%²) at ``phase`` (%): linear between the two bin centres."""
    bins = profile.size
    m = (kernel.size - 1) // 2
    u = phase / h - 0.5
    i0 = math.floor(u)
    f = u - i0
    out = 0.0
    for side in range(2):
        w = f if side else 1.0 - f
        g = 0.0
        for j in range(kernel.size):
            g += kernel[j] * profile[(i0 + side + j - m) % bins]
        out += w * g
    return out


@njit
def _deposit(
    num: Array, den: Array, a0: float, p0: float, a1: float, p1: float, decay: float
) -> int:
    """Deposit the reference, linear from ``a0`` at phase ``p0`` to ``a1`` at ``p1`` (%,
    ``p1`` > ``p0``, unwrapped), at every bin centre in ``(p0, p1]``; return how many bins
    were visited for the first time."""
    bins = num.size
    h = 100.0 / bins
    first = 0
    c = (math.floor(p0 / h - 0.5) + 1.0 + 0.5) * h  # the first centre above p0
    while c <= p1:
        i = math.floor(c / h) % bins
        a = a0 + (a1 - a0) * (c - p0) / (p1 - p0)
        if den[i] == 0.0:
            first += 1
        num[i] = decay * num[i] + (1.0 - decay) * a
        den[i] = decay * den[i] + (1.0 - decay)
        c += h
    return first


@njit
def _learn(
    angle_rad: Array, phase_pct: Array, rate_pct_s: Array, ok: Array, frame_s: float,
    kernel: Array, bins: int, memory: float, warmup_pct: float, max_step_pct: float,
) -> tuple[Array, Array, Array]:  # fmt: skip
    """Per frame: the learned acceleration (rad/s²) at the frame's phase and one frame ahead
    (the profile after depositing the frame), and whether the profile was ready (else 0)."""
    n = angle_rad.size
    h = 100.0 / bins
    num = np.zeros(bins)
    den = np.zeros(bins)
    acc0, acc1, ready = np.zeros(n), np.zeros(n), np.zeros(n)
    decay = math.exp(-1.0 / memory)
    travelled = 0.0
    unseen = bins
    last = -1
    for k in range(n):
        if not ok[k]:
            last = -1
            continue
        ph = phase_pct[k] % 100.0
        if last >= 0:
            p0 = phase_pct[last] % 100.0
            step = (ph - p0) % 100.0
            if 0.0 < step <= max_step_pct:
                unseen -= _deposit(num, den, angle_rad[last], p0, angle_rad[k], p0 + step, decay)
                travelled += step
        last = k
        if travelled < warmup_pct or unseen > 0:
            continue
        profile = num / den
        r2 = rate_pct_s[k] * rate_pct_s[k]
        ahead = (ph + rate_pct_s[k] * frame_s) % 100.0
        acc0[k] = _second_derivative(profile, kernel, ph, h) * r2
        acc1[k] = _second_derivative(profile, kernel, ahead, h) * r2
        ready[k] = 1.0
    return acc0, acc1, ready


def learned_acceleration(
    angle_rad: Array, phase_pct: Array, rate_pct_s: Array, ok: NDArray[np.bool_],
    frame_rate_hz: float, spec: LearnedInertia,
) -> tuple[Array, Array, NDArray[np.bool_]]:  # fmt: skip
    """The learned inertial acceleration per frame (rad/s²): at each frame's phase (%), one
    frame ahead (phase + rate · frame period), and the mask of frames where the profile is
    ready (elsewhere 0: the caller's template applies). ``angle_rad``: the reference frames;
    ``rate_pct_s``: the phase rate; ``ok``: frames whose estimate is valid."""
    a0, a1, ready = _learn(
        np.ascontiguousarray(angle_rad, dtype=np.float64),
        np.ascontiguousarray(np.nan_to_num(phase_pct), dtype=np.float64),
        np.ascontiguousarray(np.nan_to_num(rate_pct_s), dtype=np.float64),
        np.ascontiguousarray(ok, dtype=np.bool_), 1.0 / frame_rate_hz, spec.kernel(),
        spec.bins, spec.memory_strides, spec.warmup_strides * 100.0, MAX_STEP_PCT,
    )  # fmt: skip
    return a0, a1, ready > 0.5

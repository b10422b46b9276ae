"""Seeded optimisation of a controller's gains over training strides.

The objective is stated and sees only training trials: the synthetic cohort at
:data:`TRAINING_SPEEDS_MPS`, seeds :data:`TRAINING_SEEDS` (reserved: a field test refuses
them), :data:`TRAINING_CYCLES` strides each after the warm-up. By default (``model=None``)
the estimates are the label replay's (20 ms late, 1° of smooth noise) and the objective is
the mean over the trials of the ankle angle's RMS error against the biological angle (deg)
+ 0.05 × the percentage of periods at the current limit. With ``model`` (a trained model,
as :func:`~anklegait.control.estimator.load_streaming_estimator` takes it) the estimates are
that network's causal output over each training trial's IMU stream (its stated latency),
and the RMS error is taken against the reference the controller is given: the network's
angle through the middle level (:func:`~anklegait.control.trial.own_reference_deg`, what a
field test's ``vs_reference`` scores); same strides, same saturation term.
Minimised by Nelder–Mead on the logarithm of the gains from the criterion's start, at most
``max_evaluations`` loop runs; deterministic from the seeds.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import minimize

from anklegait.control.controllers.base import Controller
from anklegait.sim.components import Prosthesis

if TYPE_CHECKING:  # the trial runs controllers: imported where used, not at load
    from anklegait.control.trial import Trial

Array = NDArray[np.float64]

TRAINING_SPEEDS_MPS = (0.8, 1.2, 1.5)
TRAINING_SEEDS = (2_000_000_001, 2_000_000_002, 2_000_000_003)
TRAINING_CYCLES = 5
SATURATION_WEIGHT = 0.05


@dataclass(frozen=True)
class Optimisation:
    """What the optimisation did: start and end objective (deg), loop runs, best gains."""

    start_objective: float
    objective: float
    evaluations: int
    gains: tuple[float, ...]


@dataclass(frozen=True)
class TrainingRun:
    """One training trial as the objective sees it: the 100 Hz estimates (n, 4) and their
    stated latency (s); ``network``: whether they are a network's (scored against its own
    reference) rather than the label replay's (scored against the biological angle)."""

    trial: Trial
    estimates: Array
    latency_s: float
    network: bool


@functools.lru_cache(maxsize=8)
def training_runs(body_mass_kg: float, model: str | None = None) -> tuple[TrainingRun, ...]:
    """The training trials and their estimates: the label replay's, or ``model``'s causal
    output over each trial's IMU stream (cached: deterministic in the arguments)."""
    from anklegait.control.estimator import load_streaming_estimator
    from anklegait.control.trial import (
        estimates_of,
        estimator_latency_s,
        make_trial,
        replay_estimator,
    )
    from anklegait.sim.ankle_load import load_ankle_load

    load = load_ankle_load()
    out = []
    for v, seed in zip(TRAINING_SPEEDS_MPS, TRAINING_SEEDS, strict=True):
        trial = make_trial(v, TRAINING_CYCLES, seed, body_mass_kg, load)
        est = replay_estimator(trial) if model is None else load_streaming_estimator(model)
        lat = estimator_latency_s(est)
        out.append(TrainingRun(trial, estimates_of(est, trial), lat, model is not None))
    return tuple(out)


def _target_deg(run: TrainingRun, p: Prosthesis) -> Array:
    """What the angle is scored against (deg per driver period)."""
    from anklegait.control.trial import own_reference_deg

    if not run.network:
        return run.trial.bio_angle_deg
    return own_reference_deg(p, run.estimates, run.trial.load_nm.size, run.trial.per)


def training_objective(
    ctrl: Controller, p: Prosthesis, body_mass_kg: float, model: str | None = None
) -> float:
    """The stated objective for a fitted controller (deg; inf if the loop blows up);
    ``model``: fit on that network's estimates (see the module docstring)."""
    from anklegait.control.trial import WARMUP_CYCLES, walk
    from anklegait.sim.ankle_load import load_ankle_load

    load = load_ankle_load()
    total = 0.0
    runs = training_runs(body_mass_kg, model)
    for run in runs:
        trial = run.trial
        w = walk(p, ctrl, trial, load, body_mass_kg, run.estimates, run.latency_s)
        a = round(WARMUP_CYCLES * trial.stride_s * 1000.0)
        err = np.rad2deg(w.trace.measured_ankle_rad[a:]) - _target_deg(run, p)[a:]
        rms = float(np.sqrt(np.mean(err**2)))
        sat = float(np.mean(np.abs(w.trace.current_a[a:]) >= 0.999 * p.peak_current_a)) * 100.0
        if not math.isfinite(rms):
            return math.inf
        total += rms + SATURATION_WEIGHT * sat
    return total / len(runs)


def optimise_gains(
    build: Callable[[Array], Controller],
    x0: Array,
    p: Prosthesis,
    body_mass_kg: float,
    max_evaluations: int,
    model: str | None = None,
) -> Optimisation:
    """Minimise the training objective over positive gains ``x`` (``build(x)`` returns the
    fitted controller for gains ``x``), starting from ``x0``; ``model``: on that network's
    estimates against its own reference (the module docstring)."""
    x0 = np.asarray(x0, dtype=np.float64)

    def f(logx: Array) -> float:
        return training_objective(build(np.exp(logx)), p, body_mass_kg, model)

    start = f(np.log(x0))
    if max_evaluations <= 1:
        return Optimisation(start, start, 1, tuple(float(v) for v in x0))
    simplex = np.log(x0)[None, :] + np.vstack([np.zeros(x0.size), np.eye(x0.size) * 0.5])
    res = minimize(f, np.log(x0), method="Nelder-Mead",
                   options={"maxfev": max_evaluations, "initial_simplex": simplex,
                            "xatol": 0.01, "fatol": 1e-3})  # fmt: skip
    best, best_f = (np.exp(res.x), float(res.fun)) if res.fun < start else (x0, start)
    return Optimisation(start, best_f, int(res.nfev) + 1, tuple(float(v) for v in best))

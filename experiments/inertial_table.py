"""Issue 21: the learned (repetitive) inertial feed-forward against the template's.

The trained network in the loop (``--model``, default the shipped model), ``--replay-noise``
irrelevant (the network estimates), 30 cycles, tracking of the network's own reference
(``vs_reference``): SEA impedance, SEA cascade, rigid impedance, rigid pid-ff at each speed
and seed, with the gains fitted on the label replay and on the network
(``--fit-on``), the inertial acceleration from the template and learned (one row per
``--smoothing`` value of :class:`LearnedInertia`). Choose on seeds 6-10, report 1-5.

Run: ``PYTHONPATH=src python experiments/inertial_table.py OUT.json --seeds 6,7,8,9,10
[--speeds 0.8,1.2,1.5] [--smoothing 2] [--memory 3] [--fit-on replay,network]
[--inertial template,learned] [--pairs sea:impedance,sea:cascade,rigid:impedance,rigid:pid-ff]``

The network's estimates of each (speed, seed) trial are computed once and reused by every
row (the same deterministic output ``simulate`` computes).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np

from anklegait.control import fieldtest
from anklegait.control.controllers import Controller, make_controller
from anklegait.control.controllers.learned import LearnedInertia
from anklegait.control.fieldtest import FieldTestConfig, run_field_test

KEYS = ("delay_pct_cycle", "peak_angle_error_pct", "angle_rms_error_deg")
BOUNDS = {"delay_pct_cycle": 1.0, "peak_angle_error_pct": 3.0, "angle_rms_error_deg": 1.0}
_EST: dict[tuple[float, int], np.ndarray] = {}
_FITS: dict[tuple[Any, ...], Controller] = {}


def passes(row: dict[str, Any]) -> bool:
    """Whether a row meets issue 21's three bounds against the network's own reference."""
    return all(abs(row[f"vs_reference.{k}"]) <= b for k, b in BOUNDS.items())


def _controller(cfg: FieldTestConfig, learning: LearnedInertia) -> Controller:
    key = (cfg.controller, cfg.actuator, cfg.fit_on, cfg.inertial, learning)
    if key not in _FITS:
        ctrl = make_controller(cfg.controller)
        params = ctrl.get_params()
        if "fit_model" in params and cfg.fit_on == "network":
            ctrl.set_params(fit_model=cfg.model_path)
        ctrl.set_params(inertial=cfg.inertial, learning=learning)
        _FITS[key] = ctrl.fit(cfg.prosthesis(), body_mass_kg=cfg.body_mass_kg)
    return _FITS[key]


def one(cfg: FieldTestConfig, learning: LearnedInertia) -> dict[str, Any]:
    """One field test with the estimates cached per (speed, seed)."""
    orig_est, orig_fit = fieldtest.estimates_of, fieldtest.fitted_controller

    def cached(est: Any, trial: Any) -> np.ndarray:
        key = (cfg.speed_mps, cfg.seed)
        if key not in _EST:
            _EST[key] = orig_est(est, trial)
        return _EST[key]

    fieldtest.estimates_of = cached
    fieldtest.fitted_controller = lambda c: _controller(c, learning)  # type: ignore[assignment]
    try:
        m = run_field_test(cfg).metrics
    finally:
        fieldtest.estimates_of, fieldtest.fitted_controller = orig_est, orig_fit
    row: dict[str, Any] = {"speed_mps": cfg.speed_mps, "seed": cfg.seed,
                           "actuator": cfg.actuator, "controller": cfg.controller,
                           "fit_on": cfg.fit_on, "inertial": cfg.inertial,
                           "smoothing_bins": learning.smoothing_bins,
                           "memory_strides": learning.memory_strides}  # fmt: skip
    row.update({f"vs_reference.{k}": m[f"vs_reference.{k}"] for k in KEYS})
    row["pass"] = passes(row)
    return row


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", type=Path)
    ap.add_argument("--seeds", default="6,7,8,9,10")
    ap.add_argument("--speeds", default="0.8,1.2,1.5")
    ap.add_argument("--smoothing", default="2")
    ap.add_argument("--memory", default="3")
    ap.add_argument("--fit-on", default="replay,network")
    ap.add_argument("--inertial", default="template,learned")
    ap.add_argument("--pairs", default="sea:impedance,sea:cascade,rigid:impedance,rigid:pid-ff")
    ap.add_argument("--model", default="src/anklegait/models/pretrained/default")
    ap.add_argument("--cycles", type=int, default=30)
    a = ap.parse_args()
    rows: list[dict[str, Any]] = []
    specs = [LearnedInertia(smoothing_bins=float(s), memory_strides=float(m))
             for s in a.smoothing.split(",") for m in a.memory.split(",")]  # fmt: skip
    for seed in (int(s) for s in a.seeds.split(",")):
        for v in (float(s) for s in a.speeds.split(",")):
            for pair in a.pairs.split(","):
                act, ctrl = pair.split(":")
                for fit_on in a.fit_on.split(","):
                    if fit_on == "network" and ctrl == "pid-ff":
                        continue  # no fitted gains: the same as replay
                    for inertial in a.inertial.split(","):
                        for spec in specs if inertial == "learned" else specs[:1]:
                            cfg = FieldTestConfig(
                                speed_mps=v, actuator=act, cycles=a.cycles, seed=seed,
                                controller=ctrl, model_path=a.model, replay_noise_deg=0.0,
                                fit_on=fit_on, inertial=inertial,
                            )  # fmt: skip
                            rows.append(one(cfg, spec))
                            r = rows[-1]
                            print(json.dumps({k: (round(x, 3) if isinstance(x, float) else x)
                                              for k, x in r.items()}), flush=True)  # fmt: skip
                            a.out.write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()

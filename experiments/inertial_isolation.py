"""Issue 21 diagnostic: the inertial feed-forward's source alone, the gains held fixed.

One drive + controller + fit, the gains fitted once with the template's feed-forward, then
only the acceleration swapped: the template, learned profiles (memory × smoothing), and the
reference's own acceleration (non-causal: the second difference of the frames the controller
is given, mean over ``w`` frames: an upper bound, not a controller). Seeds 6-10 by default
(never the scored 1-5). Prints mean peak % / RMS ° / delay % per speed and variant.

Run: ``PYTHONPATH=src python experiments/inertial_isolation.py sea impedance network
[--speeds 0.8,1.2,1.5] [--seeds 6,7,8,9,10] [--json OUT]``
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np

from anklegait.control import fieldtest
from anklegait.control.controllers import Controller, make_controller, plans
from anklegait.control.controllers.learned import LearnedInertia
from anklegait.control.fieldtest import FieldTestConfig, run_field_test

MODEL = "src/anklegait/models/pretrained/default"
_LEARNED = plans.learned_acceleration
_ESTIMATES = fieldtest.estimates_of


def oracle(window: int) -> Any:
    """A stand-in for ``learned_acceleration``: the frames' own (future-seeing) acceleration."""

    def acc(angle: np.ndarray, *_: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        fr = 100.0
        a = np.zeros_like(angle)
        a[1:-1] = (angle[2:] - 2 * angle[1:-1] + angle[:-2]) * fr**2
        if window > 1:
            a = np.convolve(a, np.ones(window) / window, "same")
        return a, np.roll(a, -1), np.ones(angle.size, bool)

    return acc


def variants() -> list[tuple[str, str, LearnedInertia | None, int]]:
    """(label, inertial, profile, oracle window; 0 = none)."""
    out: list[tuple[str, str, LearnedInertia | None, int]] = [("template", "template", None, 0)]
    for m in (1.5, 3.0, 6.0):
        for s in (0.0, 1.0, 2.0):
            spec = LearnedInertia(memory_strides=m, smoothing_bins=s)
            out.append((f"learned m{m:g} s{s:g}", "learned", spec, 0))
    out += [(f"own acceleration w{w}", "learned", LearnedInertia(), w) for w in (1, 3)]
    return out


def _fixed(base: Controller, inertial: str, spec: LearnedInertia | None) -> Controller:
    c = base.clone().set_params(inertial=inertial)
    if spec is not None:
        c.set_params(learning=spec)
    if hasattr(base, "gains_"):
        return c._set(base.prosthesis_, base.gains_)  # type: ignore[attr-defined]
    return c.fit(base.prosthesis_)  # type: ignore[attr-defined]


def _returning(ctrl: Controller) -> Any:
    def fitted_controller(_cfg: FieldTestConfig) -> Controller:
        return ctrl

    return fitted_controller


KEYS = ("peak_angle_error_pct", "angle_rms_error_deg", "delay_pct_cycle")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("actuator")
    ap.add_argument("controller")
    ap.add_argument("fit_on")
    ap.add_argument("--speeds", default="0.8,1.2,1.5")
    ap.add_argument("--seeds", default="6,7,8,9,10")
    ap.add_argument("--json", type=Path, default=None)
    a = ap.parse_args()
    base = make_controller(a.controller)
    if a.fit_on == "network":
        base.set_params(fit_model=MODEL)
    cache: dict[tuple[float, int], np.ndarray] = {}
    rows: list[dict[str, Any]] = []
    for v in (float(x) for x in a.speeds.split(",")):
        for label, inertial, spec, window in variants():
            res = []
            for seed in (int(x) for x in a.seeds.split(",")):
                cfg = FieldTestConfig(speed_mps=v, actuator=a.actuator, cycles=30, seed=seed,
                                      controller=a.controller, model_path=MODEL,
                                      replay_noise_deg=0.0, fit_on=a.fit_on)  # fmt: skip
                if not hasattr(base, "prosthesis_"):
                    base.fit(cfg.prosthesis())
                ctrl = _fixed(base, inertial, spec)

                def cached(est: Any, trial: Any, key: tuple[float, int] = (v, seed)) -> Any:
                    if key not in cache:
                        cache[key] = _ESTIMATES(est, trial)
                    return cache[key]

                fieldtest.estimates_of = cached
                fieldtest.fitted_controller = _returning(ctrl)
                plans.learned_acceleration = oracle(window) if window else _LEARNED
                m = run_field_test(cfg).metrics
                res.append([m[f"vs_reference.{k}"] for k in KEYS])
            r = np.array(res)
            ok = (np.abs(r[:, 0]) <= 3) & (r[:, 1] <= 1) & (np.abs(r[:, 2]) <= 1)
            n_ok = int(ok.sum())
            rows.append({"speed_mps": v, "variant": label, "runs": r.tolist(), "pass": n_ok})
            print(f"{a.actuator} {a.controller} {a.fit_on} {v} {label}: peak {r[:, 0].mean():+.2f} "
                  f"rms {r[:, 1].mean():.2f} delay {r[:, 2].mean():+.2f} pass {ok.sum()}/{len(r)}",
                  flush=True)  # fmt: skip
    plans.learned_acceleration = _LEARNED
    if a.json:
        a.json.write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()

"""What does the post-filter cost on clean data from people the network never saw, and what
does it buy under faults, by the test's jitter scale and the phase tracker's gain floor?

One subject split of the shared recordings (``--held``: two runners and three walkers by
default): train's default network on the synthetic cohort + the other real subjects, the
post-filter fitted on the training data, then the held-out people streamed through the
runtime (``runtime.replay``) without the filter and with each variant, clean and with the
injection table's faults (``runtime.inject``). RMSE over valid strides and the share of
rejected samples. The variants: ``jitter_scale`` 1 (before 2026-12-22) and 3 (the default
now) x phase gain floor 0.3 (the default) and 0.6.

Run: ``PYTHONPATH=src python experiments/filter_jitter_screen.py SYN REAL OUT.json
[--held subject02,subject08,2014004,2014025,2015032] [--seed 0]`` (about 2 min), or on the
strict folds: ``... SYN REAL OUT.json --folds FOLDS`` with FOLDS from ``personalize_screen.py
folds REAL FOLDS`` (the 5 strict fold models; each fold's filter fitted on its own training
data, the cohort re-made from the fold's re-fitted template, SYN unused; every held-out person
pooled; about 5 min).

``--rules NAME,...`` replaces the jitter-scale x floor grid by rule variants of the default
filter (:data:`RULES`: which outputs clip a rejected estimate, gain floors, a per-output
test-jitter factor); ``current`` is the filter as shipped. Each variant runs with the module
constants of ``runtime.filter`` it names patched (``with_rule``), so the runtime's own
replay applies it.
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import replace
from pathlib import Path
from typing import Any

import pandas as pd

from anklegait.data.dataset import Dataset, read_dataset
from anklegait.evaluation.metrics import compute_metrics
from anklegait.evaluation.strict.folds import fold_cohort
from anklegait.models.estimator import NetworkEstimator
from anklegait.models.networks import default_config
from anklegait.runtime import filter as post_filter
from anklegait.runtime.filter import MIN_GAIN, FilterParams
from anklegait.runtime.inject import Injection
from anklegait.runtime.replay import fit_filter_params, replay
from anklegait.runtime.spec import RuntimeModel

HELD = "subject02,subject08,2014004,2014025,2015032"
OUTS = ("phase_pct", "speed_mps", "ankle_angle_deg", "ankle_velocity_dps")
FAULTS = ("", "noise", "spikes", "drops")


SPEED, ANGLE, VEL = "speed_mps", "ankle_angle_deg", "ankle_velocity_dps"
INF = float("inf")

#: Rule variants of the default filter: ``clip`` (outputs clipping a rejected estimate),
#: ``clip_at_level`` (outputs clipped around their level with a band relative above a
#: reference: ``runtime.filter.CLIP_AT_LEVEL``), ``level_only``, ``reseed`` (module
#: constants of ``runtime.filter``), ``min_gain`` (floors), ``horizon_s`` (how long a
#: coasting angle extrapolates), ``jump`` (per-output factor on the test's jitter
#: ``jump_sd``). The rules screened on 2026-12-22 with hooks the filter no longer has (the
#: phase tracker's own rate, a gap accepting the next speed, the speed tested against its
#: level, a clipping width factor, a hold beyond R bands) run at commit ca64772.
RULES: dict[str, dict[str, Any]] = {
    "current": {},
    "clip none": {"clip": ()},
    "clip speed": {"clip": (SPEED,)},
    "clip speed+vel": {"clip": (SPEED, VEL)},
    "clip angle+vel": {"clip": (ANGLE, VEL)},
    "speed jitter x2": {"jump": (1, 2, 1, 1)},
    "speed jitter x2.5": {"jump": (1, 2.5, 1, 1)},
    "speed jitter x3": {"jump": (1, 3, 1, 1)},
    "speed clip at reference": {"clip_at_level": {}},
    "speed clip at level": {"clip_at_level": {SPEED: INF}},
    "speed clip at level rel 1": {"clip_at_level": {SPEED: 1.0}},
    "speed clip at level rel 1.2": {"clip_at_level": {SPEED: 1.2}},
    "speed clip at level rel 2.5": {"clip_at_level": {SPEED: 2.5}},
    "no angle reseed": {"reseed": (VEL,)},
    "horizon 0": {"horizon_s": 0.0},
    "horizon 0.01": {"horizon_s": 0.01},
    "horizon 0.05": {"horizon_s": 0.05},
    "phase floor 0.4": {"min_gain": (0.4, *MIN_GAIN[1:])},
    "phase floor 0.5": {"min_gain": (0.5, *MIN_GAIN[1:])},
    "phase floor 0.6": {"min_gain": (0.6, *MIN_GAIN[1:])},
}


@contextmanager
def with_rule(spec: dict[str, Any]) -> Iterator[Callable[[FilterParams], FilterParams]]:
    """Patch ``runtime.filter``'s rule constants for ``spec``; yields the params' transform."""
    names = {
        "clip": "CLIP_REJECTED",
        "clip_at_level": "CLIP_AT_LEVEL",
        "level_only": "LEVEL_ONLY",
        "reseed": "GAP_RESEED",
    }
    saved = {n: getattr(post_filter, n) for n in names.values()}
    for key, name in names.items():
        if key in spec:
            value = spec[key]
            setattr(post_filter, name, dict(value) if isinstance(value, dict) else tuple(value))

    def transform(p: FilterParams) -> FilterParams:
        if "min_gain" in spec:
            p = replace(p, min_gain=tuple(spec["min_gain"]))
        if "horizon_s" in spec:
            p = replace(p, horizon_s=float(spec["horizon_s"]))
        if "jump" in spec:
            jump = tuple(f * v for f, v in zip(spec["jump"], p.jump_sd, strict=True))
            p = replace(p, jump_sd=jump)
        return p

    try:
        yield transform
    finally:
        for name, value in saved.items():
            setattr(post_filter, name, value)


def _variants(base: FilterParams) -> dict[str, FilterParams]:
    """``base`` is fitted at jitter scale 1; the others rescale its test's jitter."""
    out = {}
    for scale in (1.0, 3.0):
        for floor in (0.3, 0.6):
            jump = tuple(scale * v for v in base.jump_sd)
            gains = (floor, *MIN_GAIN[1:])
            out[f"scale {scale:g}, phase floor {floor:g}"] = replace(
                base, jump_sd=jump, jitter_scale=scale, min_gain=gains
            )
    return out


def _fold_parts(real: Dataset, folds: Path) -> list[tuple[RuntimeModel, Dataset, Dataset]]:
    """(model, training data, held-out data) of each cached strict fold."""
    held = json.loads((folds / "folds.json").read_text())["folds"]
    subject = real.frame["subject"].astype(str)
    parts = []
    for i, names in enumerate(held):
        mask = subject.isin(names).to_numpy()
        train_real = real.select(~mask)
        train = Dataset.concat([fold_cohort(train_real, seed=i), train_real])
        parts.append((RuntimeModel.from_model_dir(folds / f"fold{i}"), train, real.select(mask)))
    return parts


def _pooled(
    parts: list[tuple[RuntimeModel, Dataset, Dataset]], pick: Any, fault: str, seed: int
) -> dict[str, Any]:
    """One variant (``pick(i)``: the fold's filter or False) over every fold's held-out rows."""
    truth, preds, rejected, steps = [], [], 0, 0
    for i, (rm, _, test) in enumerate(parts):
        res = replay(rm, test, post_filter=pick(i), inject=Injection.parse(fault), seed=seed)
        truth.append(test.frame)
        preds.append(res.pred)
        rejected, steps = rejected + res.rejected_samples, steps + res.n_steps
    m = compute_metrics(pd.concat(truth, ignore_index=True), pd.concat(preds, ignore_index=True))
    row: dict[str, Any] = {k: round(float(m["rmse"][k]), 6) for k in OUTS}
    row["rejected_pct"] = round(100 * rejected / max(1, steps), 3)
    return row


def _rows(
    parts: list[tuple[RuntimeModel, Dataset, Dataset]], seed: int, rules: list[str] | None = None
) -> dict[str, dict[str, Any]]:
    """Every variant and fault, each part's filter fitted on its own training data (the
    grid of :func:`_variants`, or the named :data:`RULES` on the default fit)."""
    if rules:
        fits = [fit_filter_params(rm, train) for rm, train, _ in parts]
    else:
        grids = [
            _variants(fit_filter_params(rm, train, jitter_scale=1.0)) for rm, train, _ in parts
        ]
    rows: dict[str, dict[str, Any]] = {}
    for fault in FAULTS:
        tag = fault or "clean"
        rows[f"{tag} | no post-filter"] = _pooled(parts, lambda i: False, fault, seed)
        if not rules:
            for name in grids[0]:
                rows[f"{tag} | {name}"] = _pooled(parts, lambda i, n=name: grids[i][n], fault, seed)
            continue
        for name in rules:
            with with_rule(RULES[name]) as tr:
                rows[f"{tag} | {name}"] = _pooled(parts, lambda i, t=tr: t(fits[i]), fault, seed)
        print(json.dumps({k: v for k, v in rows.items() if k.startswith(tag)}), flush=True)
    return rows


def main() -> None:
    """Train once, replay the held-out people per variant and fault, print and write JSON."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("syn", type=Path)
    ap.add_argument("real", type=Path)
    ap.add_argument("out", type=Path)
    ap.add_argument("--held", default=HELD)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--folds", type=Path, default=None)
    ap.add_argument("--rules", default="", help=f"comma-separated names of {sorted(RULES)}")
    a = ap.parse_args()
    rules = [r for r in a.rules.split(",") if r]
    unknown = [r for r in rules if r not in RULES]
    if unknown:
        ap.error(f"--rules: unknown {unknown}; known: {sorted(RULES)}")
    real = read_dataset(a.real)
    if a.folds is not None:
        rows = _rows(_fold_parts(real, a.folds), a.seed, rules)
        _print_and_write(rows, a.out, {"folds": str(a.folds)})
        return
    held = real.frame["subject"].astype(str).isin(a.held.split(","))
    train = Dataset.concat([read_dataset(a.syn), real.select(~held)])
    est = NetworkEstimator(config=default_config(), seed=a.seed).fit(train)
    parts = [(RuntimeModel.from_estimator(est), train, real.select(held))]
    _print_and_write(
        _rows(parts, a.seed, rules), a.out, {"held_out": a.held.split(","), "seed": a.seed}
    )


def _print_and_write(rows: dict[str, dict[str, Any]], out: Path, meta: dict[str, Any]) -> None:
    out.write_text(json.dumps({**meta, "rows": rows}))
    print("| faults | filter | phase % | speed m/s | ankle ° | velocity °/s | rejected % |")
    print("|---|---|---|---|---|---|---|")
    for name, r in rows.items():
        vals = " | ".join(str(r[k]) for k in (*OUTS, "rejected_pct"))
        print(f"| {name} | {vals} |")


if __name__ == "__main__":
    main()

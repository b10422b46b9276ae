"""Screen NetConfig variants on one strict fold (issue 11).

The fold holds out subject02, subject08, 2014019 and 2014030. Its cohort is the strict
protocol's own (:func:`anklegait.evaluation.strict.folds.fold_cohort`: the template
re-fitted on the fold's training real subjects and the default cohort synthesised from
it, seed 0), cached in OUTDIR as a dataset folder (``fold_cohort/``, Parquet). Each variant
is trained on cohort + training real subjects (network seed 0), smoothed, and scored on the
held-out subjects beside the oracle; the rows go to ``OUTDIR/screen.json``. Usage (one
heavy job: run niced, one thread):

    PYTHONPATH=src python experiments/strict_screen.py REAL OUTDIR key=val ... [-- key=val ...]

``key=val`` are ``NetConfig`` fields (no pairs: the default network once); ``couple=K``
shifts each synthetic subject's ankle by K x its shank offset while walking (below 2 m/s),
the screen that preceded ``anklegait data synth --ankle-shank-coupling``. Results:
docs/research/ankle-limits.md.
"""

from __future__ import annotations

import argparse
import json
import time
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from anklegait.data.dataset import TRIAL_KEY, Dataset, read_dataset, read_datasets, write_dataset
from anklegait.data.synth.coupling import shank_offsets_deg
from anklegait.evaluation.strict.folds import fold_cohort
from anklegait.evaluation.subject_stats import subject_scores
from anklegait.models.estimator import network_estimator
from anklegait.models.networks import default_config
from anklegait.models.oracle import OracleEstimator
from anklegait.models.personalize import time_fraction
from anklegait.streaming.smoothing import SmootherConfig, smooth_predictions
from personalize_screen import split_specs

TEST = {"subject02", "subject08", "2014019", "2014030"}
SEED = 0
WALK_BELOW_MPS = 2.0


def cached_cohort(train_real: Dataset, out: Path) -> Dataset:
    """The fold's cohort, synthesised once and then read back from ``out/fold_cohort`` (in
    the order it was synthesised in, so that a cached run trains exactly as the first)."""
    folder, order_file = out / "fold_cohort", out / "fold_cohort" / "trial_order.json"
    if not order_file.exists():
        t0 = time.perf_counter()
        cohort = fold_cohort(train_real, seed=SEED)
        write_dataset(cohort, folder)
        order = cohort.frame[list(TRIAL_KEY)].astype(str).drop_duplicates().to_numpy()
        order_file.write_text(json.dumps(order.tolist()))
        print(f"template+cohort {time.perf_counter() - t0:.0f} s", flush=True)
    stored = read_dataset(folder)
    trials = dict(stored.trials())
    keys = [tuple(k) for k in json.loads(order_file.read_text())]
    return Dataset(pd.concat([trials[k] for k in keys], ignore_index=True), stored.provenance)


def couple(cohort: Dataset, k: float) -> Dataset:
    """Shift each synthetic subject's ankle by ``k`` x its shank offset (subject mean shank
    minus the cohort mean of the same trial) on the rows below 2 m/s."""
    fr = cohort.frame.copy()
    walk = fr["speed_mps"].to_numpy() < WALK_BELOW_MPS
    shift = np.where(walk, k * shank_offsets_deg(fr).to_numpy(), 0.0)
    fr["ankle_angle_deg"] = fr["ankle_angle_deg"] + shift
    return Dataset(fr)


def parse_overrides(pairs: list[str]) -> dict[str, Any]:
    """``key=val`` strings -> ``NetConfig`` overrides (types from the default config; a bool
    is ``1``)."""
    defaults = default_config()
    kw: dict[str, Any] = {}
    for pair in pairs:
        key, val = pair.split("=")
        ref = getattr(defaults, key)
        kw[key] = val == "1" if isinstance(ref, bool) else type(ref)(val)
    return kw


def parser() -> argparse.ArgumentParser:
    """The command line: REAL OUTDIR key=val ... [-- key=val ...]."""
    p = argparse.ArgumentParser(
        description="Screen NetConfig variants on one strict fold "
        f"(held out: {', '.join(sorted(TEST))}).",
        epilog="key=val are NetConfig fields (e.g. history_s=1.0, signals=all); couple=K "
        "shifts the synthetic walkers' ankle by K x their shank offset.",
    )
    p.add_argument("real", type=Path, help="the real recordings (a dataset folder)")
    p.add_argument("outdir", type=Path, help="the cohort cache and screen.json")
    p.add_argument("spec", nargs=argparse.REMAINDER, help="key=val ... [-- key=val ...]")
    return p


def main(argv: list[str] | None = None) -> None:
    """Train and score every variant; ``screen.json`` is rewritten after each."""
    args = parser().parse_args(argv)
    out: Path = args.outdir
    out.mkdir(parents=True, exist_ok=True)
    real = read_datasets([args.real])
    test_mask = real.frame["subject"].astype(str).isin(TEST).to_numpy()
    train_real, test = real.select(~test_mask), real.select(test_mask)
    cohort = cached_cohort(train_real, out)
    frame = test.frame.reset_index(drop=True)
    last60 = time_fraction(frame) >= 0.4
    orc = OracleEstimator().fit(train_real).predict(Dataset(frame))
    res: dict[str, Any] = {
        "oracle_all": subject_scores(frame, orc).pooled,
        "oracle_last60": subject_scores(frame, orc, last60).pooled,
    }
    print("oracle", {k: round(v["ankle_angle_deg"], 3) for k, v in res.items()}, flush=True)
    for pairs in split_specs(args.spec):
        spec = " ".join(pairs)
        kv = dict(x.split("=") for x in pairs)
        k_couple = float(kv.pop("couple", 0))
        overrides = parse_overrides([f"{k}={v}" for k, v in kv.items()])
        coh = couple(cohort, k_couple) if k_couple else cohort
        t0 = time.perf_counter()
        est = network_estimator("ours", seed=SEED, **overrides)
        est.fit(Dataset.concat([coh, train_real]))
        t_fit = time.perf_counter() - t0
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            raw = est.predict(Dataset(frame)).reset_index(drop=True)
        sm = smooth_predictions(frame, raw, SmootherConfig())
        s_all, s_60 = (
            subject_scores(frame, sm).to_json(),
            subject_scores(frame, sm, last60).to_json(),
        )
        res[spec] = {
            "spec": spec,
            "fit_s": t_fit,
            "all": s_all["pooled"],
            "last60": s_60["pooled"],
            "ci_all": s_all["ci"],
            "per_subject": s_all["per_subject"],
        }
        p = s_all["pooled"]
        print(
            f"[{spec}] fit {t_fit:.0f}s  phase {p['phase_pct']:.2f} speed {p['speed_mps']:.3f} "
            f"ankle {p['ankle_angle_deg']:.2f} (last60 {s_60['pooled']['ankle_angle_deg']:.2f}) "
            f"vel {p['ankle_velocity_dps']:.1f} | "
            + " ".join(f"{s}:{v['ankle_angle_deg']:.2f}" for s, v in s_all["per_subject"].items()),
            flush=True,
        )
        (out / "screen.json").write_text(json.dumps(res, indent=1))


if __name__ == "__main__":
    main()

"""Screen ``PersonalizeConfig`` variants on the strict 5-fold population models (issue 11).

The population models are trained once, exactly as ``anklegait cv --folds 5 --split subjects
--refit-template --seed 0`` trains them (fold ``i``: template re-fitted on the other real
subjects with seed ``i`` and the cohort synthesised from it,
:func:`anklegait.evaluation.strict.folds.fold_cohort`; network seed ``i``), and cached in
OUT (model folders ``foldI`` and ``folds.json``, the held-out subjects of each fold); every
variant then only re-runs the 40/60 personalisation of each held-out subject (fine-tune
seed ``i``), smooths as ``evaluate`` does and scores the last 60 % of each trial. One heavy
job: run it niced with one thread.

    PYTHONPATH=src python experiments/personalize_screen.py folds REAL OUT
    PYTHONPATH=src python experiments/personalize_screen.py screen REAL OUT NAME k=v ... [-- ...]
    PYTHONPATH=src python experiments/personalize_screen.py explain REAL OUT SUBJECT key=val ...

``key=val`` are ``PersonalizeConfig`` fields (``pseudo_unlabelled=off`` is the fine-tune before
the pseudo-labels). ``explain`` prints one subject's calibration coverage and its phase error
by true phase, population vs the variant. Results: docs/research/personalisation.md.
"""

from __future__ import annotations

import argparse
import json
import time
import warnings
from dataclasses import fields
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from anklegait.data.dataset import Dataset, read_datasets
from anklegait.evaluation.cv import fold_estimator, make_folds
from anklegait.evaluation.strict.folds import fold_cohort, real_rows
from anklegait.evaluation.subject_stats import subject_scores
from anklegait.models.estimator import NetworkEstimator, network_estimator
from anklegait.models.io import load_model, save_model
from anklegait.models.personalize import PersonalizeConfig, personalize, time_fraction
from anklegait.streaming.smoothing import SmootherConfig, smooth_predictions

FOLDS = 5
FOLDS_FILE = "folds.json"


def write_fold_subjects(real: Dataset, masks: list[NDArray[np.bool_]], out: Path) -> None:
    """``out/folds.json``: the held-out subjects of each fold (the cache's split)."""
    subject = real.frame["subject"].astype(str).to_numpy()
    held = [sorted(set(subject[m])) for m in masks]
    (out / FOLDS_FILE).write_text(json.dumps({"split": "subjects", "seed": 0, "folds": held}))


def fold_masks(real: Dataset, out: Path) -> list[NDArray[np.bool_]]:
    """Each cached fold's held-out rows of ``real``, from ``out/folds.json``."""
    path = out / FOLDS_FILE
    if not path.exists():
        raise SystemExit(
            f"{path} missing: run `personalize_screen.py folds REAL {out}` first "
            "(it writes the file and keeps the fold models already trained)"
        )
    subject = real.frame["subject"].astype(str)
    return [subject.isin(held).to_numpy() for held in json.loads(path.read_text())["folds"]]


def train_folds(real: Dataset, out: Path) -> None:
    """The 5 strict folds' population models, saved as model folders ``out/foldI``."""
    masks = make_folds(real.frame, FOLDS, "subjects", 0)
    write_fold_subjects(real, masks, out)
    for i, mask in enumerate(masks):
        if (out / f"fold{i}" / "done").exists():
            continue
        train_real = real.select(~mask)
        t0 = time.perf_counter()
        cohort = fold_cohort(train_real, seed=i)
        est = fold_estimator(network_estimator("ours", seed=0), i)
        fitted = est.fit(Dataset.concat([cohort, train_real]))
        assert isinstance(fitted, NetworkEstimator)
        save_model(fitted, out / f"fold{i}")
        (out / f"fold{i}" / "done").write_text(f"{time.perf_counter() - t0:.0f}\n")
        print(f"fold {i}: {time.perf_counter() - t0:.0f} s", flush=True)


def parse_config(pairs: list[str]) -> PersonalizeConfig:
    """``key=val`` strings -> a ``PersonalizeConfig`` (types from its field defaults)."""
    kinds: dict[str, type] = {f.name: type(f.default) for f in fields(PersonalizeConfig)}
    kw: dict[str, Any] = {}
    for pair in pairs:
        key, val = pair.split("=")
        kind = kinds[key]
        kw[key] = val in ("1", "true", "True") if kind is bool else kind(val)
    return PersonalizeConfig(**kw)


def personalised(real: Dataset, out: Path, fold: int, cfg: PersonalizeConfig) -> dict[str, Any]:
    """Held-out rows of ``fold``, their personalised raw predictions and per-subject walls."""
    masks = fold_masks(real, out)
    est = load_model(out / f"fold{fold}")
    frame = real.select(masks[fold]).frame.reset_index(drop=True)
    calib = time_fraction(frame) < cfg.calib_fraction
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        pred = est.predict(Dataset(frame)).reset_index(drop=True)
        walls, guards = {}, {}
        for subject in sorted(frame["subject"].astype(str).unique()):
            rows = (frame["subject"].astype(str) == subject).to_numpy()
            t0 = time.perf_counter()
            tuned = personalize(est, Dataset(frame.loc[rows & calib]), cfg, fold)
            walls[subject] = time.perf_counter() - t0
            guards[subject] = tuned.provenance_["personalized_on"].get("guard")
            sub = Dataset(frame.loc[rows].reset_index(drop=True))
            pred.loc[rows] = tuned.predict(sub).to_numpy()
    return {"frame": frame, "pred": pred, "wall": walls, "guard": guards}


def screen(real: Dataset, out: Path, name: str, cfg: PersonalizeConfig) -> None:
    """Pooled and per-subject RMSE (smoothed, last 60 %) of one variant over the 5 folds."""
    parts = [personalised(real, out, i, cfg) for i in range(FOLDS)]
    frame = pd.concat([p["frame"] for p in parts], ignore_index=True)
    smoothed = [smooth_predictions(p["frame"], p["pred"], SmootherConfig()) for p in parts]
    pred = pd.concat(smoothed, ignore_index=True)
    s = subject_scores(frame, pred, time_fraction(frame) >= cfg.calib_fraction).to_json()
    p = s["pooled"]
    print(
        f"== {name}: phase {p['phase_pct']:.2f} % / speed {p['speed_mps']:.3f} m/s / ankle "
        f"{p['ankle_angle_deg']:.2f} deg / velocity {p['ankle_velocity_dps']:.1f} deg/s; "
        f"95 % CI {s['ci']}",
        flush=True,
    )
    walls = {k: v for q in parts for k, v in q["wall"].items()}
    guards = {k: v for q in parts for k, v in q["guard"].items()}
    for subject, v in s["per_subject"].items():
        g = guards.get(subject)
        kept = f"  guard kept {g['kept']}" if g else ""
        print(
            f"  {subject:10s} {v['phase_pct']:.2f} / {v['speed_mps']:.3f} / "
            f"{v['ankle_angle_deg']:.2f} / {v['ankle_velocity_dps']:.1f}  "
            f"{walls[subject]:.1f} s{kept}",
            flush=True,
        )


def explain(real: Dataset, out: Path, subject: str, cfg: PersonalizeConfig) -> None:
    """Calibration coverage of ``subject`` and its test phase error by true phase."""
    masks = fold_masks(real, out)
    in_fold = [subject in set(real.select(m).frame["subject"].astype(str)) for m in masks]
    fold = in_fold.index(True)
    part = personalised(real, out, fold, cfg)
    frame, pred = part["frame"], part["pred"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        pop = load_model(out / f"fold{fold}").predict(Dataset(frame)).reset_index(drop=True)
    rows = (frame["subject"].astype(str) == subject).to_numpy()
    valid = frame["stride_valid"].to_numpy(bool) & rows
    calib = time_fraction(frame) < cfg.calib_fraction
    phase = frame["phase_pct"].to_numpy()
    for name, sel in (("calibration", valid & calib), ("test", valid & ~calib)):
        hist, _ = np.histogram(phase[sel], bins=10, range=(0, 100))
        print(f"{name}: {int(sel.sum())} labelled samples, phase histogram (10 % bins) {hist}")
    print(f"calibration rows without a phase label: {int((rows & calib & ~valid).sum())}")
    test = valid & ~calib
    for name, p in (("population", pop), ("personalised", pred)):
        err = (p["phase_pct"].to_numpy() - phase + 50.0) % 100.0 - 50.0
        bins = [test & (phase >= b) & (phase < b + 10) for b in range(0, 100, 10)]
        by = " ".join(f"{np.sqrt(np.mean(err[m] ** 2)):.1f}" if m.any() else "-" for m in bins)
        rmse = np.sqrt(np.mean(err[test] ** 2))
        share = np.mean(p["phase_pct"].to_numpy()[test] < 60.0)
        print(f"{name}: test phase RMSE {rmse:.2f} %; by true phase {by}; < 60 %: {share:.2f}")


def split_specs(tokens: list[str]) -> list[list[str]]:
    """``a k=v -- b k=v`` -> ``[["a", "k=v"], ["b", "k=v"]]`` (no tokens: one empty spec)."""
    specs: list[list[str]] = [[]]
    for token in tokens:
        if token == "--":
            specs.append([])
        else:
            specs[-1].append(token)
    return specs


def parser() -> argparse.ArgumentParser:
    """The command line: ``folds``, ``screen`` or ``explain``."""
    p = argparse.ArgumentParser(
        description="Screen PersonalizeConfig variants on cached strict 5-fold models.",
        epilog="key=val are PersonalizeConfig fields (e.g. pseudo_unlabelled=off epochs=80).",
    )
    sub = p.add_subparsers(dest="command", required=True)
    folds = sub.add_parser("folds", help="train and cache the 5 strict fold models in OUT")
    scr = sub.add_parser("screen", help="score variants: NAME key=val ... [-- NAME ...]")
    exp = sub.add_parser("explain", help="one subject's calibration coverage and phase error")
    for s in (folds, scr, exp):
        s.add_argument("real", type=Path, help="the real recordings (a dataset folder)")
        s.add_argument("out", type=Path, help="the fold-model cache")
    scr.add_argument("spec", nargs=argparse.REMAINDER, help="NAME key=val ... [-- NAME ...]")
    exp.add_argument("subject", help="a held-out subject, e.g. 2014001")
    exp.add_argument("pairs", nargs="*", metavar="key=val", help="PersonalizeConfig fields")
    return p


def main(argv: list[str] | None = None) -> None:
    """Dispatch ``folds``, ``screen`` or ``explain``."""
    p = parser()
    args = p.parse_args(argv)
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    real = real_rows(read_datasets([args.real]))
    if args.command == "folds":
        train_folds(real, out)
    elif args.command == "screen":
        specs = split_specs(args.spec)
        if not all(specs):
            p.error("screen needs NAME key=val ... for every variant (separated by --)")
        for name, *pairs in specs:
            screen(real, out, name, parse_config(pairs))
    else:
        explain(real, out, args.subject, parse_config(args.pairs))


if __name__ == "__main__":
    main()

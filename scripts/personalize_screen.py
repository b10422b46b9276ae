"""Screen ``PersonalizeConfig`` variants on the strict 5-fold population models (issue 11).

The population models are trained once, exactly as ``anklegait cv --folds 5 --split subjects
--refit-template --seed 0`` trains them (fold ``i``: template re-fitted on the other real
subjects with seed ``i``, cohort seed ``i``, network seed ``i``), and cached in OUT; every
variant then only re-runs the 40/60 personalisation of each held-out subject (fine-tune
seed ``i``), smooths as ``evaluate`` does and scores the last 60 % of each trial. One heavy
job: run it niced with one thread.

    PYTHONPATH=src python scripts/personalize_screen.py folds REAL OUT
    PYTHONPATH=src python scripts/personalize_screen.py screen REAL OUT NAME key=val ... [-- ...]
    PYTHONPATH=src python scripts/personalize_screen.py explain REAL OUT SUBJECT key=val ...

``key=val`` are ``PersonalizeConfig`` fields (``pseudo_unlabelled=off`` is the fine-tune before
the pseudo-labels). ``explain`` prints one subject's calibration coverage and its phase error
by true phase, population vs the variant.
"""

import pickle
import sys
import time
import warnings
from dataclasses import fields
from pathlib import Path

import numpy as np
import pandas as pd

from anklegait.data.dataset import Dataset, read_datasets
from anklegait.evaluation.strict.folds import real_rows
from anklegait.evaluation.subject_stats import subject_summary
from anklegait.models.personalize import PersonalizeConfig, personalize, time_fraction
from anklegait.streaming.smoothing import SmootherConfig, smooth_predictions

FOLDS = 5


def train_folds(real: Dataset, out: Path) -> None:
    """The 5 strict folds' population models, saved as model folders ``out/foldI``."""
    from anklegait.data.synth import synthesize_cohort
    from anklegait.data.synth.fit import fit_template_to
    from anklegait.evaluation.cv import fold_estimator, make_folds
    from anklegait.models.estimator import network_estimator
    from anklegait.models.io import save_model

    masks = make_folds(real.frame, FOLDS, "subjects", 0)
    (out / "masks.pkl").write_bytes(pickle.dumps(masks))
    for i, mask in enumerate(masks):
        if (out / f"fold{i}" / "done").exists():
            continue
        train_real = real.select(~mask)
        t0 = time.perf_counter()
        template, _ = fit_template_to(train_real, seed=i)
        cohort = synthesize_cohort(seed=i, template=template)
        est = fold_estimator(network_estimator("ours", seed=0), i)
        save_model(est.fit(Dataset.concat([cohort, train_real])), out / f"fold{i}")
        (out / f"fold{i}" / "done").write_text(f"{time.perf_counter() - t0:.0f}\n")
        print(f"fold {i}: {time.perf_counter() - t0:.0f} s", flush=True)


def parse_config(pairs: list[str]) -> PersonalizeConfig:
    """``key=val`` strings -> a ``PersonalizeConfig`` (types from its field defaults)."""
    kinds = {f.name: type(f.default) for f in fields(PersonalizeConfig)}
    kw: dict[str, object] = {}
    for pair in pairs:
        key, val = pair.split("=")
        kind = kinds[key]
        kw[key] = val in ("1", "true", "True") if kind is bool else kind(val)
    return PersonalizeConfig(**kw)  # type: ignore[arg-type]


def personalised(real: Dataset, out: Path, fold: int, cfg: PersonalizeConfig) -> dict:
    """Held-out rows of ``fold``, their personalised raw predictions and per-subject walls."""
    from anklegait.models.io import load_model

    masks = pickle.loads((out / "masks.pkl").read_bytes())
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
    s = subject_summary(frame, pred, time_fraction(frame) >= cfg.calib_fraction)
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
    masks = pickle.loads((out / "masks.pkl").read_bytes())
    in_fold = [subject in set(real.select(m).frame["subject"].astype(str)) for m in masks]
    fold = in_fold.index(True)
    part = personalised(real, out, fold, cfg)
    frame, pred = part["frame"], part["pred"]
    from anklegait.models.io import load_model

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


def main(argv: list[str]) -> None:
    """Dispatch ``folds``, ``screen`` or ``explain``."""
    command, data, out = argv[0], Path(argv[1]), Path(argv[2])
    out.mkdir(parents=True, exist_ok=True)
    real = real_rows(read_datasets([data]))
    if command == "folds":
        train_folds(real, out)
    elif command == "screen":
        for spec in " ".join(argv[3:]).split(" -- "):
            name, *pairs = spec.split()
            screen(real, out, name, parse_config(pairs))
    elif command == "explain":
        explain(real, out, argv[3], parse_config(argv[4:]))
    else:
        raise SystemExit(f"unknown command {command!r}: folds | screen | explain")


if __name__ == "__main__":
    main(sys.argv[1:])

"""Screen NetConfig variants on one strict fold (docs/models.md, issue 11).

The template is re-fitted on the fold's training real subjects and the default cohort
synthesised from it (seed 0), as ``anklegait.evaluation.strict.folds._fold`` does; each
variant is trained on cohort + training real subjects (seed 0), smoothed, and scored on the
held-out subjects beside the oracle. Usage (one heavy job: run niced, one thread):

    PYTHONPATH=src python scripts/strict_screen.py REAL OUTDIR key=val ... [-- key=val ...]

``key=val`` are ``NetConfig`` fields; ``couple=K`` shifts each synthetic subject's walking
ankle by K x its shank offset (the cohort is cached in OUTDIR).
"""

import json
import pickle
import sys
import time
import warnings
from pathlib import Path

import numpy as np

from anklegait.data.dataset import Dataset, read_datasets
from anklegait.evaluation.subject_stats import subject_summary
from anklegait.models.estimator import NetworkEstimator
from anklegait.models.networks import default_config
from anklegait.models.oracle import OracleEstimator
from anklegait.models.personalize import time_fraction
from anklegait.streaming.smoothing import SmootherConfig, smooth_predictions

TEST = {"subject02", "subject08", "2014019", "2014030"}
SEED = 0
OUT = Path(sys.argv[2])
OUT.mkdir(parents=True, exist_ok=True)
CACHE = OUT / "fold_cache.pkl"
real = read_datasets([sys.argv[1]])
f = real.frame
test_mask = f["subject"].astype(str).isin(TEST).to_numpy()
train_real, test = real.select(~test_mask), real.select(test_mask)
if CACHE.exists():
    cohort = pickle.loads(CACHE.read_bytes())
else:
    from anklegait.data.synth import synthesize_cohort
    from anklegait.data.synth.fit import fit_template_to

    t0 = time.perf_counter()
    tpl, _ = fit_template_to(train_real, seed=SEED)
    cohort = synthesize_cohort(seed=SEED, template=tpl)
    CACHE.write_bytes(pickle.dumps(cohort))
    print(f"template+cohort {time.perf_counter() - t0:.0f} s", flush=True)


def couple(cohort, train_real, k):
    """Shift each synthetic subject's ankle by k x its shank offset (subject mean shank minus
    the cohort mean of the same trial)."""
    fr = cohort.frame.copy()
    tm = fr.groupby("trial", observed=True)["shank_angle_sagittal_deg"].transform("mean")
    off = (
        (fr["shank_angle_sagittal_deg"] - tm)
        .groupby(fr["subject"], observed=True)
        .transform("mean")
    )
    walk = fr["speed_mps"].to_numpy() < 2.0
    fr["ankle_angle_deg"] = fr["ankle_angle_deg"] + np.where(walk, k * off, 0.0)
    return Dataset(fr)


frame = test.frame.reset_index(drop=True)
last60 = time_fraction(frame) >= 0.4
orc = OracleEstimator().fit(train_real).predict(Dataset(frame))
res = {
    "oracle_all": subject_summary(frame, orc)["pooled"],
    "oracle_last60": subject_summary(frame, orc, last60)["pooled"],
}
print("oracle", {k: round(v["ankle_angle_deg"], 3) for k, v in res.items()}, flush=True)
out = OUT / "screen.json"
specs = " ".join(sys.argv[3:]).split(" -- ")
for spec in specs:
    kv = dict(x.split("=") for x in spec.split())
    k_couple = float(kv.pop("couple", 0))
    cfg = default_config(
        "ours",
        **{
            k: type(getattr(default_config(), k))(v)
            if not isinstance(getattr(default_config(), k), bool)
            else v == "1"
            for k, v in kv.items()
        },
    )
    coh = couple(cohort, train_real, k_couple) if k_couple else cohort
    t0 = time.perf_counter()
    est = NetworkEstimator(config=cfg, seed=SEED).fit(Dataset.concat([coh, train_real]))
    t_fit = time.perf_counter() - t0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        raw = est.predict(Dataset(frame)).reset_index(drop=True)
    sm = smooth_predictions(frame, raw, SmootherConfig())
    s_all, s_60 = subject_summary(frame, sm), subject_summary(frame, sm, last60)
    row = {
        "spec": spec,
        "fit_s": t_fit,
        "all": s_all["pooled"],
        "last60": s_60["pooled"],
        "ci_all": s_all["ci"],
        "per_subject": s_all["per_subject"],
    }
    res[spec] = row
    p = s_all["pooled"]
    print(
        f"[{spec}] fit {t_fit:.0f}s  phase {p['phase_pct']:.2f} speed {p['speed_mps']:.3f} "
        f"ankle {p['ankle_angle_deg']:.2f} (last60 {s_60['pooled']['ankle_angle_deg']:.2f}) "
        f"vel {p['ankle_velocity_dps']:.1f} | "
        + " ".join(f"{s}:{v['ankle_angle_deg']:.2f}" for s, v in s_all["per_subject"].items()),
        flush=True,
    )
    out.write_text(json.dumps(res, indent=1))

"""Personalisation wall time per wearer (target: under 60 s on the project's 2-core machine).

Wall time depends on how busy the shared machine is; the JSON also records the process CPU
time of each fine-tune (one torch thread), which is what it costs on an idle core.

A population network of the default architecture (width, depth, window: ``NetConfig()``) is
trained briefly on a small synthetic cohort (the fine-tune's cost depends on the network's
size and the calibration's length, not on how well the population model was trained); then
``personalize`` (the documented defaults, :class:`PersonalizeConfig`) runs on each of
``--wearers`` synthetic wearers (other seed) whose calibration recording lasts
``--calib-s`` seconds (a minute, as a prosthetist would record), and the clinic calibration
(:func:`fit_clinic_calibration`) on the same recording. With ``--data DIR`` the wearers are
the subjects of that dataset instead (their first 40 % of each trial, the reported protocol).

Run: ``python benchmarks/bench_personalize.py [--wearers 3] [--calib-s 60] [--data DIR]``;
writes benchmarks/results/bench_personalize.json and prints a table.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path
from typing import Any

import numpy as np

from anklegait.data.dataset import Dataset, read_dataset
from anklegait.data.synth import synthesize_cohort
from anklegait.models.calibration import fit_clinic_calibration
from anklegait.models.estimator import NetworkEstimator
from anklegait.models.networks import default_config
from anklegait.models.personalize import PersonalizeConfig, personalize, time_fraction
from anklegait.streaming.smoothing import smooth_predictions

RESULTS = Path(__file__).resolve().parent / "results" / "bench_personalize.json"
TARGET_S = 60.0


def _wearers(args: argparse.Namespace) -> list[tuple[str, Dataset]]:
    if args.data:
        frame = read_dataset(args.data).frame.reset_index(drop=True)
        calib = time_fraction(frame) < PersonalizeConfig().calib_fraction
        subjects = sorted(frame["subject"].astype(str).unique())[: args.wearers]
        return [
            (s, Dataset(frame.loc[calib & (frame["subject"].astype(str) == s)])) for s in subjects
        ]
    speeds = (1.0, 1.4, 3.0)
    cohort = synthesize_cohort(
        n_subjects=args.wearers,
        speeds_mps=speeds,
        ramps=False,
        seed=7,
        duration_s=args.calib_s / len(speeds),
    )
    frame = cohort.frame
    return [(str(s), Dataset(frame[frame["subject"] == s])) for s in frame["subject"].unique()]


def main() -> dict[str, Any]:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--wearers", type=int, default=3)
    parser.add_argument("--calib-s", type=float, default=60.0)
    parser.add_argument("--data", type=Path, default=None)
    args = parser.parse_args()
    cohort = synthesize_cohort(n_subjects=3, speeds_mps=(1.0, 3.0), ramps=False, seed=0)
    est = NetworkEstimator(config=default_config("ours", epochs=2, epoch_samples=20_000)).fit(
        cohort
    )
    cfg = PersonalizeConfig()
    rows = []
    for name, calib in _wearers(args):
        t0, c0 = time.perf_counter(), time.process_time()
        personalize(est, calib, cfg, seed=0)
        fine, fine_cpu = time.perf_counter() - t0, time.process_time() - c0
        t0 = time.perf_counter()
        pred = smooth_predictions(calib.frame, est.predict(calib))
        fit_clinic_calibration(calib.frame.drop(columns=["phase_pct"]), pred)
        clinic = time.perf_counter() - t0
        rows.append(
            {
                "wearer": name,
                "calibration_s": float(
                    calib.frame.groupby(["subject", "trial", "side"], observed=True)["time_s"]
                    .agg(lambda t: t.max() - t.min())
                    .sum()
                ),
                "n_samples": len(calib.frame),
                "personalize_s": fine,
                "personalize_cpu_s": fine_cpu,
                "clinic_calibration_s": clinic,
            }
        )
    worst = max(r["personalize_s"] for r in rows)
    result = {
        "config": cfg.__dict__,
        "network": {"width": est.config_.width, "depth": est.config_.depth},
        "torch_threads": est.threads,
        "cpu_count": os.cpu_count(),
        "load_avg_1min": os.getloadavg()[0],
        "wearers": rows,
        "personalize_s_max": worst,
        "personalize_s_mean": float(np.mean([r["personalize_s"] for r in rows])),
        "target_s": TARGET_S,
        "target_met": worst <= TARGET_S,
    }
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(json.dumps(result, indent=2))
    head = ("wearer", "calib s", "samples", "fine-tune s", "cpu s", "clinic s")
    print(" ".join(f"{h:>12}" for h in head))
    for r in rows:
        print(
            f"{r['wearer']:>12} {r['calibration_s']:12.1f} {r['n_samples']:12d} "
            f"{r['personalize_s']:12.2f} {r['personalize_cpu_s']:12.2f} "
            f"{r['clinic_calibration_s']:12.3f}"
        )
    load = result["load_avg_1min"]
    print(f"max {worst:.1f} s per wearer (target <= {TARGET_S:.0f} s); load {load:.1f}")
    return result


if __name__ == "__main__":
    main()

"""The demo's injection table (``anklegait demo``'s stage "streaming runtime") without the
rest of the demo, for the shipped filter and for rule variants of it.

The same data, split, network and filter fit as :func:`anklegait.demo.runtime.runtime_study`:
the demo's synthetic cohort (``demo.data.CohortSettings.preset()``, seed 0) and the real
recordings imported from ``OPENSIM`` (seed 0), three real subjects held out by seed
(``demo.runtime.held_out``), the quick network (``demo.runtime.QUICK``: the default
architecture, 3 epochs) trained on the rest, the filter fitted on the same training data;
the table is :func:`anklegait.runtime.effect.filter_effect` (clean and the demo's
``CONDITIONS``); RMSE only, no delays. Its network is not bit-identical to the whole demo's
(the stages before it change the training's state: unfiltered clean phase 2.198 against
2.204 %). The trained model and its filter fit are cached in ``CACHE``
(``runtime_model.npz``, ``filter.json``; the fields the fit does not set, ``min_gain`` and
``horizon_s``, are today's defaults at each run, as a fresh fit's), so after the first run
(the cohort, the import and the training: about 2 minutes) a run costs the import (about
10 s) and the replays (10 per variant, a few seconds each).

``--rules NAME,...``: variants from ``filter_jitter_screen.RULES`` (``current``: as
shipped); ``--conditions noise+nans,spikes,...``: other fault sets than the demo's. Run:
``PYTHONPATH=src python experiments/demo_filter_table.py OPENSIM CACHE OUT.json
[--rules current,...] [--conditions ...]``.
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import replace
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))

from anklegait.data.dataset import Dataset
from anklegait.runtime.effect import CONDITIONS, filter_effect
from anklegait.runtime.filter import FilterParams
from anklegait.runtime.spec import RuntimeModel
from filter_jitter_screen import RULES, with_rule

OUTS = ("phase_pct", "speed_mps", "ankle_angle_deg", "ankle_velocity_dps")


def _prepare(opensim: Path, cache: Path, seed: int) -> tuple[RuntimeModel, FilterParams, Dataset]:
    """The demo's model, filter fit and held-out data (made once, then read from ``cache``)."""
    from anklegait.demo import data
    from anklegait.demo.runtime import QUICK, held_out

    cache.mkdir(parents=True, exist_ok=True)
    # the recordings are imported each run: the demo trains and replays in the import's row
    # order (a dataset read back from its folder is in file order, and both the training and
    # the injection's per-trial seeds depend on it)
    imported = data.run_real_recordings(opensim, seed, cache / "real")
    if imported is None:
        raise SystemExit(f"no recordings under {opensim} (MANIFEST.tsv)")
    real_train, test = held_out(imported.dataset, 3, seed)
    if not (cache / "runtime_model.npz").exists():
        from anklegait.models.estimator import network_estimator
        from anklegait.runtime.replay import fit_filter_params

        synth = data.run_synthetic_cohort(
            data.CohortSettings.preset(), seed, cache / "synthetic"
        ).dataset
        train = Dataset.concat([synth, real_train])
        est = network_estimator(seed=seed, **QUICK).fit(train)
        model = RuntimeModel.from_estimator(est)
        params = fit_filter_params(model, train)
        model = model.with_post_filter(params.to_dict())
        model.save(cache / "runtime_model.npz")
        (cache / "filter.json").write_text(json.dumps(params.to_dict()))
    model = RuntimeModel.load(cache / "runtime_model.npz")
    params = FilterParams.from_dict(json.loads((cache / "filter.json").read_text()))
    # the fields the fit does not set are today's defaults, as a fresh fit's would be
    defaults = FilterParams(params.lipschitz, params.jump_sd, params.noise_sd, params.process_sd)
    return model, replace(params, min_gain=defaults.min_gain, horizon_s=defaults.horizon_s), test


def main() -> None:
    """Prepare (or read) the demo's model, run the table per variant, print and write JSON."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("opensim", type=Path, help="the demo's --real-data root (MANIFEST.tsv)")
    ap.add_argument("cache", type=Path)
    ap.add_argument("out", type=Path)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--rules", default="current", help=f"comma-separated names of {sorted(RULES)}")
    ap.add_argument(
        "--conditions",
        default="",
        help="comma-separated '+'-joined fault sets instead of the demo's (e.g. noise+nans)",
    )
    a = ap.parse_args()
    conditions = (
        {c: c.replace("+", ",") for c in a.conditions.split(",")} if a.conditions else CONDITIONS
    )
    rules = [r for r in a.rules.split(",") if r]
    unknown = [r for r in rules if r not in RULES]
    if unknown:
        ap.error(f"--rules: unknown {unknown}; known: {sorted(RULES)}")
    model, params, test = _prepare(a.opensim, a.cache, a.seed)
    result: dict[str, Any] = {"test_subjects": test.subjects, "rules": {}}
    for name in rules:
        with with_rule(RULES[name]) as tr:
            rows = filter_effect(model, tr(params), test, seed=a.seed, conditions=conditions)
        table = {}
        for r in rows:
            raw, filt = r["rmse_unfiltered"], r["rmse_filtered"]
            table[r["condition"]] = {
                k: [round(raw[k], 6), round(filt[k], 6), round(100 * (filt[k] / raw[k] - 1), 3)]
                for k in OUTS
            } | {"rejected_by_output": r["rejected_by_output"]}
        result["rules"][name] = table
        print(f"## {name}")
        print("| condition | " + " | ".join(OUTS) + " |")
        for cond, t in table.items():
            print(f"| {cond} | " + " | ".join(f"{t[k][2]:+.2f} %" for k in OUTS) + " |", flush=True)
    a.out.write_text(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()

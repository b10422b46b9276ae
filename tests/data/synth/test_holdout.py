"""Leave-one-subject-out closeness of the synthetic cohort (data/synth/holdout.py)."""

from __future__ import annotations

import numpy as np

from anklegait.data.synth import synthesize_cohort
from anklegait.data.synth.holdout import holdout_rows, summarize_holdout


def test_holdout_scores_every_source_on_the_same_cells() -> None:
    ds = synthesize_cohort(n_subjects=3, speeds_mps=(1.2, 3.0), ramps=False, seed=4)
    rows = holdout_rows(ds, n_subjects=4, seed=0)
    by_source: dict[str, set[tuple[str, str, str]]] = {}
    for r in rows:
        by_source.setdefault(r["source"], set()).add((r["subject"], r["bin"], r["column"]))
        assert np.isfinite(r["rms_deg"]) and r["rms_deg"] >= 0
    assert set(by_source) == {"refit_others", "real_others"}
    assert by_source["refit_others"] == by_source["real_others"]
    assert len({c[0] for c in by_source["real_others"]}) == 3
    summary = summarize_holdout(rows)
    # a cohort drawn from one template: people differ by a few degrees, not tens
    assert 0.1 < summary["real_others"]["all"] < 8.0
    assert summary["refit_others"]["all"] < 8.0
    assert set(summary["refit_others"]) >= {"all", "walk", "run", "ankle_angle_deg"}

"""The strict protocol over several fold splits: plumbing, the summary, reproducibility."""

from typing import Any

import numpy as np
import pytest

from anklegait.evaluation.strict import repeated as rs
from anklegait.evaluation.strict.rows import (
    ORACLE_RANGE_ROW,
    PERSONAL_LAST60_ROW,
    POP_RANGE_ROW,
    POPULATION_ROW,
    StrictSummary,
)
from anklegait.evaluation.subject_stats import SubjectScore, SubjectSummary
from anklegait.models.estimator import NetworkEstimator
from anklegait.models.networks import default_config
from tests.models.models_toydata import stand_in_real

POP, ORA, PERS = POP_RANGE_ROW, ORACLE_RANGE_ROW, PERSONAL_LAST60_ROW


def _row(pooled: dict[str, float], ankle: tuple[float, float] | None = None) -> SubjectSummary:
    per = {"a": ankle[0], "b": ankle[1]} if ankle is not None else {}
    scores = {s: SubjectScore(10, {"ankle_angle_deg": v}) for s, v in per.items()}
    return SubjectSummary(scores, pooled, {}, 0.95, 0, 2)


def _strict(
    pop_ankle: float, ora_ankle: float, phase: float, subjects: tuple[float, float]
) -> StrictSummary:
    out_p = {"phase_pct": phase, "speed_mps": 0.2, "ankle_angle_deg": pop_ankle}
    rows = {
        POP.id: _row(out_p, subjects),
        ORA.id: _row({"ankle_angle_deg": ora_ankle}, (5.0, 5.0)),
        PERS.id: _row({"phase_pct": 1.9, "speed_mps": 0.09, "ankle_angle_deg": 2.5}),
    }
    return StrictSummary(rows, [], {"a": 1.0})


def test_summary_gives_mean_range_targets_and_oracle_per_split():
    a = _strict(8.0, 7.0, 1.4, (4.0, 6.0))
    b = _strict(6.0, 7.5, 2.0, (4.0, 4.5))
    over = rs.summarize_over_splits([a, b], [3, 4])
    assert over.n_splits == 2 and over.seeds == [3, 4]
    assert [row for row, _ in over.items()] == [POP, ORA, PERS]  # the first split's order
    pop = over.rows[POP.id]
    assert pop.mean["ankle_angle_deg"] == pytest.approx(7.0)
    assert (pop.min["phase_pct"], pop.max["phase_pct"]) == (1.4, 2.0)
    assert [p["ankle_angle_deg"] for p in pop.per_split] == [8.0, 6.0]
    # population targets: phase <= 1.5 met in one split, speed in both, ankle in neither
    assert pop.targets is not None
    met = {o: t.met_in for o, t in pop.targets.items()}
    assert met == {"phase_pct": 1, "speed_mps": 2, "ankle_angle_deg": 0}
    # personalised targets on all trials: phase 1.9 <= 2.0, speed 0.09 > 0.08
    pers_targets = over.rows[PERS.id].targets
    assert pers_targets is not None
    pers = {o: t.met_in for o, t in pers_targets.items()}
    assert pers == {"phase_pct": 2, "speed_mps": 0, "ankle_angle_deg": 0}
    assert over.rows[ORA.id].targets is None
    oracle = {r.seed: r for r in over.oracle}
    assert oracle[3].population_ankle_deg == 8.0 and oracle[3].oracle_ankle_deg == 7.0
    assert oracle[3].subjects_beating_oracle == 1 and oracle[4].subjects_beating_oracle == 2
    assert all(r.scope == "last60_range" and r.n_subjects == 2 for r in over.oracle)
    # the JSON: rows keyed by label, targets only where they count
    data = over.to_json()
    assert list(data) == ["n_splits", "seeds", "rows", "oracle"]
    assert list(data["rows"]) == [POP.label, ORA.label, PERS.label]
    assert data["rows"][POP.label]["targets"]["phase_pct"] == {"target": 1.5, "met_in": 1}
    assert "targets" not in data["rows"][ORA.label]
    assert data["oracle"][0] == {
        "seed": 3,
        "scope": "last60_range",
        "population_ankle_deg": 8.0,
        "oracle_ankle_deg": 7.0,
        "subjects_beating_oracle": 1,
        "n_subjects": 2,
    }


def test_a_row_missing_from_one_split_is_left_out_and_lengths_must_match():
    a, b = _strict(8.0, 7.0, 1.4, (4.0, 6.0)), _strict(6.0, 7.5, 2.0, (4.0, 4.5))
    del b.rows[PERS.id]
    over = rs.summarize_over_splits([a, b], [0, 1])
    assert PERS.id not in over.rows and POP.id in over.rows
    with pytest.raises(ValueError, match="2 strict results for 3 seeds"):
        rs.summarize_over_splits([a, b], [0, 1, 2])
    with pytest.raises(ValueError, match="repeats"):
        rs.split_seeds(0, 0)
    assert rs.split_seeds(5, 3) == [5, 6, 7]


def test_each_split_is_seeded_like_its_own_seed_run(monkeypatch):
    calls: list[tuple[int, int]] = []

    def fake(est: Any, data: Any, folds: Any, seed: int, *args: Any) -> dict[str, Any]:
        calls.append((est.get_params()["seed"], seed))
        return {"strict": _strict(8.0 - seed, 7.0, 1.4, (4.0, 6.0)), "_predictions": object()}

    monkeypatch.setattr(rs, "refit_template_cv", fake)
    net = NetworkEstimator(config=default_config("ours", epochs=1), seed=99)
    out = rs.repeated_refit_template_cv(net, None, 2, [2, 3])  # type: ignore[arg-type]
    assert calls == [(2, 2), (3, 3)]
    assert net.get_params()["seed"] == 99  # the caller's estimator is not changed
    assert all("_predictions" not in s for s in out.splits)
    assert out.over_splits is not None
    assert out.over_splits.rows[POP.id].per_split[1]["ankle_angle_deg"] == 5.0
    assert list(out.to_json()) == ["seeds", "splits", "over_splits", "wall_s"]


def test_a_repeated_split_reproduces_the_single_run_with_its_seed():
    from anklegait.evaluation.strict.folds import StrictOptions, refit_template_cv
    from anklegait.streaming.smoothing import SmootherConfig

    real = stand_in_real(4)
    net = NetworkEstimator(config=default_config("ours", epochs=1, width=16, epoch_samples=2000))
    synth = {"n_subjects": 3, "speeds_mps": (1.2, 3.0), "ramps": False}
    opts = StrictOptions(SmootherConfig())
    rep = rs.repeated_refit_template_cv(net, real, 2, [0, 1], "serial", None, synth, opts)
    single = refit_template_cv(
        net.clone().set_params(seed=1), real, 2, 1, "serial", None, synth, opts
    )
    row = POPULATION_ROW
    got = rep.splits[1]["strict"][row].pooled
    assert got == pytest.approx(single["strict"][row].pooled)
    first = rep.splits[0]["strict"][row].pooled["ankle_angle_deg"]
    assert first != pytest.approx(got["ankle_angle_deg"])  # another split, other figures
    assert rep.over_splits is not None
    mean = rep.over_splits.rows[row.id].mean["ankle_angle_deg"]
    assert np.isclose(mean, (first + got["ankle_angle_deg"]) / 2)

"""The strict protocol over several fold splits: plumbing, the summary, reproducibility."""

from typing import Any

import numpy as np
import pytest

from anklegait.evaluation.strict import repeated as rs
from anklegait.models.estimator import NetworkEstimator
from anklegait.models.networks import default_config
from tests.models.models_toydata import stand_in_real

POP = "population (smoothed), last 60 %, 0.5-5 m/s"
ORA = "oracle (true phase+speed), last 60 %, 0.5-5 m/s"
PERS = "personalised fine-tune (smoothed), last 60 %"


def _row(pooled: dict[str, float], per_subject: dict[str, dict[str, float]] | None = None):
    return {"pooled": pooled, "per_subject": per_subject or {}, "ci": {}, "n_subjects": 2}


def _strict(pop_ankle: float, ora_ankle: float, phase: float, subjects: tuple[float, float]):
    out_p = {"phase_pct": phase, "speed_mps": 0.2, "ankle_angle_deg": pop_ankle}
    per_pop = {"a": {"ankle_angle_deg": subjects[0]}, "b": {"ankle_angle_deg": subjects[1]}}
    per_ora = {"a": {"ankle_angle_deg": 5.0}, "b": {"ankle_angle_deg": 5.0}}
    return {
        POP: _row(out_p, per_pop),
        ORA: _row({"ankle_angle_deg": ora_ankle}, per_ora),
        PERS: _row({"phase_pct": 1.9, "speed_mps": 0.09, "ankle_angle_deg": 2.5}),
        "trials_outside_range": [],
        "personalize_wall_s_per_subject": {"a": 1.0},
    }


def test_summary_gives_mean_range_targets_and_oracle_per_split():
    a = _strict(8.0, 7.0, 1.4, (4.0, 6.0))
    b = _strict(6.0, 7.5, 2.0, (4.0, 4.5))
    over = rs.summarize_over_splits([a, b], [3, 4])
    assert over["n_splits"] == 2 and over["seeds"] == [3, 4]
    assert set(over["rows"]) == {POP, ORA, PERS}
    pop = over["rows"][POP]
    assert pop["mean"]["ankle_angle_deg"] == pytest.approx(7.0)
    assert (pop["min"]["phase_pct"], pop["max"]["phase_pct"]) == (1.4, 2.0)
    assert [p["ankle_angle_deg"] for p in pop["per_split"]] == [8.0, 6.0]
    # population targets: phase <= 1.5 met in one split, speed in both, ankle in neither
    met = {o: t["met_in"] for o, t in pop["targets"].items()}
    assert met == {"phase_pct": 1, "speed_mps": 2, "ankle_angle_deg": 0}
    # personalised targets on all trials: phase 1.9 <= 2.0, speed 0.09 > 0.08
    pers = {o: t["met_in"] for o, t in over["rows"][PERS]["targets"].items()}
    assert pers == {"phase_pct": 2, "speed_mps": 0, "ankle_angle_deg": 0}
    assert "targets" not in over["rows"][ORA]
    oracle = {r["seed"]: r for r in over["oracle"]}
    assert oracle[3]["population_ankle_deg"] == 8.0 and oracle[3]["oracle_ankle_deg"] == 7.0
    assert oracle[3]["subjects_beating_oracle"] == 1 and oracle[4]["subjects_beating_oracle"] == 2
    assert all(r["scope"] == "last60_range" and r["n_subjects"] == 2 for r in over["oracle"])


def test_a_row_missing_from_one_split_is_left_out_and_lengths_must_match():
    a, b = _strict(8.0, 7.0, 1.4, (4.0, 6.0)), _strict(6.0, 7.5, 2.0, (4.0, 4.5))
    del b[PERS]
    over = rs.summarize_over_splits([a, b], [0, 1])
    assert PERS not in over["rows"] and POP in over["rows"]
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
    assert all("_predictions" not in s for s in out["splits"])
    assert out["over_splits"]["rows"][POP]["per_split"][1]["ankle_angle_deg"] == 5.0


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
    name = "population (smoothed)"
    got = rep["splits"][1]["strict"][name]["pooled"]
    assert got == pytest.approx(single["strict"][name]["pooled"])
    first = rep["splits"][0]["strict"][name]["pooled"]["ankle_angle_deg"]
    assert first != pytest.approx(got["ankle_angle_deg"])  # another split, other figures
    mean = rep["over_splits"]["rows"][name]["mean"]["ankle_angle_deg"]
    assert np.isclose(mean, (first + got["ankle_angle_deg"]) / 2)

"""The demo's runtime stage and its report table (a reduced network, the toy cohort)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from anklegait.demo import runtime as runtime_demo
from anklegait.demo.gait import TINY_OURS
from anklegait.demo.runtime import QUICK, RuntimeSettings, run_runtime
from anklegait.report import Report
from anklegait.report.sections.runtime import add_runtime_section, filter_rows
from anklegait.runtime.effect import CONDITIONS
from tests.models.models_toydata import toy_cohort


def test_study_and_section(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    tiny = RuntimeSettings(network={"epochs": 1, "width": 16, "epoch_samples": 3000})
    conditions = {k: v for k, v in CONDITIONS.items() if k in ("clean", "noise+spikes+drops+nans")}
    monkeypatch.setattr(runtime_demo, "CONDITIONS", conditions)
    synth = toy_cohort(n_subjects=4, seed=1)
    study = run_runtime(tiny, synth, None, tmp_path / "work", seed=0)
    assert study["network"]["width"] == 16
    assert len(study["test_subjects"]) == 3 and study["source"] == "synthetic cohort"
    assert [r["condition"] for r in study["rows"]] == list(conditions)
    saved = json.loads((tmp_path / "work" / "runtime_study.json").read_text())
    assert saved["rows"][0]["rmse_filtered"] == study["rows"][0]["rmse_filtered"]
    assert (tmp_path / "work" / "runtime_model.npz").is_file()
    rows = filter_rows(study)
    assert len(rows) == 4 * len(conditions) and all(len(r) == 7 for r in rows)
    faulty = next(r for r in study["rows"] if r["inject"] == "noise,spikes,drops,nans")
    assert faulty["dropped_samples"] > 0 and faulty["rejected_samples"] > 0
    report = Report(tmp_path / "report", title="t")
    add_runtime_section(report, study)
    index = report.write()
    assert "Streaming runtime and post-filter" in index.read_text()


def test_held_out_is_seeded() -> None:
    ds = toy_cohort(n_subjects=5)
    a_train, a_test = runtime_demo.held_out(ds, 2, seed=4)
    _, b_test = runtime_demo.held_out(ds, 2, seed=4)
    assert a_test.subjects == b_test.subjects and len(a_test.subjects) == 2
    assert not set(a_train.subjects) & set(a_test.subjects)


def test_presets_and_validation() -> None:
    assert RuntimeSettings.preset().network == QUICK
    assert RuntimeSettings.preset(full=True) == RuntimeSettings()
    assert RuntimeSettings.preset(tiny=True).network == TINY_OURS
    with pytest.raises(ValueError):
        RuntimeSettings(n_test=0)

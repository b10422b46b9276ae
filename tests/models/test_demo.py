"""The models demo section runs end to end on a tiny cohort and reports every estimator."""

from __future__ import annotations

from pathlib import Path

import pytest

from anklegait.data.dataset import Dataset
from anklegait.models import demo
from anklegait.report.html import Report


def test_run_demo_adds_sections_and_a_model(
    cohort: Dataset, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(demo, "QUICK_OURS", {"epochs": 2, "width": 16})
    monkeypatch.setattr(demo, "QUICK_PAPER", {"arch": "paper", "epochs": 1, "width": 8})
    report = Report(tmp_path / "report")
    out = demo.run_demo(report, [cohort], None, tmp_path / "work", seed=0, quick=True,
                        backend="serial")  # fmt: skip
    assert out["protocol"]["folds"] == 4  # one per subject of the 4-subject cohort (max 5)
    assert {"ours (default)", "paper network", "oracle (true phase+speed)"} <= set(out["rmse"])
    assert out["personalized_last60"]["phase_pct"] is not None
    assert (Path(out["model_dir"]) / "weights.safetensors").exists()
    titles = [s.title for s in report.sections]
    assert any("held-out" in t for t in titles)
    assert (tmp_path / "report" / "gait_ours_fig5.png").exists()

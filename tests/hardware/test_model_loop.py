"""The loop with the real streaming estimator (a small trained network), through the CLI."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from anklegait.cli import app


@pytest.mark.slow
def test_run_sim_with_a_trained_model(tmp_path: Path) -> None:
    from anklegait.models.estimator import NetworkEstimator
    from anklegait.models.io import save_model
    from tests.models.models_toydata import toy_cohort

    est = NetworkEstimator(arch="ours", epochs=2, width=32, seed=0, epoch_samples=4000)
    model = save_model(est.fit(toy_cohort()), tmp_path / "model")
    out = tmp_path / "s.json"
    res = CliRunner().invoke(
        app,
        [
            "run", "--sim", "--duration", "2", "--model", str(model), "--inject",
            "imu-nan@1.0:0.3", "--json", str(out), "--no-dashboard",
        ],
    )  # fmt: skip
    assert res.exit_code == 0, res.output
    s = json.loads(out.read_text())
    assert s["estimator"] == "StreamingEstimator"
    assert s["ticks"] > 100 and s["max_command_deg"] <= 50.0
    (f,) = s["faults"]
    # a NaN sample makes the streaming estimator's health degraded (or the guard fires first)
    assert f["detected_s"] is not None and f["detected_s"] - 1.0 <= 0.1 + 0.1

"""``anklegait stream``: the metrics JSON in evaluate's format plus the runtime counters."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from typer.testing import CliRunner

from anklegait.cli import app
from anklegait.data.dataset import write_dataset
from tests.models.models_toydata import toy_cohort
from tests.runtime.conftest import fit_small

runner = CliRunner()


def _model_and_data(tmp_path: Path) -> tuple[Path, Path, Path]:
    """A small saved model, its training data folder and a held-out data folder."""
    from anklegait.models.io import save_model

    train = toy_cohort(n_subjects=3, seed=0)
    model = save_model(fit_small("ours", train), tmp_path / "m")
    train_dir = write_dataset(train, tmp_path / "train")
    return model, train_dir, write_dataset(toy_cohort(n_subjects=1, seed=7), tmp_path / "test")


def test_stream_command(tmp_path: Path) -> None:
    model, train_dir, test_dir = _model_and_data(tmp_path)

    res = runner.invoke(app, ["stream", "--model", str(model), "--data", str(test_dir)])
    assert res.exit_code != 0 and "--fit-filter" in res.output  # no stored bounds

    out = tmp_path / "stream.json"
    npz = tmp_path / "runtime.npz"
    args = ["stream", "--model", str(model), "--data", str(test_dir), "--json", str(out)]
    fit = ["--fit-filter", str(train_dir), "--save-runtime", str(npz)]
    res = runner.invoke(app, [*args, *fit, "--inject", "spikes,drops", "--seed", "2"])
    assert res.exit_code == 0, res.output
    assert "rejected samples" in res.output and "max" in res.output
    metrics: dict[str, Any] = json.loads(out.read_text())
    for key in ("rmse", "mae", "n_samples", "by_task", "rejected_samples", "max_step_us"):
        assert key in metrics
    assert metrics["rejected_samples"] > 0 and metrics["max_step_us"] > 0
    assert metrics["filter"] is True and metrics["inject"] == ["spikes", "drops"]

    res = runner.invoke(
        app, ["stream", "--model", str(npz), "--data", str(test_dir), "--json", str(out)]
    )
    assert res.exit_code == 0, res.output  # the .npz carries the fitted filter
    res = runner.invoke(app, [*args, "--no-filter", "--inject", "bogus"])
    assert res.exit_code == 2 and "error: --inject: unknown kind(s) ['bogus']" in res.output


def test_stream_with_the_event_timed_phase(tmp_path: Path) -> None:
    from anklegait.data.dataset import read_datasets
    from anklegait.models.phase_fusion import fit_event_phase
    from anklegait.runtime.spec import RuntimeModel
    from anklegait.streaming.event_phase import PhaseFusionConfig

    model, train_dir, test_dir = _model_and_data(tmp_path)
    out, npz = tmp_path / "stream.json", tmp_path / "runtime.npz"
    base = ["stream", "--model", str(model), "--data", str(test_dir), "--no-filter"]
    event = ["--event-phase-from", str(train_dir), "--event-phase-weight", "0.5"]
    res = runner.invoke(app, [*base, *event, "--json", str(out), "--save-runtime", str(npz)])
    assert res.exit_code == 0, res.output
    metrics = json.loads(out.read_text())
    assert metrics["event_phase"]["weight"] == 0.5
    fitted = fit_event_phase(read_datasets([train_dir]), PhaseFusionConfig(0.5))
    assert metrics["event_phase"] == fitted  # as `train --event-phase` fits it
    assert RuntimeModel.load(npz).event_phase == metrics["event_phase"]
    plain = tmp_path / "plain.json"
    assert runner.invoke(app, [*base, "--json", str(plain)]).exit_code == 0
    assert json.loads(plain.read_text())["event_phase"] is None
    assert metrics["rmse"]["phase_pct"] != json.loads(plain.read_text())["rmse"]["phase_pct"]
    bad = runner.invoke(app, [*base, *event[:2], "--event-phase-weight", "1.5"])
    assert bad.exit_code == 2 and "weight must be in [0, 1]" in bad.output
    c_dir = tmp_path / "c"
    res = runner.invoke(app, ["export", "--model", str(npz), "--out", str(c_dir), "--no-m4f"])
    assert res.exit_code == 0, res.output  # the C runs the timer too (checked against Python)
    assert "#define AG_HAS_EVENTS 1" in (c_dir / "anklegait_model.c").read_text()
    assert json.loads((c_dir / "report.json").read_text())["speed_tau_s"] == 1.5


def test_stream_speed_time_constant(tmp_path: Path) -> None:
    model, _train_dir, test_dir = _model_and_data(tmp_path)
    base = ["stream", "--model", str(model), "--data", str(test_dir), "--no-filter"]
    runs = {}
    for tau in ("1.5", "0"):
        out = tmp_path / f"s{tau}.json"
        res = runner.invoke(app, [*base, "--speed-tau-s", tau, "--json", str(out)])
        assert res.exit_code == 0, res.output
        runs[tau] = json.loads(out.read_text())
    assert runs["1.5"]["speed_tau_s"] == 1.5 and runs["0"]["speed_tau_s"] == 0.0
    assert runs["1.5"]["rmse"]["speed_mps"] != runs["0"]["rmse"]["speed_mps"]
    bad = runner.invoke(app, [*base, "--speed-tau-s", "-1"])
    assert bad.exit_code == 2 and "speed_tau_s" in bad.output

"""The loop with the real streaming estimator of ``anklegait.runtime``, through ``--model``.

The network is a small "paper"-architecture runtime model with seeded random weights (no
training: this tests the plumbing — sample timestamps, health, NaN handling — not accuracy);
``tests/runtime`` checks trained models against torch.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from typer.testing import CliRunner

from anklegait.cli import app
from anklegait.data.schema import IMU_COLUMNS
from anklegait.hardware.log import read_log
from anklegait.hardware.session import SUMMARY_KEYS
from anklegait.runtime.spec import Dense, RuntimeModel


def _random_model(seed: int = 0) -> RuntimeModel:
    rng = np.random.default_rng(seed)

    def dense(n_in: int, n_out: int, relu: bool) -> Dense:
        w = (rng.standard_normal((n_out, n_in)) / np.sqrt(n_in)).astype(np.float32)
        return Dense(w, np.zeros(n_out, np.float32), relu)

    lags = (0.0, 0.05, 0.1)
    n_in = len(IMU_COLUMNS) * len(lags)
    return RuntimeModel(
        arch="paper",
        signals=IMU_COLUMNS,
        lags_s=lags,
        input_mean=np.zeros(n_in, np.float32),
        input_scale=np.full(n_in, 50.0, np.float32),
        stage1=(dense(n_in, 16, True), dense(16, 2, False)),
        stage2=(dense(2, 16, True), dense(16, 2, False)),
        stage2_takes_input=False,
        target_mean=np.array([50.0, 1.2, 0.0, 0.0]),
        target_scale=np.array([20.0, 0.3, 5.0, 50.0]),
    )


def test_run_sim_with_the_streaming_estimator(tmp_path: Path) -> None:
    model = _random_model().save(tmp_path / "model.npz")
    out = tmp_path / "s.json"
    res = CliRunner().invoke(
        app,
        [
            "run", "--sim", "--duration", "2", "--model", str(model), "--inject",
            "imu-nan@1.0:0.3", "--json", str(out), "--log", str(tmp_path / "r.aglog"),
            "--no-dashboard",
        ],
    )  # fmt: skip
    assert res.exit_code == 0, res.output
    s = json.loads(out.read_text())
    assert s["estimator"] == "StreamingEstimator"
    assert s["ticks"] > 20 and s["max_command_deg"] <= 50.0  # (a busy OS skips slots)
    assert list(s) == list(SUMMARY_KEYS)  # the --json contract, sim_errors included
    log = read_log(s["log"]).frame
    assert log["est_ankle_angle_deg"].notna().mean() > 0.9  # the network ran on the samples
    during = log[(log["t_s"] >= 1.1) & (log["t_s"] <= 1.3)]
    assert len(during) and (during["state"] != 0).all()  # NaN samples: never in run
    assert log.loc[log["command_sent"] == 1, "command_deg"].dropna().abs().max() <= 50.0

"""``anklegait run --sim`` and ``anklegait log`` through the command line."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
from typer.testing import CliRunner

from anklegait.cli import app

runner = CliRunner()

KEYS = {
    "ticks", "expected_ticks", "overruns", "parse_errors", "resyncs", "tracking_rmse_deg",
    "p99_step_ms", "max_command_deg", "faults", "log",
}  # fmt: skip


def test_run_sim_json_and_log_commands(tmp_path: Path) -> None:
    from anklegait.data.dataset import write_dataset
    from anklegait.data.synth import synthesize_cohort

    recorded = tmp_path / "recorded"  # a dataset folder, streamed as a recorded trial
    write_dataset(synthesize_cohort(1, (1.5,), ramps=False, duration_s=3.0, seed=1), recorded)
    out, log = tmp_path / "s.json", tmp_path / "r.aglog"
    res = runner.invoke(
        app,
        [
            "run", "--sim", "--trial", str(recorded), "--duration", "2", "--inject",
            "imu-silence@1.2", "--json", str(out), "--log", str(log), "--no-dashboard",
        ],
    )  # fmt: skip
    assert res.exit_code == 0, res.output
    assert "motor temperature: the serial 'get values' reply, int16 / 10 degC" in res.output
    s = json.loads(out.read_text())
    assert set(s) >= KEYS and s["expected_ticks"] == 200 and s["log"] == str(log)
    (f,) = s["faults"]
    assert set(f) >= {"injected_s", "detected_s", "safe_state_s", "recovered_s"}
    assert f["injected_s"] == 1.2 and f["safe_state_s"] is not None  # timing: test_loop.py
    pq = tmp_path / "r.parquet"
    res = runner.invoke(app, ["log", "to-parquet", str(log), str(pq)])
    assert res.exit_code == 0, res.output
    assert len(pd.read_parquet(pq)) == s["ticks"]
    png = tmp_path / "r.png"
    res = runner.invoke(app, ["log", "plot", str(log), str(png)])
    assert res.exit_code == 0 and png.stat().st_size > 10_000


def test_bad_options_are_one_line_errors(tmp_path: Path) -> None:
    res = runner.invoke(app, ["run", "--sim", "--inject", "meteor@1", "--no-dashboard"])
    assert res.exit_code == 2 and "error: --inject 'meteor@1'" in res.output
    res = runner.invoke(app, ["run", "--imu", "/dev/nonexistent0", "--motor", "/dev/x"])
    assert res.exit_code == 2 and "error: --model" in res.output
    res = runner.invoke(app, ["run", "--sim", "--safe-mode", "coast", "--no-dashboard"])
    assert res.exit_code == 2 and "safe_mode" in res.output
    bad = tmp_path / "bad.aglog"
    bad.write_bytes(b"nope")
    res = runner.invoke(app, ["log", "to-parquet", str(bad), str(tmp_path / "x.parquet")])
    assert res.exit_code == 2 and "bad.aglog: byte 0" in res.output


def test_run_controller_option(tmp_path: Path) -> None:
    out = tmp_path / "s.json"
    res = runner.invoke(app, ["run", "--sim", "--duration", "1", "--controller", "pid-ff",
                              "--json", str(out), "--no-dashboard"])  # fmt: skip
    assert res.exit_code == 0, res.output
    assert json.loads(out.read_text())["ticks"] > 50
    res = runner.invoke(app, ["run", "--sim", "--controller", "cascade", "--no-dashboard"])
    assert res.exit_code == 2 and "1 kHz torque loop" in res.output


def test_run_view_serves_the_page_while_it_runs(tmp_path: Path) -> None:
    """``--view`` prints the page's address and serves it while the loop runs (a real
    ``anklegait run`` process); a bad port is one error line naming it. The page itself is
    tested in tests/integrations/liveview."""
    import re
    import subprocess
    import sys
    import urllib.request

    out = tmp_path / "s.json"
    main = "from anklegait.cli import main; main()"
    cmd = [sys.executable, "-c", main, "run", "--sim", "--duration", "4", "--view", "--port",
           "0", "--no-dashboard", "--json", str(out)]  # fmt: skip
    with subprocess.Popen(cmd, stdout=subprocess.PIPE, text=True) as proc:
        assert proc.stdout is not None
        url = None
        for line in proc.stdout:
            if m := re.search(r"live view: (http://127\.0\.0\.1:\d+/)", line):
                url = m.group(1)
                break
        assert url is not None, "no address printed"
        with urllib.request.urlopen(url, timeout=10) as r:
            page = r.read().decode()
        rest = proc.stdout.read()
        assert proc.wait(60) == 0, rest
    assert 'id="c-angle"' in page
    assert json.loads(out.read_text())["ticks"] > 300
    res = runner.invoke(app, ["run", "--sim", "--view", "--port", "99999", "--no-dashboard"])
    assert res.exit_code == 2 and "error: --port:" in res.output and "99999" in res.output

"""The benchmarks still run against today's API (they are not part of the suite's timing).

Each script's ``--help`` must parse (imports and option definitions), and the runtime
benchmark's network factory must build a network of the asked width (it broke once when the
estimator's keyword arguments became a ``NetConfig``).
"""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path
from types import ModuleType

import pytest

ROOT = Path(__file__).resolve().parents[2]
SCRIPTS = sorted((ROOT / "benchmarks").glob("bench_*.py"))
WITH_HELP = [p for p in SCRIPTS if "argparse" in p.read_text()]


def _load(path: Path) -> ModuleType:
    spec = importlib.util.spec_from_file_location(path.stem, path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_there_are_benchmarks() -> None:
    assert len(SCRIPTS) >= 7 and len(WITH_HELP) >= 5


@pytest.mark.parametrize("script", WITH_HELP, ids=lambda p: p.stem)
def test_benchmark_help_parses(script: Path) -> None:
    res = subprocess.run(
        [sys.executable, str(script), "--help"], capture_output=True, text=True, timeout=120
    )
    assert res.returncode == 0, res.stderr[-2000:]
    assert "usage:" in res.stdout


def test_runtime_benchmark_builds_the_network_it_times() -> None:
    bench = _load(ROOT / "benchmarks" / "bench_runtime.py")
    est = bench.make_estimator(24)
    assert est.get_params()["config"].width == 24 and est.config_ is not None


def test_event_phase_benchmark_times_both_runtimes() -> None:
    bench = _load(ROOT / "benchmarks" / "bench_event_phase.py")
    from tests.runtime.export.export_models import jittered_times, sine_imu

    plain, fused = bench._models()
    assert plain.event_phase is None and fused.event_phase is not None
    t, imu = jittered_times(300), sine_imu(300)
    assert bench._per_step_us(plain, t, imu) > 0 and bench._per_step_us(fused, t, imu) > 0


def test_view_benchmark_runs_every_arm() -> None:
    """The live-view benchmark runs the loop without the view and with it and a page on it
    (a second each: this checks that it runs, not its numbers)."""
    bench = _load(ROOT / "benchmarks" / "bench_hardware.py")
    r = bench.bench_view(1.0, 1)
    assert len(r["runs"]["off"]) == len(r["runs"]["remote"]) == 1
    remote = r["runs"]["remote"][0]
    assert remote["fault_shown_ms"] is None  # a websocket client reports nothing back
    assert r["remote"]["ratio_to_off"] > 0 and r["remote"]["p99_publish_us"] > 0
    if "chromium" in r:
        page = r["runs"]["chromium"][0]
        assert page["page_reports"] >= 1  # the page connected and reported
        assert page["fault_shown_ms"] is not None  # it showed the injected fault

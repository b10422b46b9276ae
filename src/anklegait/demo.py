"""The main job: the whole pipeline on the built-in defaults, written as an HTML report.

Stages: synthetic cohort → real recordings (when present) → synthetic vs real → gait
recognition (train, evaluate, baselines, personalisation) → SEA spring design study →
prosthesis simulation (spec sheet, the seed's field test, stiffness sweep).
Each stage is one guarded, timed call of a ``report.sections`` function that computes with
the domain packages and adds its sections; this module only orders them.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from rich.console import Console

from anklegait.report import Report

console = Console(stderr=True)


@dataclass(frozen=True)
class DemoConfig:
    """What ``anklegait demo`` runs.

    ``tiny`` is a smoke run of every stage's real code path (a 4-subject cohort, a couple of
    epochs per network): minutes become seconds, the numbers mean nothing. ``screenshot``
    renders ``report/screenshot.png`` with headless Chromium when it is installed.
    """

    out: Path = Path("report")
    real_data: Path | None = Path("../shared/data/opensim")
    seed: int = 0
    full: bool = False
    models: bool = True
    spring: bool = True
    backend: str = "process"
    tiny: bool = False
    screenshot: bool = True
    prosthesis: bool = True
    hardware: bool = True
    runtime: bool = True  # streaming runtime: post-filter table (report/sections/runtime.py)
    export: bool = True  # the runtime model as C on the emulated Cortex-M4F (needs runtime)


#: Network settings of a ``tiny`` run (the path is real, the training is not).
TINY_OURS: dict[str, Any] = {"epochs": 2, "width": 16}
TINY_PAPER: dict[str, Any] = {"arch": "paper", "epochs": 1, "width": 8}


@dataclass
class DemoResult:
    """Paths and per-stage wall times (s) of a demo run."""

    index: Path
    timings_s: dict[str, float] = field(default_factory=dict)
    results: dict[str, Any] = field(default_factory=dict)


def _timed(result: DemoResult, name: str, fn: Callable[[], Any]) -> Any:
    console.rule(f"[bold]{name}")
    start = time.perf_counter()
    value = fn()
    result.timings_s[name] = round(time.perf_counter() - start, 1)
    console.log(f"{name}: {result.timings_s[name]:.1f} s")
    return value


def run_demo(cfg: DemoConfig) -> DemoResult:
    """Run every enabled stage and write ``cfg.out/index.html``."""
    from anklegait.report.sections import data as data_sec

    report = Report(cfg.out, title="anklegait demo report")
    result = DemoResult(index=cfg.out / "index.html")
    work = cfg.out / "work"
    seed, root = cfg.seed, cfg.real_data
    synth = _timed(
        result,
        "synthetic cohort",
        lambda: data_sec.add_synthetic_cohort_section(report, seed, work / "synthetic", cfg.tiny),
    )
    real = _timed(
        result,
        "real recordings",
        lambda: data_sec.add_real_recordings_section(report, root, seed, work / "real"),
    )
    if real is not None:
        result.results["synth_validation"] = _timed(
            result,
            "synthetic vs real",
            lambda: data_sec.add_synthetic_vs_real_section(report, real, synth),
        )
    if cfg.models:
        from anklegait.report.sections.models import add_gait_recognition_section

        train = [synth] if real is None else [synth, real]
        tiny = {"ours_params": TINY_OURS, "paper_params": TINY_PAPER} if cfg.tiny else {}
        result.results["models"] = _timed(
            result,
            "gait recognition",
            lambda: add_gait_recognition_section(
                report,
                train,
                real,
                work / "models",
                seed=cfg.seed,
                quick=not cfg.full,
                backend=cfg.backend,
                **tiny,
            ),
        )
    if cfg.runtime:
        from anklegait.report.sections.runtime import runtime_stage

        result.results["runtime"] = _timed(
            result,
            "streaming runtime",
            lambda: runtime_stage(
                report, synth, real, work / "runtime", cfg.seed, TINY_OURS if cfg.tiny else None
            ),
        )
    if cfg.export and cfg.runtime:
        from anklegait.report.sections.runtime_export import export_stage

        result.results["export"] = _timed(
            result,
            "board export (M4F)",
            lambda: export_stage(
                report,
                work / "runtime" / "runtime_model.npz",
                real if real is not None else synth,
                work / "export",
                **({"host_samples": 300, "m4f_samples": 20} if cfg.tiny else {}),
            ),
        )
    if cfg.spring:
        from anklegait.report.sections.spring import add_spring_design_section

        result.results["spring"] = _timed(
            result,
            "spring design study",
            lambda: add_spring_design_section(
                report, work / "spring", backend=cfg.backend, full=cfg.full
            ),
        )
    if cfg.prosthesis:
        from anklegait.report.sections.prosthesis import run_section as prosthesis_section

        result.results["prosthesis"] = _timed(
            result,
            "prosthesis simulation",
            lambda: prosthesis_section(
                report, seed=cfg.seed, quick=not cfg.full, model_dir=work / "models" / "model"
            ),
        )
    if cfg.hardware:
        from anklegait.report.sections.hardware import (
            DEMO_DURATION_S,
            DEMO_FAULT,
            hardware_section,
        )

        result.results["hardware"] = _timed(
            result,
            "hardware loop (simulated devices)",
            lambda: hardware_section(
                report,
                work / "hardware",
                seed=cfg.seed,
                model_dir=work / "models" / "model",
                duration_s=5.0 if cfg.tiny else DEMO_DURATION_S,
                fault="imu-silence@3" if cfg.tiny else DEMO_FAULT,
            ),
        )
    _finish(report, cfg, result)
    return result


def _finish(report: Report, cfg: DemoConfig, result: DemoResult) -> None:
    """The run section, the page, and its screenshot (when asked for and Chromium exists)."""
    from anklegait.report.sections.run import add_run_section

    add_run_section(report, result.timings_s, cfg.seed, cfg.full, cfg.backend, cfg.tiny)
    report.write()
    if cfg.screenshot:
        from anklegait.report.browser import screenshot

        shot = screenshot(result.index, cfg.out / "screenshot.png")
        if shot is not None:
            result.results["screenshot"] = str(shot)

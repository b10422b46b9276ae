"""The demo's orchestrator: the whole pipeline on the built-in defaults, written as an HTML
report.

Stages: synthetic cohort → real recordings (when present) → synthetic vs real → gait
recognition (train, evaluate, baselines, personalisation) → streaming runtime → board export
→ SEA spring design study → prosthesis simulation (spec sheet, the seed's field test,
stiffness sweep) → hardware loop. Each stage is one guarded, timed step: the stage module's
``run_<stage>(settings, ...)`` computes (``anklegait.demo.<stage>``), then its
``report.sections`` renderer adds the sections; this module only orders them.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from rich.console import Console

from anklegait.report import Report

if TYPE_CHECKING:
    from anklegait.data.dataset import Dataset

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
    """Run every enabled stage and write ``cfg.out/index.html``.

    Each stage is one timed step: its ``run_<stage>`` with the stage's settings for this run
    (``preset(full=cfg.full, tiny=cfg.tiny)``), then its renderer in ``report.sections``.
    The gait-recognition and streaming-runtime stages train networks: without torch (the
    ``train`` extra) they fail before any stage runs."""
    if cfg.models or cfg.runtime:
        from anklegait._extras import require_torch

        require_torch("anklegait demo (its gait-recognition and streaming-runtime stages)")
    from anklegait.demo import data
    from anklegait.report.sections import data as data_sec

    report = Report(cfg.out, title="anklegait demo report")
    result = DemoResult(index=cfg.out / "index.html")
    work = cfg.out / "work"
    seed, root, modes = cfg.seed, cfg.real_data, {"full": cfg.full, "tiny": cfg.tiny}
    model_dir = work / "models" / "model"

    def synthetic_cohort() -> Dataset:
        cohort = data.run_synthetic_cohort(
            data.CohortSettings.preset(**modes), seed, work / "synthetic"
        )
        data_sec.add_synthetic_cohort_section(report, cohort)
        return cohort.dataset

    def real_recordings() -> Dataset | None:
        imported = data.run_real_recordings(root, seed, work / "real")
        data_sec.add_real_recordings_section(report, root, imported)
        return None if imported is None else imported.dataset

    synth: Dataset = _timed(result, "synthetic cohort", synthetic_cohort)
    real: Dataset | None = _timed(result, "real recordings", real_recordings)
    if real is not None:

        def synthetic_vs_real() -> dict[str, Any]:
            val = data.run_synthetic_vs_real(real, synth)
            data_sec.add_synthetic_vs_real_section(report, val)
            return val.summary()

        result.results["synth_validation"] = _timed(result, "synthetic vs real", synthetic_vs_real)
    if cfg.models:
        from anklegait.demo.gait import GaitSettings, run_gait
        from anklegait.report.sections.models import add_gait_recognition_section

        def gait() -> dict[str, Any]:
            train = [synth] if real is None else [synth, real]
            settings = GaitSettings.preset(**modes, backend=cfg.backend)
            ev = run_gait(settings, train, real, work / "models", seed=seed)
            add_gait_recognition_section(report, ev)
            return ev.summary

        result.results["models"] = _timed(result, "gait recognition", gait)
    if cfg.runtime:
        from anklegait.demo.runtime import RuntimeSettings, run_runtime
        from anklegait.report.sections.runtime import add_runtime_section

        def runtime() -> dict[str, Any]:
            study = run_runtime(
                RuntimeSettings.preset(**modes), synth, real, work / "runtime", seed=seed
            )
            add_runtime_section(report, study)
            return study

        result.results["runtime"] = _timed(result, "streaming runtime", runtime)
    if cfg.export and cfg.runtime:
        from anklegait.demo.export import ExportSettings, run_export
        from anklegait.report.sections.runtime_export import (
            add_export_section,
            add_export_skipped_section,
        )

        def export() -> dict[str, Any]:
            model = work / "runtime" / "runtime_model.npz"
            check = real if real is not None else synth
            study = run_export(ExportSettings.preset(**modes), model, check, work / "export")
            if study is None:
                add_export_skipped_section(report, model)
                return {}
            add_export_section(report, study)
            return study

        result.results["export"] = _timed(result, "board export (M4F)", export)
    if cfg.spring:
        from anklegait.demo.spring import SpringSettings, run_spring
        from anklegait.report.sections.spring import add_spring_design_section

        def spring() -> Any:
            res = run_spring(SpringSettings.preset(**modes), work / "spring", cfg.backend)
            add_spring_design_section(report, res)
            return res.study

        result.results["spring"] = _timed(result, "spring design study", spring)
    if cfg.prosthesis:
        from anklegait.demo.prosthesis import ProsthesisSettings, run_prosthesis
        from anklegait.report.sections.prosthesis import add_prosthesis_sections

        def prosthesis() -> dict[str, Any]:
            res = run_prosthesis(ProsthesisSettings.preset(**modes), seed, model_dir)
            add_prosthesis_sections(report, res)
            return res.to_json()

        result.results["prosthesis"] = _timed(result, "prosthesis simulation", prosthesis)
    if cfg.hardware:
        from anklegait.demo.hardware import HardwareSettings, run_hardware
        from anklegait.report.sections.hardware import add_hardware_section

        def hardware() -> dict[str, Any]:
            res = run_hardware(HardwareSettings.preset(**modes), work / "hardware", seed, model_dir)
            add_hardware_section(report, res)
            return res.summary.to_json()

        result.results["hardware"] = _timed(result, "hardware loop (simulated devices)", hardware)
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

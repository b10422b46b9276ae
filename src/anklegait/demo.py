"""The main job: the whole pipeline on the built-in defaults, written as an HTML report.

Stages: synthetic cohort → real recordings (when present) → dataset sections →
gait recognition (train, evaluate, baselines, personalisation) → SEA spring design study.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from rich.console import Console

from anklegait.data.dataset import Dataset, write_dataset
from anklegait.data.summary import plot_phase, summarize, summary_rows
from anklegait.report import Report

console = Console(stderr=True)


@dataclass(frozen=True)
class DemoConfig:
    """What ``anklegait demo`` runs."""

    out: Path = Path("report")
    real_data: Path | None = Path("../shared/data/opensim")
    seed: int = 0
    full: bool = False
    models: bool = True
    spring: bool = True
    backend: str = "process"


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


def _dataset_section(report: Report, name: str, ds: Dataset, note: str) -> None:
    sec = report.section(f"Dataset: {name}")
    sec.text(note)
    sec.table(["quantity", "value"], summary_rows(summarize(ds)))
    png = f"data_{name.split()[0].lower()}_phase.png"
    plot_phase(ds, report.path(png), title=f"{name}: mean ± sd over strides per speed")
    sec.figure(png, f"{name}: shank and ankle signals against gait phase, one colour per speed")


def run_demo(cfg: DemoConfig) -> DemoResult:
    """Run every stage and write ``cfg.out/index.html``."""
    from anklegait.data.synth import synthesize_cohort

    report = Report(cfg.out, title="anklegait demo report")
    result = DemoResult(index=cfg.out / "index.html")
    work = cfg.out / "work"
    synth: Dataset = _timed(result, "synthetic cohort", lambda: synthesize_cohort(seed=cfg.seed))
    write_dataset(synth, work / "synthetic")
    _dataset_section(
        report,
        "synthetic cohort",
        synth,
        f"The embedded default: `anklegait data synth --seed {cfg.seed}` (10 subjects, the "
        "seed's 14 speeds plus speed ramps, 100 Hz). Written to work/synthetic.",
    )
    real = _import_real(cfg, result, report, work)
    if real is not None:
        from anklegait.data.synth.validate import validation_figures

        result.results["synth_validation"] = _timed(
            result, "synthetic vs real", lambda: validation_figures(real, synth, report)
        )
    if cfg.models:
        from anklegait.models.demo import run_demo as models_demo

        train = [synth] if real is None else [synth, real]
        result.results["models"] = _timed(
            result,
            "gait recognition",
            lambda: models_demo(
                report, train, real, work / "models", seed=cfg.seed, quick=not cfg.full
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
    sec = report.section("Run")
    sec.table(["stage", "wall time (s)"], list(result.timings_s.items()))
    sec.text(f"seed {cfg.seed}; full protocols: {cfg.full}; backend: {cfg.backend}")
    report.write()
    return result


def _import_real(cfg: DemoConfig, result: DemoResult, report: Report, work: Path) -> Dataset | None:
    root = cfg.real_data
    if root is None or not (root / "MANIFEST.tsv").exists():
        report.section("Dataset: real recordings").warning(
            f"No real recordings found at {root}; the report uses the synthetic cohort only."
        )
        return None
    from anklegait.data.opensim import import_manifest

    imported = _timed(result, "real recordings", lambda: import_manifest(root, seed=cfg.seed))
    write_dataset(imported.dataset, work / "real")
    _dataset_section(
        report,
        "real recordings",
        imported.dataset,
        f"Imported from {root} with `anklegait data import-opensim` "
        "(OpenSim IK + GRF; HamnerDelp2013 running, SchreiberMoissenet2019 walking).",
    )
    if imported.skipped:
        report.sections[-1].warning(
            "Skipped trials: " + "; ".join(f"{t}: {why}" for t, why in imported.skipped)
        )
    return imported.dataset

"""The last section of the demo report: how the run was made and how long each stage took."""

from __future__ import annotations

from collections.abc import Mapping

from anklegait.report.html import Report


def add_run_section(
    report: Report,
    timings_s: Mapping[str, float],
    seed: int,
    full: bool,
    backend: str,
    tiny: bool = False,
) -> None:
    """Add the stage wall times (s) and the run's settings."""
    sec = report.section("Run")
    sec.table(["stage", "wall time (s)"], list(timings_s.items()))
    sec.text(f"seed {seed}; full protocols: {full}; backend: {backend}")
    if tiny:
        sec.warning(
            "Tiny run (smoke test of every stage's code path): the networks trained for a "
            "couple of epochs, so their numbers mean nothing."
        )

"""Data speed: synthesis of the default cohort and import of the shared recordings.

1. ``synthesize_cohort()`` with the defaults (10 subjects, 14 speeds + ramps, 100 Hz), one
   BLAS thread; best of ``--repeats`` runs: labelled samples per second of wall time and of
   process CPU time (the target is >= 1 million per second per core).
2. When ``anklegait.data.opensim`` and ``../shared/data/opensim`` exist:
   ``import_manifest(root, engine="builtin")`` once, samples per second.

Run: ``python benchmarks/bench_data.py [--repeats N]``; writes
benchmarks/results/bench_data.json and prints a table.
"""

from __future__ import annotations

import argparse
import json
import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")

import platform
import time
from pathlib import Path
from typing import Any

from rich.console import Console
from rich.table import Table

from anklegait.data.synth import synthesize_cohort

RESULTS = Path(__file__).resolve().parent / "results" / "bench_data.json"
SHARED = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "opensim"
TARGET_PER_CORE = 1.0e6


def bench_synthesis(repeats: int) -> dict[str, Any]:
    """Best-of-``repeats`` wall and CPU time of the default cohort."""
    synthesize_cohort(n_subjects=1, seed=0)  # warm-up: imports, template load
    walls, cpus, n = [], [], 0
    for i in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        ds = synthesize_cohort(seed=i)
        walls.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
        n = len(ds.frame)
    wall, cpu = min(walls), min(cpus)
    return {
        "samples": n,
        "wall_s": wall,
        "cpu_s": cpu,
        "samples_per_s_wall": n / wall,
        "samples_per_s_cpu": n / cpu,
        "target_per_core": TARGET_PER_CORE,
        "meets_target_cpu": n / cpu >= TARGET_PER_CORE,
        "repeats": repeats,
        "all_wall_s": walls,
    }


def bench_import() -> dict[str, Any]:
    """One built-in-engine import of the shared recordings, or why it was skipped."""
    if not (SHARED / "MANIFEST.tsv").exists():
        return {"skipped": f"no shared recordings at {SHARED}"}
    try:
        from anklegait.data.opensim import import_manifest
    except ImportError as exc:
        return {"skipped": f"anklegait.data.opensim not importable ({exc})"}
    t0, c0 = time.perf_counter(), time.process_time()
    result = import_manifest(SHARED, engine="builtin")
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    n = len(result.dataset.frame)
    return {
        "samples": n,
        "trials": int(result.dataset.frame.groupby(["subject", "trial"]).ngroups),
        "wall_s": wall,
        "cpu_s": cpu,
        "samples_per_s_wall": n / wall,
        "samples_per_s_cpu": n / cpu,
    }


def main() -> None:
    """Run the benchmarks, print a table, write the JSON."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    out: dict[str, Any] = {
        "machine": {
            "python": platform.python_version(),
            "cpus": os.cpu_count(),
            "load_avg_1min": os.getloadavg()[0],
        },
        "synthesis": bench_synthesis(args.repeats),
        "import_builtin": bench_import(),
    }
    out["machine"]["load_avg_1min_after"] = os.getloadavg()[0]
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(json.dumps(out, indent=2))
    table = Table(title="data benchmarks (one BLAS thread)")
    for col in ("task", "samples", "wall (s)", "CPU (s)", "samples/s wall", "samples/s CPU"):
        table.add_column(col)
    for name, res in (("synthesis (default cohort)", out["synthesis"]),
                      ("import (builtin engine)", out["import_builtin"])):  # fmt: skip
        if "skipped" in res:
            table.add_row(name, "-", "-", "-", "-", res["skipped"])
            continue
        table.add_row(
            name, str(res["samples"]), f"{res['wall_s']:.3f}", f"{res['cpu_s']:.3f}",
            f"{res['samples_per_s_wall']:,.0f}", f"{res['samples_per_s_cpu']:,.0f}",
        )  # fmt: skip
    console = Console()
    console.print(table)
    syn = out["synthesis"]
    console.print(
        f"synthesis target >= {TARGET_PER_CORE:,.0f} samples/s per core: "
        f"{'met' if syn['meets_target_cpu'] else 'NOT met'} "
        f"({syn['samples_per_s_cpu']:,.0f}/s CPU); load average {out['machine']}"
    )
    console.print(f"wrote {RESULTS}")


if __name__ == "__main__":
    main()

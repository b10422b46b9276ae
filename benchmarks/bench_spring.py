"""Benchmark: one spring evaluation at the default (converged) mesh, and the whole study.

Targets: one evaluation (mesh + solve + post-process) < 3 s; the whole study (single factor +
L16 + confirmation) < 5 min on 2 cores. Writes benchmarks/results/bench_spring.json.

    .venv/bin/python benchmarks/bench_spring.py [--skip-study] [--repeats 3]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import time
from pathlib import Path

from anklegait.parallel import default_workers
from anklegait.spring.params import CONTROL
from anklegait.spring.solve import DEFAULT_MESH_MM, evaluate
from anklegait.spring.study import StudySettings, run_study

RESULTS = Path(__file__).resolve().parent / "results" / "bench_spring.json"
TARGET_EVAL_S = 3.0
TARGET_STUDY_S = 300.0


def bench_evaluation(repeats: int) -> dict[str, float]:
    """Median wall time of ``evaluate(CONTROL)`` and its parts."""
    evaluate(CONTROL, DEFAULT_MESH_MM)  # warm imports and caches
    runs = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        r = evaluate(CONTROL, DEFAULT_MESH_MM).result
        runs.append((time.perf_counter() - t0, r))
    wall = statistics.median(t for t, _ in runs)
    r = runs[-1][1]
    return {
        "mesh_mm": DEFAULT_MESH_MM,
        "dofs": r.dofs,
        "elements": r.elements,
        "seconds_median": wall,
        "mesh_seconds": r.mesh_seconds,
        "solve_seconds": r.solve_seconds,
        "stiffness_nm_per_deg": r.stiffness_nm_per_deg,
        "max_von_mises_mpa": r.max_von_mises_mpa,
        "target_seconds": TARGET_EVAL_S,
        "meets_target": wall < TARGET_EVAL_S,
    }


def bench_study() -> dict[str, float]:
    """Wall time of the whole study on the process backend."""
    t0 = time.perf_counter()
    res = run_study(StudySettings(backend="process"))
    wall = time.perf_counter() - t0
    n = len(res["designs"])
    return {
        "designs": n,
        "seconds": wall,
        "seconds_per_design_wall": wall / n,
        "mean_dofs": statistics.mean(d["dofs"] for d in res["designs"]),
        "workers": default_workers(),
        "chosen_stiffness_nm_per_deg": res["chosen"]["stiffness_nm_per_deg"],
        "chosen_max_von_mises_mpa": res["chosen"]["max_von_mises_mpa"],
        "target_seconds": TARGET_STUDY_S,
        "meets_target": wall < TARGET_STUDY_S,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--skip-study", action="store_true")
    args = parser.parse_args()
    out: dict[str, object] = {
        "machine": platform.processor() or platform.machine(),
        "cpus": os.cpu_count(),
        "evaluation": bench_evaluation(args.repeats),
    }
    if not args.skip_study:
        out["study"] = bench_study()
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(json.dumps(out, indent=2), encoding="utf-8")
    ev = out["evaluation"]
    assert isinstance(ev, dict)
    print(f"{'case':<28}{'DOFs':>9}{'seconds':>10}{'target':>9}{'ok':>5}")
    print(
        f"{'one evaluation (median)':<28}{ev['dofs']:>9}{ev['seconds_median']:>10.2f}"
        f"{TARGET_EVAL_S:>9.0f}{'yes' if ev['meets_target'] else 'NO':>5}"
    )
    print(f"{'  mesh / solve+post':<28}{'':>9}{ev['mesh_seconds']:>5.2f}/{ev['solve_seconds']:.2f}")
    if "study" in out:
        st = out["study"]
        assert isinstance(st, dict)
        print(
            f"{'whole study':<28}{int(st['mean_dofs']):>9}{st['seconds']:>10.1f}"
            f"{TARGET_STUDY_S:>9.0f}{'yes' if st['meets_target'] else 'NO':>5}"
        )
        print(
            f"{'  per design (wall, ' + str(st['workers']) + ' workers)':<28}{'':>9}"
            f"{st['seconds_per_design_wall']:>10.2f}  ({st['designs']} designs)"
        )
    print(f"wrote {RESULTS}")


if __name__ == "__main__":
    main()

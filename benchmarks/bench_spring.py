"""Benchmark: one evaluation of each spring family at its converged mesh, side by side, and
the demo's reduced study.

Targets: one evaluation (mesh + solve + post-process) <= 3 s, as the study evaluates it (a
spiral on one cyclic-symmetric sector; the whole spring beside it for the ratio); the demo's
reduced study (the demo's spring stage) <= 90 s on 2 cores.
Writes benchmarks/results/bench_spring.json.

    PYTHONPATH=src .venv/bin/python benchmarks/bench_spring.py [--skip-study] [--repeats 3]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import time
from pathlib import Path

import numpy as np

from anklegait.parallel import default_workers
from anklegait.spring.families import KNOWN_SPIRAL_START, SPIRAL, design_mesh_mm
from anklegait.spring.params import CONTROL
from anklegait.spring.search import unit_to_design
from anklegait.spring.settings import FeasibilitySettings
from anklegait.spring.solve import DEFAULT_MESH_MM, Design, evaluate
from anklegait.spring.spiral import SPIRAL_EXAMPLE
from anklegait.spring.study import run_study

RESULTS = Path(__file__).resolve().parent / "results" / "bench_spring.json"
TARGET_EVAL_S = 3.0
TARGET_STUDY_S = 90.0
#: Converged mesh of the spiral family: the verification mesh (0.35 mm, at most width / 3).
SPIRAL_MESH_MM = design_mesh_mm(SPIRAL_EXAMPLE, 0.35, 3.0)
#: The study's chosen design (the demo's start point, at one 5.55 mm plate) and its
#: verification mesh (0.35 mm, at most the narrowest width / 3).
CHOSEN = unit_to_design(KNOWN_SPIRAL_START, FeasibilitySettings(family=SPIRAL)).with_(
    thickness_mm=5.55
)
CHOSEN_MESH_MM = design_mesh_mm(CHOSEN, 0.35, 3.0)


def bench_evaluation(
    p: Design, mesh_mm: float, repeats: int, sector: bool = True
) -> dict[str, float]:
    """Median wall time of ``evaluate(p)`` and its parts (``sector``: as the study and the
    search evaluate a spiral, on one cyclic-symmetric sector; False: the whole spring)."""
    evaluate(p, mesh_mm, sector=sector)  # warm imports and caches
    runs = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        r = evaluate(p, mesh_mm, sector=sector).result
        runs.append((time.perf_counter() - t0, r))
    wall = statistics.median(t for t, _ in runs)
    r = runs[-1][1]
    return {
        "family": p.family,
        "sector": sector and p.family == "spiral",
        "mesh_mm": mesh_mm,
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


def bench_parts(p: Design, mesh_mm: float) -> dict[str, float]:
    """Where one sector evaluation's time goes: gmsh meshing, assembly (the vectorised
    assembly beside scikit-fem's form loop, side by side), the sparse LU, post-processing."""
    import skfem
    from skfem.helpers import ddot, sym_grad, trace

    from anklegait.spring.material import MARAGING_300 as M
    from anklegait.spring.mesh import mesh_design
    from anklegait.spring.solve import _solve_spd, cyclic_map, elasticity_matrix, solve_mesh

    t0 = time.perf_counter()
    sm = mesh_design(p, mesh_mm, sector=True)
    t_mesh = time.perf_counter() - t0
    basis = skfem.CellBasis(sm.mesh, skfem.ElementVector(skfem.ElementTriP2()), intorder=4)
    t0 = time.perf_counter()
    K = elasticity_matrix(basis, M)
    t_ours = time.perf_counter() - t0
    lam, mu = M.lame_plane_stress_mpa, M.shear_mpa

    @skfem.BilinearForm
    def form(u, v, _):  # type: ignore[no-untyped-def]
        eu = sym_grad(u)
        return lam * trace(eu) * trace(sym_grad(v)) + 2.0 * mu * ddot(eu, sym_grad(v))

    t0 = time.perf_counter()
    K_ref = form.assemble(basis)
    t_form = time.perf_counter() - t0
    f = np.zeros(K.shape[0])
    f[basis.nodal_dofs[0, -1]] = 1.0
    fixed = basis.get_dofs(sm.fixed_facets).all()
    T, kept = cyclic_map(sm, basis)
    t0 = time.perf_counter()
    _solve_spd((T.T @ K @ T).tocsr(), T.T @ f, np.flatnonzero(np.isin(kept, fixed)))
    t_lu = time.perf_counter() - t0
    t0 = time.perf_counter()
    res = solve_mesh(sm, p.thickness_mm).result
    t_total = time.perf_counter() - t0
    return {
        "mesh_mm": mesh_mm,
        "dofs": res.dofs,
        "mesh_seconds": t_mesh,
        "assembly_seconds": t_ours,
        "assembly_skfem_form_seconds": t_form,
        "assembly_speedup": t_form / t_ours,
        "assembly_max_abs_diff_rel": float(abs(K - K_ref).max() / abs(K_ref).max()),
        "lu_seconds": t_lu,
        "solve_mesh_seconds": t_total,
        "post_and_basis_seconds": t_total - t_ours - t_lu,
    }


def bench_study() -> dict[str, float]:
    """Wall time of the demo's reduced study on the process backend."""
    from anklegait.demo.spring import SpringSettings

    t0 = time.perf_counter()
    res = run_study(SpringSettings().study_settings("process"))
    wall = time.perf_counter() - t0
    n = len(res.designs)
    return {
        "designs": n,
        "seconds": wall,
        "seconds_per_design_wall": wall / n,
        "mean_dofs": statistics.mean(d["dofs"] for d in res.designs),
        "workers": default_workers(),
        "chosen": res.chosen,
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
        "evaluation": bench_evaluation(CONTROL, DEFAULT_MESH_MM, args.repeats),
        "evaluation_spiral": bench_evaluation(SPIRAL_EXAMPLE, SPIRAL_MESH_MM, args.repeats),
        "evaluation_chosen": bench_evaluation(CHOSEN, CHOSEN_MESH_MM, args.repeats),
        "evaluation_chosen_whole": bench_evaluation(
            CHOSEN, CHOSEN_MESH_MM, args.repeats, sector=False
        ),
        "parts_chosen": bench_parts(CHOSEN, CHOSEN_MESH_MM),
        "load_average_1min": os.getloadavg()[0],
    }
    if not args.skip_study:
        out["study"] = bench_study()
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(json.dumps(out, indent=2), encoding="utf-8")
    print(f"{'case':<28}{'DOFs':>9}{'seconds':>10}{'target':>9}{'ok':>5}")
    for key in ("evaluation", "evaluation_spiral", "evaluation_chosen", "evaluation_chosen_whole"):
        ev = out[key]
        assert isinstance(ev, dict)
        name = f"one {ev['family']} eval ({ev['mesh_mm']:.2f} mm{', 1/n' if ev['sector'] else ''})"
        print(
            f"{name:<28}{ev['dofs']:>9}{ev['seconds_median']:>10.2f}"
            f"{TARGET_EVAL_S:>9.0f}{'yes' if ev['meets_target'] else 'NO':>5}"
        )
        print(f"{'  mesh / solve+post':<37}{ev['mesh_seconds']:>5.2f}/{ev['solve_seconds']:.2f}")
    sec, whole = out["evaluation_chosen"], out["evaluation_chosen_whole"]
    assert isinstance(sec, dict) and isinstance(whole, dict)
    out["sector_speedup"] = whole["seconds_median"] / sec["seconds_median"]
    print(
        f"chosen design, whole spring / sector: {out['sector_speedup']:.2f}x time; stiffness "
        f"{sec['stiffness_nm_per_deg'] / whole['stiffness_nm_per_deg'] - 1:+.1e}, peak stress "
        f"{sec['max_von_mises_mpa'] / whole['max_von_mises_mpa'] - 1:+.1e} (relative)"
    )
    RESULTS.write_text(json.dumps(out, indent=2), encoding="utf-8")
    parts = out["parts_chosen"]
    assert isinstance(parts, dict)
    print(
        "chosen design parts (s): mesh {mesh_seconds:.2f}, assembly {assembly_seconds:.2f} "
        "(scikit-fem form loop {assembly_skfem_form_seconds:.2f}, {assembly_speedup:.1f}x), "
        "LU {lu_seconds:.2f}, post+bases {post_and_basis_seconds:.2f}".format(**parts)
    )
    print(f"load average (1 min) at the end: {out['load_average_1min']:.2f}")
    if "study" in out:
        st = out["study"]
        assert isinstance(st, dict)
        print(
            f"{'demo reduced study':<28}{int(st['mean_dofs']):>9}{st['seconds']:>10.1f}"
            f"{TARGET_STUDY_S:>9.0f}{'yes' if st['meets_target'] else 'NO':>5}"
        )
        print(
            f"{'  per design (wall, ' + str(st['workers']) + ' workers)':<28}{'':>9}"
            f"{st['seconds_per_design_wall']:>10.2f}  ({st['designs']} designs)"
        )
    print(f"wrote {RESULTS}")


if __name__ == "__main__":
    main()

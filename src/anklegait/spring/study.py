"""The seed's design study: single-factor sweeps, statistics, a Taguchi L16 array, the stack
count and a fatigue check. Designs are evaluated with ``parallel_map`` (process or Ray)."""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy import stats

from anklegait.parallel import parallel_map
from anklegait.spring.material import MARAGING_300, Material
from anklegait.spring.params import (
    CONTROL,
    SEED_MAX_VON_MISES_MPA,
    SEED_STIFFNESS_NM_PER_DEG,
    SEED_TABLE3,
    SpringParams,
)
from anklegait.spring.solve import DEFAULT_MESH_MM, DEFAULT_TORQUE_NM, evaluate_job

FACTORS = ("r_outer_mm", "t_inner_mm", "l_mm", "d_mm")
FACTOR_LABELS = {"r_outer_mm": "R_outer", "t_inner_mm": "T_inner", "l_mm": "L", "d_mm": "d"}
#: Single-factor levels (mm) around the control design (4, 1, 9, 1.5). R_outer stops at 4.5
#: because at 4.75 the roots would be shorter than two fillets in the 11.5 mm window.
SINGLE_FACTOR_LEVELS: dict[str, tuple[float, ...]] = {
    "r_outer_mm": (3.25, 3.5, 3.75, 4.0, 4.25, 4.5),
    "t_inner_mm": (0.6, 0.8, 1.0, 1.2, 1.4),
    "l_mm": (7.0, 8.0, 9.0, 10.0, 11.0),
    "d_mm": (1.0, 1.25, 1.5, 1.75, 2.0),
}
#: Four levels per factor for the L16 orthogonal array.
OA_LEVELS: dict[str, tuple[float, ...]] = {
    "r_outer_mm": (3.25, 3.5, 3.75, 4.0),
    "t_inner_mm": (0.8, 1.0, 1.2, 1.4),
    "l_mm": (8.0, 9.0, 10.0, 11.0),
    "d_mm": (1.25, 1.5, 1.75, 2.0),
}
TARGET_STIFFNESS_NM_PER_DEG = SEED_STIFFNESS_NM_PER_DEG
TARGET_TOTAL_NM_PER_DEG = 20.0
#: Relative stiffness window around the target for the orthogonal-array choice.
TARGET_TOLERANCE = 0.03
FATIGUE_CYCLES = 1e7

# GF(4) = {0, 1, 2=x, 3=x+1} with x² = x + 1: addition is XOR; multiplication table below.
_GF4_MUL = np.array([[0, 0, 0, 0], [0, 1, 2, 3], [0, 2, 3, 1], [0, 3, 1, 2]])


def taguchi_l16() -> np.ndarray:
    """The L16(4⁵) orthogonal array (levels 0..3): columns a, b, a+b, a+2b, a+3b over GF(4)."""
    rows = []
    for a, b in itertools.product(range(4), range(4)):
        rows.append([a, b] + [a ^ int(_GF4_MUL[c, b]) for c in (1, 2, 3)])
    return np.array(rows, dtype=int)


@dataclass
class StudySettings:
    """How designs are evaluated."""

    base: SpringParams = CONTROL
    mesh_mm: float = DEFAULT_MESH_MM
    torque_nm: float = DEFAULT_TORQUE_NM
    backend: str = "process"
    workers: int | None = None
    ray_address: str | None = None
    single_levels: dict[str, tuple[float, ...]] = field(
        default_factory=lambda: dict(SINGLE_FACTOR_LEVELS)
    )
    oa_levels: dict[str, tuple[float, ...]] = field(default_factory=lambda: dict(OA_LEVELS))


def _evaluate_all(designs: Sequence[SpringParams], s: StudySettings) -> list[dict[str, Any]]:
    """Evaluate distinct designs once each (in parallel), returning rows in input order."""
    unique: dict[tuple[Any, ...], SpringParams] = {}
    for p in designs:
        unique.setdefault(tuple(p.to_dict().values()), p.validate())
    jobs = [
        {"params": p.to_dict(), "mesh_mm": s.mesh_mm, "torque_nm": s.torque_nm}
        for p in unique.values()
    ]
    rows = parallel_map(
        evaluate_job, jobs, backend=s.backend, workers=s.workers, ray_address=s.ray_address
    )
    by_key = {tuple(r["params"].values()): r for r in rows}
    return [by_key[tuple(p.to_dict().values())] for p in designs]


def single_factor_designs(s: StudySettings) -> list[tuple[str, float, SpringParams]]:
    """(factor, level, design) for every single-factor run."""
    return [
        (f, lv, s.base.with_(**{f: lv})) for f, levels in s.single_levels.items() for lv in levels
    ]


def factor_statistics(rows: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per factor: Shapiro–Wilk on each response, Pearson r for stiffness, Spearman ρ for stress."""
    out = []
    for f in FACTORS:
        sel = [r for r in rows if r["factor"] == f]
        x = np.array([r["level"] for r in sel])
        k = np.array([r["stiffness_nm_per_deg"] for r in sel])
        s = np.array([r["max_von_mises_mpa"] for r in sel])
        pear = stats.pearsonr(x, k)
        spear = stats.spearmanr(x, s)
        out.append(
            {
                "factor": FACTOR_LABELS[f],
                "n": len(sel),
                "shapiro_stiffness_p": float(stats.shapiro(k).pvalue),
                "shapiro_stress_p": float(stats.shapiro(s).pvalue),
                "pearson_r_stiffness": float(pear.statistic),
                "pearson_p_stiffness": float(pear.pvalue),
                "spearman_rho_stress": float(spear.statistic),
                "spearman_p_stress": float(spear.pvalue),
            }
        )
    return out


def _main_effects(codes: np.ndarray, y: np.ndarray) -> tuple[float, np.ndarray]:
    """Grand mean and per-(factor, level) deviations of an additive model on an OA."""
    mean = float(y.mean())
    eff = np.array([[y[codes[:, j] == lv].mean() - mean for lv in range(4)] for j in range(4)])
    return mean, eff


def choose_from_array(
    codes: np.ndarray,
    stiffness: np.ndarray,
    stress: np.ndarray,
    target: float = TARGET_STIFFNESS_NM_PER_DEG,
    tolerance: float = TARGET_TOLERANCE,
) -> dict[str, Any]:
    """Additive (Taguchi main-effect) models of stiffness and log stress; the level set whose
    predicted stiffness is within ``tolerance`` of ``target`` with the lowest predicted stress
    (or, if none is, the one nearest the target)."""
    k0, k_eff = _main_effects(codes, stiffness)
    s0, s_eff = _main_effects(codes, np.log(stress))
    best: tuple[float, ...] | None = None
    best_combo: tuple[int, ...] = (0, 0, 0, 0)
    for combo in itertools.product(range(4), repeat=4):
        k = k0 + sum(k_eff[j, c] for j, c in enumerate(combo))
        s = s0 + sum(s_eff[j, c] for j, c in enumerate(combo))
        miss = abs(k / target - 1.0)
        key = (0.0, s) if miss <= tolerance else (1.0, miss)
        if best is None or key < best:
            best, best_combo = key, combo
    k_pred = k0 + sum(k_eff[j, c] for j, c in enumerate(best_combo))
    s_pred = math.exp(s0 + sum(s_eff[j, c] for j, c in enumerate(best_combo)))
    return {
        "levels": list(best_combo),
        "predicted_stiffness_nm_per_deg": float(k_pred),
        "predicted_max_von_mises_mpa": float(s_pred),
        "within_tolerance": bool(best is not None and best[0] == 0.0),
        "stiffness_effects": k_eff.tolist(),
        "log_stress_effects": s_eff.tolist(),
    }


def stack_count(
    stiffness_nm_per_deg: float, total: float = TARGET_TOTAL_NM_PER_DEG
) -> dict[str, Any]:
    """Springs stacked axially act in parallel: n = round(total / k) (at least 1)."""
    n = max(1, round(total / stiffness_nm_per_deg))
    return {"springs": n, "total_nm_per_deg": n * stiffness_nm_per_deg, "target_nm_per_deg": total}


def fatigue_check(max_stress_mpa: float, material: Material = MARAGING_300) -> dict[str, Any]:
    """Goodman check for 10⁷ cycles of pulsating (0 → peak) torque, plus the fully reversed
    (±peak) endurance check. No surface, size or reliability factors (optimistic)."""
    se, su = material.endurance_mpa, material.ultimate_mpa
    amp = mean = max_stress_mpa / 2.0
    goodman = 1.0 / (amp / se + mean / su)
    allowable = 2.0 * se * su / (se + su)
    return {
        "cycles": FATIGUE_CYCLES,
        "endurance_mpa": se,
        "ultimate_mpa": su,
        "max_stress_mpa": max_stress_mpa,
        "goodman_factor_pulsating": goodman,
        "safe_pulsating": bool(goodman >= 1.0),
        "reversed_factor": se / max_stress_mpa,
        "safe_reversed": bool(max_stress_mpa <= se),
        "allowable_peak_pulsating_mpa": allowable,
    }


def fatigue_verdict(f: dict[str, Any], label: str) -> str:
    """One plain sentence on the 10⁷-cycle verdict."""
    ok_p = "safe" if f["safe_pulsating"] else "NOT safe"
    ok_r = "safe" if f["safe_reversed"] else "NOT safe"
    return (
        f"{label}: a peak von Mises stress of {f['max_stress_mpa']:.0f} MPa is {ok_p} for "
        f"10^7 cycles of 0-to-peak torque (Goodman factor {f['goodman_factor_pulsating']:.2f}; "
        f"allowable peak {f['allowable_peak_pulsating_mpa']:.0f} MPa) and {ok_r} for fully "
        f"reversed torque (endurance limit {f['endurance_mpa']:.0f} MPa, factor "
        f"{f['reversed_factor']:.2f})."
    )


def _metrics(r: dict[str, Any]) -> dict[str, Any]:
    keys = ("stiffness_nm_per_deg", "max_von_mises_mpa", "safety_factor", "dofs", "seconds")
    return {k: r[k] for k in keys} | {"max_von_mises_xy_mm": r["max_von_mises_xy_mm"]}


def run_study(
    s: StudySettings | None = None, progress: Callable[[str], None] | None = None
) -> dict[str, Any]:
    """The whole study as a JSON-ready dict (``chosen`` holds the confirmed choice)."""
    s = s or StudySettings()
    say = progress or (lambda _msg: None)
    t0 = time.perf_counter()
    sf = single_factor_designs(s)
    oa = taguchi_l16()[:, :4]
    oa_designs = [
        s.base.with_(**{f: s.oa_levels[f][row[j]] for j, f in enumerate(FACTORS)}) for row in oa
    ]
    say(f"evaluating {len(sf)} single-factor and {len(oa_designs)} orthogonal-array runs")
    rows = _evaluate_all([p for _, _, p in sf] + oa_designs + [SEED_TABLE3], s)
    sf_rows = [
        {"factor": f, "level": lv, **_metrics(r)} for (f, lv, _), r in zip(sf, rows, strict=False)
    ]
    oa_rows = [
        {"levels": [int(c) for c in code], "params": r["params"], **_metrics(r)}
        for code, r in zip(oa, rows[len(sf) : len(sf) + len(oa)], strict=True)
    ]
    choice = choose_from_array(
        oa,
        np.array([r["stiffness_nm_per_deg"] for r in oa_rows]),
        np.array([r["max_von_mises_mpa"] for r in oa_rows]),
    )
    chosen_p = s.base.with_(
        **{f: s.oa_levels[f][lv] for f, lv in zip(FACTORS, choice["levels"], strict=True)}
    )
    say("confirming the chosen design")
    (confirm,) = _evaluate_all([chosen_p], StudySettings(**{**s.__dict__, "backend": "serial"}))
    seed_row = rows[-1]
    chosen = {"params": chosen_p.to_dict(), **_metrics(confirm), "prediction": choice}
    return {
        "settings": {
            "mesh_mm": s.mesh_mm,
            "torque_nm": s.torque_nm,
            "backend": s.backend,
            "base": s.base.to_dict(),
            "single_factor_levels": s.single_levels,
            "oa_levels": s.oa_levels,
        },
        "single_factor": sf_rows,
        "statistics": factor_statistics(sf_rows),
        "orthogonal_array": {"array": "L16(4^5), first four columns", "runs": oa_rows},
        "chosen": chosen,
        "stack": stack_count(confirm["stiffness_nm_per_deg"]),
        "fatigue": {
            "chosen": fatigue_check(confirm["max_von_mises_mpa"])
            | _torque_limits(confirm["max_von_mises_mpa"], s.torque_nm),
            "seed_table3_reported": fatigue_check(SEED_MAX_VON_MISES_MPA),
        },
        "seed_table3": {
            "reported": {
                "stiffness_nm_per_deg": SEED_STIFFNESS_NM_PER_DEG,
                "max_von_mises_mpa": SEED_MAX_VON_MISES_MPA,
            },
            "our_model": {"params": SEED_TABLE3.to_dict(), **_metrics(seed_row)},
        },
        "designs": [{"params": r["params"], **_metrics(r)} for r in _unique_rows([*rows, confirm])],
        "seconds": time.perf_counter() - t0,
    }


def _torque_limits(
    max_stress_mpa: float, torque_nm: float, material: Material = MARAGING_300
) -> dict[str, float]:
    """Per-spring torques (linear scaling) at first yield and at the 10⁷-cycle Goodman limit."""
    pulsating = fatigue_check(max_stress_mpa, material)["allowable_peak_pulsating_mpa"]
    return {
        "yield_torque_nm": torque_nm * material.yield_mpa / max_stress_mpa,
        "infinite_life_torque_nm": torque_nm * pulsating / max_stress_mpa,
    }


def _unique_rows(rows: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    seen: dict[tuple[Any, ...], dict[str, Any]] = {}
    for r in rows:
        seen.setdefault(tuple(r["params"].values()), r)
    return list(seen.values())

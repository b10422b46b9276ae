"""The demo's gait-recognition evaluation: with real data, quick mode scores our network under
the strict protocol only and draws its figures from the strict folds."""

from __future__ import annotations

from pathlib import Path

from anklegait.data.synth import synthesize_cohort
from anklegait.demo import TINY_OURS, TINY_PAPER
from anklegait.evaluation.protocol import STRICT, evaluate_gait_recognition
from tests.models.models_toydata import stand_in_real


def test_quick_mode_with_real_data_is_strict_only(tmp_path: Path) -> None:
    real = stand_in_real(2)
    synth = synthesize_cohort(n_subjects=2, speeds_mps=(1.2, 3.0), ramps=False, seed=1)
    ev = evaluate_gait_recognition(
        [synth, real],
        real,
        tmp_path,
        quick=True,
        backend="serial",
        ours_params=TINY_OURS,
        paper_params=TINY_PAPER,
    )
    assert ev.ours is None and "ours (default)" not in ev.results
    assert STRICT in ev.results and "paper network" in ev.results
    assert ev.summary["protocol"]["folds"] == 2  # one per stand-in real subject
    assert ev.summary["targets_protocol"].startswith("strict")
    # the figures' predictions: every held-out real row, labels and pred_* columns
    assert set(ev.predictions["subject"].astype(str)) == {str(s) for s in real.subjects}
    assert {"phase_pct", "pred_phase_pct", "pred_ankle_angle_deg"} <= set(ev.predictions)
    assert set(ev.summary["stage_wall_s"]) == {
        "ours, strict (template re-fitted per fold)",
        "paper network",
        "baselines and oracle",
        "default model (all data)",
    }
    assert (tmp_path / "models_demo.json").exists()

"""The shipped model (``--model default``): complete, sealed, small, and it estimates gait."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from anklegait.data.synth import synthesize_cohort
from anklegait.models.checksums import verify
from anklegait.models.pretrained import DEFAULT_MODEL, default_model_dir, resolve_model
from anklegait.runtime.filter import HORIZON_S, JITTER_SCALE, MIN_GAIN, FilterParams
from anklegait.runtime.replay import replay
from anklegait.runtime.spec import load_runtime_model

FOLDER_FILES = (
    "model.json",
    "weights.safetensors",
    "normalization.json",
    "history.json",
    "provenance.json",
    "post_filter.json",
    "normative.json",
    "training.json",
    "checksums.json",
)


def test_folder_complete_sealed_and_small() -> None:
    d = default_model_dir()
    assert sorted(p.name for p in d.iterdir()) == sorted(FOLDER_FILES)
    verify(d)  # raises on any changed file
    assert sum(p.stat().st_size for p in d.iterdir()) <= 1024 * 1024


def test_provenance_names_seed_data_and_commands() -> None:
    d = default_model_dir()
    record = json.loads((d / "training.json").read_text())
    assert record["seed"] == 0
    assert any(c.startswith("anklegait train --data SYN --data REAL") for c in record["commands"])
    assert len(record["recordings_manifest_sha256"]) == 64
    sources = json.loads((d / "provenance.json").read_text())["sources"]
    assert sources == ["HamnerDelp2013", "SchreiberMoissenet2019", "synthetic"]
    meta = json.loads((d / "model.json").read_text())
    assert meta["config"]["arch"] == "ours" and meta["config"]["width"] == 192


def test_resolve_prefers_a_users_own_folder(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    assert resolve_model(DEFAULT_MODEL) == default_model_dir()
    assert resolve_model("elsewhere/model") == Path("elsewhere/model")
    monkeypatch.chdir(tmp_path)
    (tmp_path / DEFAULT_MODEL).mkdir()
    assert resolve_model(DEFAULT_MODEL) == Path(DEFAULT_MODEL)


def test_carries_todays_post_filter() -> None:
    """Fitted with the package's current filter defaults (rebuild the model when they move:
    ``python scripts/train_default_model.py``)."""
    rm = load_runtime_model(DEFAULT_MODEL)
    assert rm.post_filter is not None
    p = FilterParams.from_dict(rm.post_filter)
    assert p.jitter_scale == JITTER_SCALE and p.min_gain == MIN_GAIN
    assert p.horizon_s == HORIZON_S


def test_carries_the_normative_table_of_its_training_data() -> None:
    """``normative.json`` as ``anklegait train`` writes it (added with ``anklegait normative
    --model MODEL --data SYN --data REAL`` from the folder the rebuild script trains in):
    50 phase bins x 0.1 m/s levels of the synthetic cohort and the 13 shared people."""
    rm = load_runtime_model(DEFAULT_MODEL)
    table = rm.normative
    assert table is not None and (table.n_bins, table.n_levels) == (50, 48)
    prov = table.provenance
    assert prov["data"] == ["SYN", "REAL"] and prov["n_phase_bins"] == 50
    assert prov["sources"] == ["HamnerDelp2013", "SchreiberMoissenet2019", "synthetic"]
    assert table.speed_levels_mps[0] == pytest.approx(0.3)
    assert table.speed_levels_mps[-1] == pytest.approx(5.0)


def test_estimates_unseen_synthetic_people() -> None:
    """Two synthetic people of another seed than the training cohort's, walking and running,
    through the streaming runtime with the stored post-filter, after 3 s: a regression on
    fixed seeds (the measured values beside the limits)."""
    ds = synthesize_cohort(n_subjects=2, speeds_mps=(1.2, 3.5), ramps=False, seed=11)
    rm = load_runtime_model(DEFAULT_MODEL)
    assert rm.post_filter is not None
    res = replay(rm, ds, post_filter=FilterParams.from_dict(rm.post_filter))
    f = ds.frame
    late = f.groupby(["subject", "trial"], observed=True)["time_s"].transform(
        lambda t: t > t.min() + 3.0
    ) & f["stride_valid"].astype(bool)
    err = (res.pred["phase_pct"] - f["phase_pct"] + 50.0) % 100.0 - 50.0
    phase_rmse = float(np.sqrt(np.mean(err[late] ** 2)))
    speed_rmse = float(np.sqrt(np.mean((res.pred["speed_mps"] - f["speed_mps"])[late] ** 2)))
    assert phase_rmse < PHASE_LIMIT, f"phase RMSE {phase_rmse:.3f} %"
    assert speed_rmse < SPEED_LIMIT, f"speed RMSE {speed_rmse:.3f} m/s"


#: Measured 2026-12-22 with the shipped model: phase 1.81 %, speed 0.185 m/s (the paper's
#: targets are 5 % and 0.2 m/s); the limits leave room for other CPUs' float rounding.
PHASE_LIMIT = 2.5
SPEED_LIMIT = 0.3

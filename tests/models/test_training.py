"""Grouped validation hold-out, best-on-validation weights, seeding."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from anklegait.data.dataset import Dataset
from anklegait.data.schema import DataFormatError
from anklegait.models.features import Normalizer
from anklegait.models.networks import build_network, default_config
from anklegait.models.training import (
    _epoch_order,
    input_augmentation,
    source_weights,
    train_network,
    validation_mask,
)


def test_validation_hold_out_is_grouped_by_trial(cohort: Dataset) -> None:
    cfg = default_config("ours")
    val = validation_mask(cohort.frame, cfg, seed=0)
    trials = cohort.frame["subject"] + "/" + cohort.frame["trial"]
    per_trial = pd_groups(val, trials.to_numpy())
    assert all(v in (0.0, 1.0) for v in per_trial)  # never split inside a trial
    assert 0.2 < val.mean() < 0.4
    subj = validation_mask(cohort.frame, default_config("ours", val_group="subject"), 0)
    assert all(v in (0.0, 1.0) for v in pd_groups(subj, cohort.frame["subject"].to_numpy()))
    frames = validation_mask(cohort.frame, default_config("paper"), 0)
    assert 0.25 < frames.mean() < 0.35


def pd_groups(mask: np.ndarray, keys: np.ndarray) -> list[float]:
    return [float(mask[keys == k].mean()) for k in np.unique(keys)]


def _data(n: int = 600) -> tuple[torch.Tensor, torch.Tensor]:
    g = torch.Generator().manual_seed(1)
    x = torch.randn(n, 6, generator=g)
    y = torch.stack([x[:, 0], x[:, 1] * 2, x[:, 0] * x[:, 1], x[:, 2]], dim=1)
    return x, y


def test_training_keeps_the_best_validation_epoch_and_is_seeded() -> None:
    cfg = default_config("paper", width=16, lr=1e-2)
    x, y = _data()
    val = np.arange(len(x)) % 3 == 0
    results = []
    for _ in range(2):
        torch.manual_seed(0)
        net = build_network(cfg, Normalizer((0.0,) * 4, (1.0,) * 4))
        hist = train_network(net, x, y, val, cfg, seed=0, epochs=8, progress=False)
        results.append((net, hist))
    (net, hist), (_net2, hist2) = results
    assert [h["val_loss"] for h in hist] == [h["val_loss"] for h in hist2]
    assert hist[-1]["train_loss"] < hist[0]["train_loss"]
    best = min(h["val_loss"] for h in hist)
    with torch.no_grad():
        mid, final = net(x[torch.from_numpy(val)])
        loss = float(net.loss(mid, final, y[torch.from_numpy(val)]))
    assert loss == pytest.approx(best, rel=1e-5)


def test_training_without_training_rows_is_an_error() -> None:
    cfg = default_config("paper", width=8)
    x, y = _data(10)
    net = build_network(cfg, Normalizer((0.0,) * 4, (1.0,) * 4))
    with pytest.raises(DataFormatError, match="no training samples"):
        train_network(net, x, y, np.ones(10, bool), cfg, 0, epochs=1, progress=False)


def test_source_weights_balance_sources() -> None:
    src = np.array(["synthetic"] * 90 + ["real"] * 10)
    w = source_weights(src, 1.0)
    assert w is not None
    assert w[src == "real"].sum() == pytest.approx(w[src == "synthetic"].sum())
    assert source_weights(src, 0.0) is None and source_weights(src[:90], 1.0) is None
    gen = torch.Generator().manual_seed(0)
    order = _epoch_order(100, 50, torch.from_numpy(w), gen)
    assert len(order) == 50 and 15 < int((order >= 90).sum()) < 35
    assert len(_epoch_order(100, 0, None, gen)) == 100
    assert len(_epoch_order(100, 500, None, gen)) == 100


def test_augmentation_offsets_only_the_angle_taps() -> None:
    cfg = default_config("ours", signals="sagittal", aug_offset_deg=5.0, history_s=0.08)
    assert input_augmentation(default_config("ours"), (0.0,) * 6, (1.0,) * 6) is None
    n_in = cfg.window.n_inputs  # 3 taps x (angle, rate)
    aug = input_augmentation(cfg, (0.0,) * n_in, (1.0,) * n_in)
    assert aug is not None
    x = torch.zeros(4, n_in)
    out = aug(x, torch.Generator().manual_seed(0))
    assert torch.all(out[:, 1::2] == 0)  # rates untouched
    assert torch.all(out[:, 0] == out[:, 2]) and torch.any(out[:, 0] != 0)  # same offset per tap


def test_augmentation_moves_the_shank_mean_input_with_the_shank_taps() -> None:
    cfg = default_config("ours", aug_offset_deg=5.0, history_s=0.08, shank_mean_tau_s=1.0)
    n_in = cfg.window.n_inputs  # 3 taps x (angle, rate) + the shank mean
    assert n_in == 7
    aug = input_augmentation(cfg, (0.0,) * n_in, (1.0,) * n_in)
    assert aug is not None
    out = aug(torch.zeros(4, n_in), torch.Generator().manual_seed(0))
    assert torch.all(out[:, -1] == out[:, 0]) and torch.any(out[:, -1] != 0)
    assert torch.all(out[:, 1:-1:2] == 0)  # rates untouched

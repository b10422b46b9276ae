"""The paper's network is Table 2; ours decodes phase on the circle and chains alpha-dot."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from torch import nn

from anklegait.models.features import Normalizer
from anklegait.models.networks import (
    OURS,
    PAPER,
    NetConfig,
    OursNet,
    PaperNet,
    build_network,
    decode,
    default_config,
    encode_targets,
    fit_target_normalizer,
)
from tests.models.models_toydata import toy_trial


def test_paper_config_is_table_2() -> None:
    cfg = default_config("paper")
    assert (cfg.depth, cfg.lr, cfg.weight_decay, cfg.epochs, cfg.batch_size) == (
        6,
        1e-2,
        1e-2,
        200,
        512,
    )
    assert cfg.optimizer == "adam" and cfg.history_s == 0.0 and not cfg.normalize_targets
    assert cfg.window.n_inputs == 6


def test_paper_net_has_6_hidden_relu_layers_per_stage() -> None:
    net = build_network(PAPER, Normalizer((0.0,) * 4, (1.0,) * 4))
    assert isinstance(net, PaperNet)
    for stage, n_in in ((net.stage1, 6), (net.stage2, 2)):
        linears = [m for m in stage.modules() if isinstance(m, nn.Linear)]
        relus = [m for m in stage.modules() if isinstance(m, nn.ReLU)]
        assert len(linears) == 7 and len(relus) == 6
        assert linears[0].in_features == n_in and linears[-1].out_features == 2
    mid, final = net(torch.zeros(3, 6))
    assert mid.shape == (3, 2) and final.shape == (3, 2)


def test_ours_targets_and_decoding_round_trip() -> None:
    frame = toy_trial("a", 2.0)
    y = encode_targets("ours", frame)
    assert np.allclose(y[:, 0] ** 2 + y[:, 1] ** 2, 1.0)
    assert np.allclose(y[:, 6] * y[:, 3], y[:, 5])  # d alpha/d phase x rate = alpha-dot
    cfg = default_config("ours")
    norm = fit_target_normalizer(cfg, y)
    assert norm.mean[:2] == (0.0, 0.0) and norm.scale[:2] == (1.0, 1.0)
    net = build_network(cfg, norm)
    assert isinstance(net, OursNet)
    z = torch.from_numpy(norm.apply(y))
    out = decode(cfg, net, z[:, :4], z[:, 4:], norm)
    assert np.allclose(out["phase_pct"], frame["phase_pct"], atol=1e-3)
    assert np.allclose(out["ankle_velocity_dps"], frame["ankle_velocity_dps"], atol=1e-2)
    chained = net.chain_velocity(z[:, :4], z[:, 4:])
    assert torch.allclose(chained, z[:, 5], atol=1e-4)


def test_config_validation_and_round_trip() -> None:
    with pytest.raises(ValueError, match="arch"):
        NetConfig(arch="cnn")
    with pytest.raises(ValueError, match="val_fraction"):
        NetConfig(val_fraction=1.5)
    with pytest.raises(ValueError, match="unknown config"):
        NetConfig.from_dict({"arch": "ours", "colour": 1})
    cfg = default_config("ours", width=16)
    assert cfg.width == 16 and cfg.epochs == default_config("ours").epochs == OURS.epochs
    assert NetConfig() == OURS and default_config("paper") == PAPER
    with pytest.raises(ValueError, match="width must be an integer"):
        default_config("ours", width=None)
    assert NetConfig.from_dict(cfg.to_dict()) == cfg


def test_ours_loss_leaves_nan_targets_out() -> None:
    norm = Normalizer(tuple([0.0] * 7), tuple([1.0] * 7))
    torch.manual_seed(0)
    net = OursNet(4, 8, 1, norm)
    x = torch.randn(6, 4)
    y = torch.randn(6, 7)
    mid, final = net(x)
    partial = y.clone()
    partial[3:, 4:] = torch.nan  # the ankle targets of the last three rows unknown
    loss = net.loss(mid, final, partial)
    loss.backward()
    assert torch.isfinite(loss)
    assert all(torch.isfinite(p.grad).all() for p in net.parameters() if p.grad is not None)
    mse = nn.functional.mse_loss
    expected = (
        mse(mid, y[:, :4])
        + mse(final[:3], y[:3, 4:])
        + mse(net.chain_velocity(mid, final)[:3], y[:3, 5])
    )
    assert torch.isclose(loss, expected)
    assert not torch.isclose(loss, net.loss(mid, final, y))

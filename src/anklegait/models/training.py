"""Seeded mini-batch training with an honest validation hold-out and best-on-validation weights.

Tensors stay in memory and batches are index slices of them (no DataLoader, no per-sample
Python), which is what makes CPU training fast (see ``benchmarks/bench_train.py``).
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

import numpy as np
import pandas as pd
import torch
from numpy.typing import NDArray
from torch import Tensor, nn

from anklegait.data.dataset import TRIAL_KEY
from anklegait.data.schema import DataFormatError
from anklegait.models.networks import NetConfig, OursNet, PaperNet
from anklegait.streaming.windows import SHANK_MEAN_SIGNAL

EVAL_BATCH = 65536
Augment = Callable[[Tensor, torch.Generator], Tensor]


def input_augmentation(
    config: NetConfig, mean: tuple[float, ...], scale: tuple[float, ...]
) -> Augment | None:
    """Training-time input perturbation in normalised units, or ``None`` when off.

    Each sample gets one random gain ``1 + N(0, aug_gain)`` on every input and one random
    offset ``N(0, aug_offset_deg)`` on every angle tap: a differently strapped or built
    wearer, so the network cannot lean on one cohort's absolute shank angles.
    """
    if config.aug_gain == 0 and config.aug_offset_deg == 0:
        return None
    spec = config.window
    angle = [s.endswith("_deg") for _ in spec.lags_s for s in spec.signals]
    is_angle = torch.tensor(angle + [True] * (spec.n_inputs - len(angle)), dtype=torch.float32)
    m = torch.tensor(mean, dtype=torch.float32)
    sc = torch.tensor(scale, dtype=torch.float32)
    n_sig = len(spec.signals)
    extra = spec.n_inputs - len(angle)  # the shank-mean input shares the shank's offset
    sag = spec.signals.index(SHANK_MEAN_SIGNAL) if SHANK_MEAN_SIGNAL in spec.signals else 0

    def apply(x: Tensor, gen: torch.Generator) -> Tensor:
        n = len(x)
        gain = 1.0 + config.aug_gain * torch.randn(n, 1, generator=gen)
        draw = config.aug_offset_deg * torch.randn(n, n_sig, generator=gen)
        offset = draw.repeat(1, len(spec.lags_s))
        if extra:
            offset = torch.cat([offset, draw[:, sag : sag + 1]], dim=1)
        return x * gain + ((gain - 1.0) * m + offset * is_angle) / sc

    return apply


@contextmanager
def torch_threads(n: int | None) -> Iterator[None]:
    """Run with ``n`` intra-op threads (restored afterwards); ``None`` leaves it alone."""
    old = torch.get_num_threads()
    if n:
        torch.set_num_threads(int(n))
    try:
        yield
    finally:
        torch.set_num_threads(old)


def validation_mask(frame: pd.DataFrame, config: NetConfig, seed: int) -> NDArray[np.bool_]:
    """Rows held out for validation: ``val_fraction`` of the frames, trials or subjects.

    Grouping by trial or subject keeps neighbouring samples of one stride on the same side,
    so the best-on-validation choice is not fooled by leakage.
    """
    n = len(frame)
    if config.val_fraction == 0 or n == 0:
        return np.zeros(n, dtype=bool)
    rng = np.random.default_rng(seed)
    if config.val_group == "frame":
        return rng.random(n) < config.val_fraction
    cols = ["subject"] if config.val_group == "subject" else list(TRIAL_KEY)
    groups = frame.groupby(cols, sort=True, observed=True).ngroup().to_numpy()
    n_groups = int(groups.max()) + 1
    if n_groups < 2:
        return rng.random(n) < config.val_fraction  # one group: fall back to frames
    n_val = min(n_groups - 1, max(1, round(config.val_fraction * n_groups)))
    chosen = rng.permutation(n_groups)[:n_val]
    return np.isin(groups, chosen)


def make_optimizer(net: nn.Module, config: NetConfig) -> torch.optim.Optimizer:
    """Adam (paper: L2 weight decay) or AdamW (ours: decoupled weight decay)."""
    cls = torch.optim.Adam if config.optimizer == "adam" else torch.optim.AdamW
    # the fused CPU kernel is about 30 % faster per step than the for-each one
    return cls(net.parameters(), lr=config.lr, weight_decay=config.weight_decay, fused=True)


def batched_loss(net: PaperNet | OursNet, x: Tensor, y: Tensor) -> float:
    """Mean loss over ``x`` in large no-grad batches."""
    if len(x) == 0:
        return math.nan
    total = 0.0
    with torch.no_grad():
        for i in range(0, len(x), EVAL_BATCH):
            mid, final = net(x[i : i + EVAL_BATCH])
            total += float(net.loss(mid, final, y[i : i + EVAL_BATCH])) * len(mid)
    return total / len(x)


def train_network(
    net: PaperNet | OursNet,
    x: Tensor,
    y: Tensor,
    val: NDArray[np.bool_],
    config: NetConfig,
    seed: int,
    epochs: int | None = None,
    progress: bool = True,
    optimizer: torch.optim.Optimizer | None = None,
    augment: Augment | None = None,
    weights: NDArray[np.float64] | None = None,
    keep_initial: bool = False,
) -> list[dict[str, Any]]:
    """Train ``net`` in place; keep the weights of the best validation epoch.

    ``weights`` (one per row of ``x``) makes each epoch draw ``min(epoch_samples, n)`` rows
    (all rows when 0) with replacement in proportion to them; without weights an epoch is a
    permutation (or its first ``epoch_samples`` rows).
    ``keep_initial`` makes the starting weights a candidate too (fine-tuning never ends
    worse on validation than it started).
    Returns the history: one ``{"epoch", "train_loss", "val_loss", "best"}`` per epoch.
    """
    val_t = torch.from_numpy(np.asarray(val, dtype=bool))
    x_tr, y_tr, x_va, y_va = x[~val_t], y[~val_t], x[val_t], y[val_t]
    if len(x_tr) == 0:
        raise DataFormatError("no training samples left after the validation hold-out")
    n_epochs = epochs if epochs is not None else config.epochs
    opt = optimizer or make_optimizer(net, config)
    gen = torch.Generator().manual_seed(seed)
    w_tr = None if weights is None else torch.from_numpy(np.asarray(weights)[~val]).double()
    history: list[dict[str, Any]] = []
    best, best_state = math.inf, copy.deepcopy(net.state_dict())
    if keep_initial and len(x_va):
        net.eval()
        best = batched_loss(net, x_va, y_va)
    bar = _progress(progress)
    task = bar.add_task("training", total=n_epochs) if bar else None
    try:
        for epoch in range(1, n_epochs + 1):
            net.train()
            order = _epoch_order(len(x_tr), config.epoch_samples, w_tr, gen)
            train_loss = _one_epoch(net, opt, x_tr, y_tr, order, config.batch_size, gen, augment)
            net.eval()
            val_loss = batched_loss(net, x_va, y_va) if len(x_va) else train_loss
            improved = math.isfinite(val_loss) and val_loss < best
            if improved:
                best, best_state = val_loss, copy.deepcopy(net.state_dict())
            history.append(
                {"epoch": epoch, "train_loss": train_loss, "val_loss": val_loss, "best": improved}
            )
            if bar and task is not None:
                bar.update(
                    task,
                    advance=1,
                    description=f"train {train_loss:.4g}  val {val_loss:.4g}  best {best:.4g}",
                )
    finally:
        if bar:
            bar.stop()
    net.load_state_dict(best_state)
    return history


def _one_epoch(
    net: PaperNet | OursNet,
    opt: torch.optim.Optimizer,
    x: Tensor,
    y: Tensor,
    perm: Tensor,
    batch_size: int,
    gen: torch.Generator,
    augment: Augment | None = None,
) -> float:
    total = 0.0
    for i in range(0, len(perm), batch_size):
        idx = perm[i : i + batch_size]
        xb = x[idx] if augment is None else augment(x[idx], gen)
        mid, final = net(xb)
        loss = net.loss(mid, final, y[idx])
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
        total += float(loss.detach()) * len(idx)
    return total / len(perm)


def _epoch_order(
    n: int, epoch_samples: int, weights: Tensor | None, gen: torch.Generator
) -> Tensor:
    """Row indices of one epoch (at most ``epoch_samples`` of them, all ``n`` when 0): weighted
    draws with replacement, or a (truncated) permutation."""
    size = min(epoch_samples, n) if epoch_samples else n
    if weights is not None:
        return torch.multinomial(weights, size, replacement=True, generator=gen)
    return torch.randperm(n, generator=gen)[:size]


def source_weights(sources: NDArray[np.str_], balance: float) -> NDArray[np.float64] | None:
    """Row weights ``(1 / n_source) ** balance``: 1 gives every source the same total weight
    (a small real dataset is not drowned by a large synthetic cohort); ``None`` when
    ``balance`` is 0 or there is a single source."""
    _, inverse, counts = np.unique(sources, return_inverse=True, return_counts=True)
    if balance == 0 or len(counts) < 2:
        return None
    return np.asarray((1.0 / counts[inverse].astype(float)) ** balance, dtype=float)


def _progress(enabled: bool) -> Any:
    if not enabled:
        return None
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeElapsedColumn

    bar = Progress(
        "[progress.description]{task.description}",
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        transient=False,
    )
    bar.start()
    return bar

"""Personalisation: fine-tune a trained network on a short calibration recording of one wearer.

The population model's input and target scaling are kept; all weights are fine-tuned with a
small learning rate for a fixed number of epochs (no early stopping by default: picking the
best epoch on a tail of the calibration, ``val_tail``, chose on a few hundred correlated
samples and often kept the starting weights; see ``docs/research/personalisation.md``).
The calibration rows outside complete strides train too, with the population model's phase
as their target
(``pseudo_unlabelled``): an overground walk's complete strides, cut at 40 % of the trial,
hold only stance, and a fine-tune on them alone forgot swing. An optional guard
(``guard_tail``) keeps the population model when it beats the fine-tune on the last part
of the calibration. Nothing after the calibration is looked at.

Protocol we report (:func:`personalize_subjects`; scored by
``evaluation.cv.personalization_protocol``): for each held-out subject, the first 40 % in
time of each trial calibrates, the last 60 % tests.
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import pandas as pd
import torch
from numpy.typing import NDArray
from torch import Tensor

from anklegait.data.dataset import TRIAL_KEY, Dataset
from anklegait.errors import ParameterError
from anklegait.models.base import OutOfRangeWarning
from anklegait.models.estimator import NetworkEstimator, labelled_rows
from anklegait.models.features import check_frame
from anklegait.models.networks import OursNet, encode_targets
from anklegait.models.training import (
    batched_loss,
    make_optimizer,
    torch_threads,
    train_network,
)
from anklegait.streaming.windows import window_inputs


@dataclass(frozen=True)
class PersonalizeConfig:
    """Fine-tuning settings (defaults documented in ``docs/models.md``).

    guard_tail: share (in time) at the end of each calibration trial held out by the guard:
        a fine-tune of the rest and the population model are compared there (two
        candidates, lower loss wins); the population model is kept when it wins, so a
        wearer is not left worse than before as far as the calibration can tell; 0: off
        (the default: on the real walkers it kept harmful and dropped helpful fine-tunes).
    guard_refit: after the guard chose the fine-tune, fine-tune again on the whole
        calibration (else keep the guard's candidate).
    pseudo_unlabelled: also train on the calibration rows outside complete strides (no
        phase label) with the population model's phase and phase rate as targets, so the
        fine-tune does not forget the part of the cycle the labelled strides miss
        (overground walks hold one stride per trial, whose first 40 % is stance only):
        ``"recorded"`` (the default) with the recorded speed, ankle angle and velocity,
        ``"no_angle"`` with the population's speed and velocity and no angle, ``"off"``.
    """

    epochs: int = 40
    lr: float = 1e-3
    weight_decay: float = 0.0
    batch_size: int = 128
    val_tail: float = 0.0
    calib_fraction: float = 0.4
    layers: str = "all"
    keep_initial: bool = True
    guard_tail: float = 0.0
    guard_refit: bool = True
    pseudo_unlabelled: str = "recorded"

    def __post_init__(self) -> None:
        if self.epochs < 1 or self.batch_size < 1:
            raise ParameterError("epochs and batch_size must be >= 1")
        if not 0.0 <= self.val_tail < 1.0:
            raise ParameterError(f"val_tail must be in [0, 1), got {self.val_tail}")
        if not 0.0 <= self.guard_tail < 1.0:
            raise ParameterError(f"guard_tail must be in [0, 1), got {self.guard_tail}")
        if self.pseudo_unlabelled not in ("off", "no_angle", "recorded"):
            raise ParameterError(
                f"pseudo_unlabelled must be off|no_angle|recorded, got {self.pseudo_unlabelled!r}"
            )
        if self.layers not in ("all", "heads", "stage2"):
            raise ParameterError(f"layers must be all|heads|stage2, got {self.layers!r}")
        if not 0.0 < self.calib_fraction < 1.0:
            raise ParameterError(f"calib_fraction must be in (0, 1), got {self.calib_fraction}")


def time_fraction(frame: pd.DataFrame) -> NDArray[np.float64]:
    """Each row's position in its trial, 0 at the first sample and 1 at the last."""
    keys = [frame[k] for k in TRIAL_KEY]
    t = frame["time_s"].astype(float)
    t0 = t.groupby(keys, observed=True).transform("min")
    t1 = t.groupby(keys, observed=True).transform("max")
    span = (t1 - t0).where(t1 > t0, 1.0)
    return ((t - t0) / span).to_numpy()


@dataclass(frozen=True)
class _Calib:
    """One calibration recording as tensors: inputs, targets (both normalised), and per row
    its position in its trial and whether it carries labels (else population targets)."""

    x: Tensor
    y: Tensor
    frac: NDArray[np.float64]
    labelled: NDArray[np.bool_]


def personalize(
    est: NetworkEstimator,
    calibration: Dataset,
    config: PersonalizeConfig | None = None,
    seed: int = 0,
    progress: bool = False,
) -> NetworkEstimator:
    """A fine-tuned copy of the fitted ``est`` (``est`` itself is left unchanged).

    With ``guard_tail`` the copy may be the population model itself: the decision and both
    hold-out losses are in ``provenance_["personalized_on"]["guard"]``.
    """
    cfg = config or PersonalizeConfig()
    frame = calibration.frame.reset_index(drop=True)
    check_frame(frame, where="calibration data")
    with torch_threads(est.threads):
        data = _calibration_tensors(est, frame, cfg)
        guard = _guard(est, data, cfg, seed) if cfg.guard_tail else None
        if guard is not None and guard["kept"] == "population":
            new, hist = est.fitted_copy(), []
        elif guard is not None and not cfg.guard_refit:
            new, hist = guard.pop("_candidate")
        else:
            new, hist = _fine_tune(est, data, np.ones(len(data.frac), bool), cfg, seed, progress)
    if guard is not None:
        guard.pop("_candidate", None)
    new.history_ = [*est.history_, *({**h, "stage": "personalize"} for h in hist)]
    new.provenance_ = {
        **est.provenance_,
        "personalized_on": {
            "subjects": sorted(frame["subject"].astype(str).unique()),
            "n_samples": int(data.labelled.sum()),
            "n_pseudo_labelled": int((~data.labelled).sum()),
            "config": cfg.__dict__,
            "datasets": calibration.provenance,
            **({"guard": guard} if guard is not None else {}),
        },
    }
    return new


def _calibration_tensors(
    est: NetworkEstimator, frame: pd.DataFrame, cfg: PersonalizeConfig
) -> _Calib:
    """Labelled rows (and, with ``pseudo_unlabelled``, the rows without a phase label, see
    :func:`_pseudo_targets`) in the population model's normalised units."""
    spec = est.config_.window
    x_raw = window_inputs(frame, spec)
    y_raw = encode_targets(est.config_.arch, frame)
    usable = labelled_rows(frame, y_raw)
    x = torch.from_numpy(est.input_norm_.apply(x_raw[usable]))
    y = torch.from_numpy(est.target_norm_.apply(y_raw[usable]))
    frac = time_fraction(frame)
    labelled = np.ones(len(x), bool)
    if cfg.pseudo_unlabelled != "off" and isinstance(est.net_, OursNet):
        rest = ~usable & np.isfinite(x_raw).all(axis=1)
        new_x = torch.from_numpy(est.input_norm_.apply(x_raw[rest]))
        rec = torch.from_numpy(est.target_norm_.apply(y_raw[rest]))
        x, y = (
            torch.cat([x, new_x]),
            torch.cat([y, _pseudo_targets(est.net_, new_x, rec, cfg.pseudo_unlabelled)]),
        )
        frac = np.concatenate([frac[usable], frac[rest]])
        labelled = np.concatenate([labelled, np.zeros(int(rest.sum()), bool)])
        return _Calib(x, y, frac, labelled)
    return _Calib(x, y, frac[usable], labelled)


def _pseudo_targets(net: OursNet, x_new: Tensor, recorded: Tensor, mode: str) -> Tensor:
    """Targets of the calibration rows without a phase label (``x_new``; ``recorded``: their
    normalised labels): the population network's phase and phase rate; with ``"recorded"``
    the recorded speed, ankle angle and velocity (motion capture has them outside complete
    strides too), with ``"no_angle"`` the population's speed and velocity and no angle.
    Missing targets are NaN (left out of the loss)."""
    with torch.no_grad():
        net.eval()
        mid, final = net(x_new)
    out = torch.cat([mid, final], dim=1).to(recorded.dtype)
    if mode == "no_angle":
        out[:, 4] = torch.nan
        return out
    out[:, [2, 4, 5]] = recorded[:, [2, 4, 5]]
    out[:, 6] = torch.nan  # d alpha / d phase: the chained velocity term covers it
    return out


def _fine_tune(
    est: NetworkEstimator,
    data: _Calib,
    rows: NDArray[np.bool_],
    cfg: PersonalizeConfig,
    seed: int,
    progress: bool = False,
) -> tuple[NetworkEstimator, list[dict[str, Any]]]:
    """A copy of ``est`` fine-tuned on ``rows`` of ``data`` (``val_tail``: best epoch on the
    last part of each trial, else a fixed number of epochs)."""
    new = est.fitted_copy()
    net_cfg = replace(est.config_, lr=cfg.lr, weight_decay=cfg.weight_decay)
    net_cfg = replace(net_cfg, batch_size=cfg.batch_size, optimizer="adamw")
    frac = data.frac[rows]
    val = frac >= 1.0 - cfg.val_tail if cfg.val_tail else np.zeros(len(frac), bool)
    if val.all():
        val = np.zeros(len(frac), dtype=bool)
    torch.manual_seed(seed)
    sel = torch.from_numpy(rows)
    new.net_.train()
    hist = train_network(
        new.net_,
        data.x[sel],
        data.y[sel],
        val,
        net_cfg,
        seed,
        epochs=cfg.epochs,
        progress=progress,
        optimizer=_optimizer(new, net_cfg, cfg.layers),
        keep_initial=cfg.keep_initial,
    )
    new.net_.eval()
    return new, hist


def _guard(
    est: NetworkEstimator, data: _Calib, cfg: PersonalizeConfig, seed: int
) -> dict[str, Any] | None:
    """Population model vs a fine-tune of all but the last ``guard_tail`` of each
    calibration trial, by their loss on that labelled last part; ``None`` when either part
    would be empty (nothing to compare: the fine-tune is kept)."""
    hold = data.frac >= 1.0 - cfg.guard_tail
    held = torch.from_numpy(hold & data.labelled)
    if not held.any() or hold.all():
        return None
    candidate, hist = _fine_tune(est, data, ~hold, cfg, seed)
    est.net_.eval()
    pop_loss = batched_loss(est.net_, data.x[held], data.y[held])
    tuned_loss = batched_loss(candidate.net_, data.x[held], data.y[held])
    return {
        "kept": "fine-tune" if tuned_loss < pop_loss else "population",
        "population_loss": pop_loss,
        "fine_tune_loss": tuned_loss,
        "n_holdout": int(held.sum()),
        "_candidate": (candidate, hist),
    }


def _optimizer(est: NetworkEstimator, net_cfg: Any, layers: str) -> torch.optim.Optimizer:
    """AdamW over all weights, each stage's output layer only (``heads``) or stage 2 only."""
    net = est.net_
    if layers == "all":
        return make_optimizer(net, net_cfg)
    if layers == "stage2":
        params = list(net.stage2.parameters())
    else:
        params = [*net.stage1[-1].parameters(), *net.stage2[-1].parameters()]
    return torch.optim.AdamW(params, lr=net_cfg.lr, weight_decay=net_cfg.weight_decay, fused=True)


def personalize_subjects(
    est: NetworkEstimator,
    frame: pd.DataFrame,
    config: PersonalizeConfig | None = None,
    seed: int = 0,
) -> dict[str, Any]:
    """The 40/60 protocol on every subject of ``frame`` with the population model ``est``.

    Returns population and personalised predictions (row order of ``frame``), the test mask
    (last 60 % of each trial) and the fine-tuning wall time per subject.
    """
    cfg = config or PersonalizeConfig()
    frame = frame.reset_index(drop=True)
    frac = time_fraction(frame)
    calib = frac < cfg.calib_fraction
    with warnings.catch_warnings():  # range warnings are reported by the caller's own predict
        warnings.simplefilter("ignore", OutOfRangeWarning)
        return _personalize_each(est, frame, calib, cfg, seed)


def _personalize_each(
    est: NetworkEstimator,
    frame: pd.DataFrame,
    calib: NDArray[np.bool_],
    cfg: PersonalizeConfig,
    seed: int,
) -> dict[str, Any]:
    population = est.predict(Dataset(frame))
    personal = population.copy()
    wall: dict[str, float] = {}
    for subject in sorted(frame["subject"].astype(str).unique()):
        rows = (frame["subject"].astype(str) == subject).to_numpy()
        t0 = time.perf_counter()
        tuned = personalize(est, Dataset(frame.loc[rows & calib]), cfg, seed)
        wall[subject] = time.perf_counter() - t0
        sub = frame.loc[rows].reset_index(drop=True)
        personal.loc[rows] = tuned.predict(Dataset(sub)).to_numpy()
    return {"population": population, "personalized": personal, "test": ~calib, "wall_s": wall}

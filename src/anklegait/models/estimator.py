"""``NetworkEstimator``: the two-stage networks behind the :class:`GaitEstimator` protocol."""

from __future__ import annotations

import warnings
from typing import Any, Self

import numpy as np
import pandas as pd
import torch
from numpy.typing import NDArray

from anklegait.data.dataset import TRIAL_KEY, Dataset, source_labels
from anklegait.data.schema import LABEL_COLUMNS, DataFormatError
from anklegait.models.base import BaseEstimator, OutOfRangeWarning
from anklegait.models.features import Normalizer, check_frame
from anklegait.models.networks import (
    DEFAULT_ARCH,
    OURS,
    NetConfig,
    OursNet,
    PaperNet,
    build_network,
    decode,
    default_config,
    encode_targets,
    fit_target_normalizer,
)
from anklegait.models.training import (
    input_augmentation,
    source_weights,
    torch_threads,
    train_network,
    validation_mask,
)
from anklegait.streaming.windows import window_inputs

__all__ = ["NetworkEstimator", "OutOfRangeWarning", "labelled_rows", "training_provenance"]

PREDICT_BATCH = 65536
#: How far (m/s) a trial's speed may lie outside the trained range before a warning.
SPEED_MARGIN_MPS = 0.25


class NetworkEstimator(BaseEstimator):
    """Two-stage network estimator.

    config: the network and its training (:class:`~anklegait.models.networks.NetConfig`,
        validated, frozen); the default is our architecture's documented defaults
        (:data:`~anklegait.models.networks.OURS`); the seed paper's is
        :data:`~anklegait.models.networks.PAPER`; change single fields with
        ``default_config("paper", epochs=20)`` or ``set_params(width=48)`` (which changes that
        field only: ``set_params(arch="paper")`` keeps ours' other settings, so take
        ``config=PAPER`` for the paper's network).
    seed: seed of the initial weights, the validation hold-out and the batches.
    threads: torch intra-op threads while fitting and predicting (``None``: torch's own).
    progress: show a progress bar while training.
    """

    def __init__(
        self,
        *,
        config: NetConfig = OURS,
        seed: int = 0,
        threads: int | None = 1,
        progress: bool = False,
    ) -> None:
        self.config = config
        self.seed = seed
        self.threads = threads
        self.progress = progress

    # ------------------------------------------------------------------ fitting
    def fit(self, dataset: Dataset) -> Self:
        """Train on every valid-stride sample of ``dataset``; return ``self``."""
        config = self.config
        if not isinstance(config, NetConfig):
            raise TypeError(f"NetworkEstimator: config must be a NetConfig, got {config!r}")
        frame = dataset.frame
        check_frame(frame, where="training data")
        x_raw = window_inputs(frame, config.window)
        y_raw = encode_targets(config.arch, frame)
        usable = labelled_rows(frame, y_raw)
        self.input_norm_ = Normalizer.fit(x_raw[usable])
        self.target_norm_ = fit_target_normalizer(config, y_raw[usable])
        val = validation_mask(frame.loc[usable], config, self.seed)
        with torch_threads(self.threads):
            torch.manual_seed(self.seed)
            net = build_network(config, self.target_norm_)
            x = torch.from_numpy(self.input_norm_.apply(x_raw[usable]))
            y = torch.from_numpy(self.target_norm_.apply(y_raw[usable]))
            augment = input_augmentation(config, self.input_norm_.mean, self.input_norm_.scale)
            self.history_ = train_network(
                net,
                x,
                y,
                val,
                config,
                self.seed,
                progress=self.progress,
                augment=augment,
                weights=source_weights(source_labels(frame)[usable], config.source_balance),
            )
        net.eval()
        self.net_: PaperNet | OursNet = net
        self.config_ = config
        speeds = frame["speed_mps"].to_numpy(dtype=float)[usable]
        self.speed_range_mps_ = (float(speeds.min()), float(speeds.max()))
        self.n_train_ = int(usable.sum() - val.sum())
        self.n_val_ = int(val.sum())
        self.provenance_ = training_provenance(dataset)
        self.outputs_: tuple[str, ...] = LABEL_COLUMNS
        return self

    # ------------------------------------------------------------------ prediction
    def predict(self, dataset: Dataset) -> pd.DataFrame:
        """Causal estimates of phase, speed, ankle angle and velocity for every row."""
        if not hasattr(self, "net_"):
            raise RuntimeError("NetworkEstimator.predict called before fit() or load_model()")
        frame = dataset.frame
        check_frame(frame, where="data to predict", labels=False)
        x = torch.from_numpy(self.input_norm_.apply(window_inputs(frame, self.config_.window)))
        mids, finals = [], []
        with torch_threads(self.threads), torch.no_grad():
            self.net_.eval()
            for i in range(0, len(x), PREDICT_BATCH):
                mid, final = self.net_(x[i : i + PREDICT_BATCH])
                mids.append(mid)
                finals.append(final)
            out = decode(
                self.config_, self.net_, torch.cat(mids), torch.cat(finals), self.target_norm_
            )
        pred = pd.DataFrame({c: out[c] for c in LABEL_COLUMNS}, index=frame.index)
        self.check_speed_range(frame, pred)
        return pred

    def fitted_copy(self) -> Self:
        """An independent copy of this fitted estimator: equal parameters, the fitted state
        with its own copy of the weights (fine-tuning the copy leaves ``self`` as it is)."""
        if not hasattr(self, "net_"):
            raise RuntimeError("NetworkEstimator.fitted_copy called before fit() or load_model()")
        new = self.clone()
        for name, value in self.fitted_attributes().items():
            setattr(new, name, value)  # normalisers and ranges are immutable
        net = build_network(self.config_, self.target_norm_)
        net.load_state_dict(self.net_.state_dict())  # copies the tensors
        net.eval()
        new.net_ = net
        new.history_ = [dict(h) for h in self.history_]
        new.provenance_ = dict(self.provenance_)
        return new

    def check_speed_range(self, frame: pd.DataFrame, pred: pd.DataFrame) -> list[str]:
        """Warn (:class:`OutOfRangeWarning`) for trials whose speed lies outside the trained
        range (true speed when labelled, else the estimate); return the messages."""
        lo, hi = self.speed_range_mps_
        col = "speed_mps" if "speed_mps" in frame.columns else None
        speed = frame[col] if col else pred["speed_mps"]
        speed = pd.to_numeric(speed, errors="coerce").fillna(pred["speed_mps"])
        per_trial = speed.groupby([frame[k] for k in TRIAL_KEY], observed=True).median()
        messages = []
        for key, value in per_trial.items():
            if value < lo - SPEED_MARGIN_MPS or value > hi + SPEED_MARGIN_MPS:
                messages.append(
                    f"trial {key}: speed {value:.2f} m/s is outside the trained range "
                    f"{lo:.2f}-{hi:.2f} m/s; its estimates are extrapolations"
                )
        for msg in messages:
            warnings.warn(msg, OutOfRangeWarning, stacklevel=3)
        return messages


def labelled_rows(frame: pd.DataFrame, targets: NDArray[np.float64]) -> NDArray[np.bool_]:
    """Valid-stride rows whose every training target is finite; error if there are none."""
    valid = frame["stride_valid"].to_numpy(dtype=bool) & np.isfinite(targets).all(axis=1)
    if not valid.any():
        raise DataFormatError("training data: no valid-stride samples with finite labels")
    return valid


def training_provenance(dataset: Dataset) -> dict[str, Any]:
    """What the model was trained on: subjects, trials, sources, the datasets' provenance."""
    frame = dataset.frame
    sources = sorted(frame["source"].astype(str).unique()) if "source" in frame else []
    return {
        "n_samples": len(frame),
        "subjects": sorted(frame["subject"].astype(str).unique()),
        "n_trials": int(frame.groupby(list(TRIAL_KEY), observed=True).ngroups),
        "sources": sources,
        "datasets": dataset.provenance,
    }


def network_estimator(
    arch: str = DEFAULT_ARCH,
    *,
    seed: int = 0,
    threads: int | None = 1,
    progress: bool = False,
    **overrides: Any,
) -> NetworkEstimator:
    """The one way to build a network: ``arch``'s documented defaults (``default_config``)
    with ``overrides`` (``NetConfig`` fields such as ``epochs``, ``width``, ``history_s``; a
    None keeps the default). A bad name or value raises ``ValueError`` naming it."""
    config = default_config(arch, **{k: v for k, v in overrides.items() if v is not None})
    return NetworkEstimator(config=config, seed=seed, threads=threads, progress=progress)

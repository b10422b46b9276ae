"""``NetworkEstimator``: the two-stage networks behind the :class:`GaitEstimator` protocol."""

from __future__ import annotations

import warnings
from typing import Any, Self

import numpy as np
import pandas as pd
import torch
from numpy.typing import NDArray

from anklegait.data.dataset import Dataset
from anklegait.data.schema import LABEL_COLUMNS, DataFormatError
from anklegait.models.features import Normalizer, check_frame, window_inputs
from anklegait.models.networks import (
    DEFAULT_ARCH,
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

PREDICT_BATCH = 65536
#: How far (m/s) a trial's speed may lie outside the trained range before a warning.
SPEED_MARGIN_MPS = 0.25


class OutOfRangeWarning(UserWarning):
    """Data outside what the model was trained on: its estimates there are extrapolations."""


class NetworkEstimator:
    """Two-stage network estimator (``arch`` ``"ours"`` by default, or ``"paper"``).

    Keyword arguments left ``None`` take the architecture's documented defaults
    (:data:`anklegait.models.networks.PAPER`, :data:`~anklegait.models.networks.OURS`).
    ``threads`` sets torch's intra-op threads while fitting and predicting.
    """

    def __init__(
        self,
        *,
        arch: str = DEFAULT_ARCH,
        epochs: int | None = None,
        seed: int = 0,
        width: int | None = None,
        depth: int | None = None,
        history_s: float | None = None,
        lr: float | None = None,
        weight_decay: float | None = None,
        batch_size: int | None = None,
        val_fraction: float | None = None,
        val_group: str | None = None,
        velocity_mode: str | None = None,
        signals: str | None = None,
        aug_offset_deg: float | None = None,
        aug_gain: float | None = None,
        source_balance: float | None = None,
        epoch_samples: int | None = None,
        normalize_targets: bool | None = None,
        threads: int | None = 1,
        progress: bool = False,
    ) -> None:
        self.arch = arch
        self.epochs = epochs
        self.seed = seed
        self.width = width
        self.depth = depth
        self.history_s = history_s
        self.lr = lr
        self.weight_decay = weight_decay
        self.batch_size = batch_size
        self.val_fraction = val_fraction
        self.val_group = val_group
        self.velocity_mode = velocity_mode
        self.signals = signals
        self.aug_offset_deg = aug_offset_deg
        self.aug_gain = aug_gain
        self.source_balance = source_balance
        self.epoch_samples = epoch_samples
        self.normalize_targets = normalize_targets
        self.threads = threads
        self.progress = progress

    # ------------------------------------------------------------------ configuration
    def make_config(self) -> NetConfig:
        """The full network/training configuration these parameters give."""
        return default_config(
            self.arch,
            epochs=self.epochs,
            width=self.width,
            depth=self.depth,
            history_s=self.history_s,
            lr=self.lr,
            weight_decay=self.weight_decay,
            batch_size=self.batch_size,
            val_fraction=self.val_fraction,
            val_group=self.val_group,
            velocity_mode=self.velocity_mode,
            signals=self.signals,
            aug_offset_deg=self.aug_offset_deg,
            aug_gain=self.aug_gain,
            source_balance=self.source_balance,
            epoch_samples=self.epoch_samples,
            normalize_targets=self.normalize_targets,
        )

    # ------------------------------------------------------------------ fitting
    def fit(self, dataset: Dataset) -> Self:
        """Train on every valid-stride sample of ``dataset``; return ``self``."""
        frame = dataset.frame
        check_frame(frame, where="training data")
        config = self.make_config()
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
                weights=source_weights(row_sources(frame)[usable], config.source_balance),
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

    def check_speed_range(self, frame: pd.DataFrame, pred: pd.DataFrame) -> list[str]:
        """Warn (:class:`OutOfRangeWarning`) for trials whose speed lies outside the trained
        range (true speed when labelled, else the estimate); return the messages."""
        lo, hi = self.speed_range_mps_
        col = "speed_mps" if "speed_mps" in frame.columns else None
        speed = frame[col] if col else pred["speed_mps"]
        speed = pd.to_numeric(speed, errors="coerce").fillna(pred["speed_mps"])
        keys = ["subject", "trial", "side"]
        per_trial = speed.groupby([frame[k] for k in keys], observed=True).median()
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


def row_sources(frame: pd.DataFrame) -> NDArray[np.str_]:
    """Per-row source name (the ``source`` column, or ``"unknown"``)."""
    if "source" in frame.columns:
        return frame["source"].astype(str).to_numpy().astype(str)
    return np.full(len(frame), "unknown")


def training_provenance(dataset: Dataset) -> dict[str, Any]:
    """What the model was trained on: subjects, trials, sources, the datasets' provenance."""
    frame = dataset.frame
    sources = sorted(frame["source"].astype(str).unique()) if "source" in frame else []
    return {
        "n_samples": len(frame),
        "subjects": sorted(frame["subject"].astype(str).unique()),
        "n_trials": int(frame.groupby(["subject", "trial", "side"], observed=True).ngroups),
        "sources": sources,
        "datasets": dataset.provenance,
    }

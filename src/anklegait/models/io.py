"""Model folders: what a trained :class:`NetworkEstimator` is saved as (``docs/models.md``).

A folder holds ``model.json`` (format, versions, full config, the estimator's parameters,
trained speed range),
``weights.safetensors``, ``normalization.json`` (input and target scaling),
``history.json`` (per-epoch losses), ``provenance.json`` (training data) and, written last,
``checksums.json`` (SHA-256 of every other file, ``models.checksums``): :func:`load_model`
refuses a folder that does not match it, and any folder whose weights or normalisation
hold a non-finite value.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import torch
from safetensors.torch import load_file, save_file

from anklegait import __version__
from anklegait._json import write_json
from anklegait.errors import AnkleGaitError, ParameterError
from anklegait.models.checksums import CHECKSUM_FILE, seal, verify
from anklegait.models.estimator import NetworkEstimator
from anklegait.models.features import Normalizer
from anklegait.models.networks import NetConfig, build_network
from anklegait.runtime.integrity import check_weights

FORMAT = "anklegait-model"
FORMAT_VERSION = 1
FILES: tuple[str, ...] = (
    "model.json",
    "weights.safetensors",
    "normalization.json",
    "history.json",
    "provenance.json",
)

#: Optional files other commands add to a folder (the post-filter, the event timer, the
#: normative table).
EXTRA_FILES: tuple[str, ...] = ("post_filter.json", "event_phase.json", "normative.json")


class ModelFormatError(AnkleGaitError, ValueError):
    """A model folder is missing, incomplete, corrupt or from another format version."""


def save_model(est: NetworkEstimator, directory: str | Path) -> Path:
    """Write a fitted estimator to ``directory`` (created) and return it, sealed with its
    checksum manifest. A ``post_filter.json`` / ``event_phase.json`` / ``normative.json`` left
    there by an earlier model is removed first (it belongs to other weights; the manifest must not
    bless it)."""
    if not hasattr(est, "net_"):
        raise RuntimeError("save_model: the estimator is not fitted")
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    for stale in (*EXTRA_FILES, CHECKSUM_FILE):
        (out / stale).unlink(missing_ok=True)
    meta = {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "anklegait_version": __version__,
        "torch_version": torch.__version__,
        "config": est.config_.to_dict(),
        "params": {
            "config": est.config.to_dict(),
            "seed": est.seed,
            "threads": est.threads,
            "progress": est.progress,
        },
        "seed": est.seed,
        "threads": est.threads,
        "outputs": list(est.outputs_),
        "speed_range_mps": list(est.speed_range_mps_),
        "n_train": est.n_train_,
        "n_val": est.n_val_,
    }
    state = {k: v.detach().contiguous() for k, v in est.net_.state_dict().items()}
    save_file(state, str(out / "weights.safetensors"))
    norm = {"input": est.input_norm_.to_dict(), "target": est.target_norm_.to_dict()}
    write_json(out / "normalization.json", norm)
    write_json(out / "history.json", est.history_)
    write_json(out / "provenance.json", est.provenance_)
    write_json(out / "model.json", meta)  # a folder with model.json is complete
    seal(out)  # last: the manifest covers every file written above
    return out


def load_model(directory: str | Path) -> NetworkEstimator:
    """Read a model folder (``"default"``: the shipped one, ``models.pretrained``); raise
    :class:`ModelFormatError` naming the file at fault."""
    from anklegait.models.pretrained import resolve_model

    path = resolve_model(directory)
    if not path.is_dir():
        raise ModelFormatError(f"{path}: not a model folder")
    for name in FILES:
        if not (path / name).is_file():
            raise ModelFormatError(f"{path / name}: missing file (model folder incomplete)")
    verify(path)  # a changed file is refused before anything is read
    meta = _read_json(path / "model.json")
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        raise ModelFormatError(f"{path / 'model.json'}: not an anklegait model (format field)")
    if meta.get("format_version") != FORMAT_VERSION:
        raise ModelFormatError(
            f"{path / 'model.json'}: model format version {meta.get('format_version')!r}, "
            f"this anklegait ({__version__}) reads version {FORMAT_VERSION}; retrain the model"
        )
    try:
        config = NetConfig.from_dict(meta["config"])
        params = _saved_params(meta)
        norm = _read_json(path / "normalization.json")
        input_norm = Normalizer.from_dict(norm["input"])
        target_norm = Normalizer.from_dict(norm["target"])
        lo, hi = meta["speed_range_mps"]
        speed_range = (float(lo), float(hi))
        n_train, n_val = int(meta.get("n_train", 0)), int(meta.get("n_val", 0))
        outputs = tuple(str(o) for o in meta["outputs"])
    except (KeyError, TypeError, ValueError) as exc:
        raise ModelFormatError(
            f"{path}: invalid model.json/normalization.json (field {exc!s} missing or of the "
            "wrong type)"
            if isinstance(exc, KeyError)
            else f"{path}: invalid model.json/normalization.json ({exc})"
        ) from exc
    if len(input_norm.mean) != config.window.n_inputs:
        raise ModelFormatError(
            f"{path / 'normalization.json'}: {len(input_norm.mean)} input columns, "
            f"config needs {config.window.n_inputs}"
        )
    _check_finite_norm(path / "normalization.json", input_norm, target_norm)
    net = build_network(config, target_norm)
    weights = path / "weights.safetensors"
    try:
        state = load_file(str(weights))
    except Exception as exc:  # safetensors raises several types
        raise ModelFormatError(f"{weights}: unreadable weights ({exc})") from exc
    check_weights({k: v.detach().float().numpy() for k, v in state.items()}, weights)
    try:
        net.load_state_dict(state, strict=True)
    except Exception as exc:  # torch raises several types
        raise ModelFormatError(f"{weights}: mismatched weights ({exc})") from exc
    net.eval()
    est = NetworkEstimator(**params)
    est.net_ = net
    est.config_ = config
    est.input_norm_ = input_norm
    est.target_norm_ = target_norm
    est.history_ = _read_json(path / "history.json")
    est.provenance_ = _read_json(path / "provenance.json")
    est.speed_range_mps_ = speed_range
    est.n_train_ = n_train
    est.n_val_ = n_val
    est.outputs_ = outputs
    return est


def _check_finite_norm(file: Path, *norms: Normalizer) -> None:
    """Refuse a normalisation holding a non-finite mean or scale, naming the file."""
    for side, norm in zip(("input", "target"), norms, strict=True):
        for name in ("mean", "scale"):
            values = np.asarray(getattr(norm, name), dtype=float)
            if not bool(np.all(np.isfinite(values))):
                raise ModelFormatError(f"{file}: field '{side}.{name}' holds a non-finite value")


def _saved_params(meta: dict[str, Any]) -> dict[str, Any]:
    """The estimator's ``__init__`` parameters from ``model.json`` (folders written before
    ``params`` was saved: the fitted config, ``seed`` and ``threads``)."""
    saved = meta.get("params") or {
        "config": meta["config"],
        "seed": meta.get("seed", 0),
        "threads": meta.get("threads", 1),
    }
    unknown = set(saved) - set(NetworkEstimator.param_names())
    if unknown:
        raise ParameterError(f"unknown parameter(s) {sorted(unknown)}")
    return {**saved, "config": NetConfig.from_dict(saved["config"])}


def _read_json(path: Path) -> Any:
    try:
        return json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ModelFormatError(f"{path}: corrupt JSON ({exc})") from exc

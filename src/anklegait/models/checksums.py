"""The checksum manifest of a model folder: the device runs only files it can trust.

``checksums.json`` (written by :func:`seal`, last, after every other file) lists the SHA-256
of every file of the folder: ``{"format": "anklegait-checksums", "algorithm": "sha256",
"files": {"model.json": "<hex>", ...}}``. :func:`verify` is the one check every reader of a
model folder runs before it reads anything (``models.io.load_model`` for ``evaluate``,
``personalize`` and ``calibrate``; ``runtime.spec.RuntimeModel.from_model_dir`` for
``stream``, ``export``, ``simulate --model`` and ``run --model``):

- a manifest that does not match (a listed file changed, missing, or a file the device runs,
  :data:`DEVICE_FILES`, present but not listed) is refused: :class:`ModelIntegrityError`
  naming the file;
- a folder without a manifest (saved before manifests existed) loads, with an
  :class:`UnverifiedModelWarning` saying how to seal it (``anklegait seal-model``); its
  weights are still checked for non-finite values by the readers.

This module imports neither torch nor numpy.
"""

from __future__ import annotations

import hashlib
import json
import warnings
from pathlib import Path
from typing import Any

from anklegait._json import write_json
from anklegait.errors import AnkleGaitError

CHECKSUM_FILE = "checksums.json"
CHECKSUM_FORMAT = "anklegait-checksums"
#: Files of a model folder that change what the device commands: each must be in the
#: manifest when present.
DEVICE_FILES: tuple[str, ...] = (
    "model.json",
    "weights.safetensors",
    "normalization.json",
    "post_filter.json",
    "event_phase.json",
    "normative.json",
)


class ModelIntegrityError(AnkleGaitError, ValueError):
    """A model folder's files do not match its checksum manifest (or it cannot be read)."""


class UnverifiedModelWarning(UserWarning):
    """A model folder without a checksum manifest was loaded unverified."""


def sha256_file(path: Path) -> str:
    """Hex SHA-256 of the file's bytes."""
    h = hashlib.sha256()
    with path.open("rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def seal(folder: str | Path) -> Path:
    """Write ``folder/checksums.json`` over every regular file of the folder; return it."""
    path = Path(folder)
    files = {
        p.name: sha256_file(p)
        for p in sorted(path.iterdir())
        if p.is_file() and p.name != CHECKSUM_FILE
    }
    manifest = {"format": CHECKSUM_FORMAT, "algorithm": "sha256", "files": files}
    return write_json(path / CHECKSUM_FILE, manifest)


def add_sealed(folder: str | Path, name: str, obj: Any) -> Path:
    """Write ``obj`` as ``folder/name`` (JSON) into a model folder and re-seal its manifest,
    after checking the folder still matches it (a file changed since saving is never
    blessed); a folder without a manifest stays without one. Returns the file's path."""
    path = Path(folder) / name
    sealed = (Path(folder) / CHECKSUM_FILE).is_file()
    if sealed:
        verify(folder)
    write_json(path, obj)
    if sealed:
        seal(folder)
    return path


def _read_manifest(file: Path) -> dict[str, str]:
    try:
        data: Any = json.loads(file.read_text())
    except (OSError, json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ModelIntegrityError(f"{file}: unreadable checksum manifest ({exc})") from exc
    files = data.get("files") if isinstance(data, dict) else None
    if (
        not isinstance(data, dict)
        or data.get("format") != CHECKSUM_FORMAT
        or data.get("algorithm") != "sha256"
        or not isinstance(files, dict)
        or not all(isinstance(k, str) and isinstance(v, str) for k, v in files.items())
    ):
        raise ModelIntegrityError(
            f"{file}: not an anklegait checksum manifest (fields format, algorithm, files)"
        )
    return dict(files)


def verify(folder: str | Path) -> bool:
    """Check ``folder`` against its manifest: True when it matches, False (with an
    :class:`UnverifiedModelWarning`) when there is none; raise :class:`ModelIntegrityError`
    naming the first file that does not match."""
    path = Path(folder)
    manifest = path / CHECKSUM_FILE
    if not manifest.is_file():
        warnings.warn(
            f"{path}: no {CHECKSUM_FILE} (a model folder saved before checksums); loaded "
            f"unverified. Seal it with 'anklegait seal-model --model {path}' if you trust "
            "its files, or retrain it",
            UnverifiedModelWarning,
            stacklevel=3,
        )
        return False
    files = _read_manifest(manifest)
    for name, digest in files.items():
        file = path / name
        if Path(name).name != name:
            raise ModelIntegrityError(f"{manifest}: entry {name!r} is not a file of the folder")
        if not file.is_file():
            raise ModelIntegrityError(f"{file}: listed in {CHECKSUM_FILE} but missing")
        if sha256_file(file) != digest:
            raise ModelIntegrityError(
                f"{file}: SHA-256 does not match {CHECKSUM_FILE} (the file was changed or "
                "corrupted); the model is refused: retrain or restore it"
            )
    for name in DEVICE_FILES:
        if (path / name).is_file() and name not in files:
            raise ModelIntegrityError(
                f"{path / name}: not in {CHECKSUM_FILE} (added after the model was saved); "
                "the model is refused"
            )
    return True

"""A result computed once and shared on disk by every pytest process (xdist workers, reruns).

``cached(name, key_paths, compute)`` pickles ``compute()`` under the system temp folder in a
file named by a hash of ``name`` and of the size and mtime of every file under
``key_paths`` (data and the source code that produces it): a changed input makes a new
entry, an unchanged one is read back. An ``fcntl`` lock makes concurrent workers wait for
the one that computes.
"""

from __future__ import annotations

import fcntl
import hashlib
import os
import pickle
import tempfile
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import TypeVar

T = TypeVar("T")

CACHE_DIR = Path(tempfile.gettempdir()) / "anklegait-test-cache"


def fingerprint(name: str, key_paths: Iterable[Path]) -> str:
    """Hash of ``name`` and the (path, size, mtime) of every file under ``key_paths``."""
    digest = hashlib.sha256(name.encode())
    for root in key_paths:
        files = sorted(root.rglob("*")) if root.is_dir() else [root]
        for f in files:
            if f.is_file() and "__pycache__" not in f.parts:
                st = f.stat()
                digest.update(f"{f}|{st.st_size}|{st.st_mtime_ns}".encode())
    return digest.hexdigest()[:24]


def cached(name: str, key_paths: Iterable[Path], compute: Callable[[], T]) -> T:
    """``compute()``, or the pickled result of an earlier call with the same fingerprint."""
    CACHE_DIR.mkdir(parents=True, exist_ok=True)
    path = CACHE_DIR / f"{name}-{fingerprint(name, key_paths)}.pkl"
    with open(path.with_suffix(".lock"), "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if path.exists():
            with open(path, "rb") as fh:
                value: T = pickle.load(fh)
            return value
        value = compute()
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        with open(tmp, "wb") as fh:
            pickle.dump(value, fh, protocol=pickle.HIGHEST_PROTOCOL)
        os.replace(tmp, path)
        return value

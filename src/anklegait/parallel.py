"""Run independent jobs (CV folds, sweeps, FEA designs) serially, in processes, or on Ray.

Results come back in the order of the inputs, so a seeded job list gives identical results
whatever the backend.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from typing import Any, Literal, TypeVar

from anklegait._extras import require
from anklegait.errors import ParameterError

T = TypeVar("T")
R = TypeVar("R")
Backend = Literal["serial", "process", "ray"]
BACKENDS: tuple[str, ...] = ("serial", "process", "ray")


def default_workers() -> int:
    """Worker processes to use by default: the usable CPU count."""
    return max(
        1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1
    )


def parallel_map(
    fn: Callable[[T], R],
    items: Sequence[T],
    backend: str = "process",
    workers: int | None = None,
    ray_address: str | None = None,
) -> list[R]:
    """``[fn(x) for x in items]`` on the chosen backend; ``fn`` must be picklable (module level).

    ``ray_address`` connects to an existing cluster (``"auto"`` or ``"ray://host:port"``);
    without it a local Ray instance is started.
    """
    if backend not in BACKENDS:
        raise ParameterError(f"backend must be one of {BACKENDS}, got {backend!r}")
    items = list(items)
    n = workers or default_workers()
    if backend == "serial" or (backend == "process" and (n <= 1 or len(items) <= 1)):
        return [fn(x) for x in items]
    if backend == "process":
        with ProcessPoolExecutor(max_workers=min(n, len(items))) as pool:
            return list(pool.map(fn, items))
    return _ray_map(fn, items, n, ray_address)


def _ray_map(
    fn: Callable[[Any], Any], items: list[Any], workers: int, address: str | None
) -> list[Any]:
    ray = require("ray", "ray")
    started = False
    if not ray.is_initialized():
        if address:
            ray.init(address=address, ignore_reinit_error=True, log_to_driver=False)
        else:
            ray.init(
                num_cpus=workers,
                include_dashboard=False,
                ignore_reinit_error=True,
                log_to_driver=False,
            )
        started = True
    try:
        remote = ray.remote(fn)
        return list(ray.get([remote.remote(x) for x in items]))
    finally:
        if started:
            ray.shutdown()

"""The demo's runtime stage: what the post-filter does on unseen recordings with faults.

A quick default-architecture network is trained on the synthetic cohort plus the real
subjects outside a seeded hold-out of ``n_test`` real subjects (only synthetic subjects when
there are no real recordings); the filter is fitted on the same training data; the held-out
subjects' trials are replayed sample by sample, clean and with each injected fault
(:data:`anklegait.runtime.effect.CONDITIONS`), without and with the filter. The
computation is the runtime's (``runtime.replay.fit_filter_params``, ``runtime.effect``); this
module only picks the data and the network (moved here from ``runtime/demo.py``: nothing but
the demo uses it). Rendered by :mod:`anklegait.report.sections.runtime`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from anklegait._json import write_json
from anklegait.data.dataset import Dataset
from anklegait.demo._settings import DemoSettingsError
from anklegait.runtime.effect import CONDITIONS, filter_effect, step_delays_ms
from anklegait.runtime.replay import fit_filter_params
from anklegait.runtime.spec import RuntimeModel

#: The quick network of the study (the default architecture, fewer epochs).
QUICK: dict[str, Any] = {"epochs": 3}


@dataclass(frozen=True)
class RuntimeSettings:
    """``network``: the quick network's settings (:data:`QUICK`; a tiny run's are
    :data:`anklegait.demo.gait.TINY_OURS`); ``n_test``: held-out subjects."""

    network: dict[str, Any] = field(default_factory=lambda: dict(QUICK))
    n_test: int = 3

    def __post_init__(self) -> None:
        if self.n_test < 1:
            raise DemoSettingsError(f"n_test must be >= 1, got {self.n_test}")
        if not isinstance(self.network, dict):
            raise DemoSettingsError(f"network must be a dict, got {self.network!r}")

    @classmethod
    def preset(cls, *, full: bool = False, tiny: bool = False) -> RuntimeSettings:
        """:data:`QUICK` (quick and ``--full`` alike), or the tiny run's network."""
        from anklegait.demo.gait import TINY_OURS

        return cls(network=dict(TINY_OURS)) if tiny else cls()


def held_out(ds: Dataset, n_test: int, seed: int) -> tuple[Dataset, Dataset]:
    """``(train, test)``: ``n_test`` seeded subjects of ``ds`` held out."""
    subjects = np.array(ds.subjects)
    rng = np.random.default_rng(seed)
    test = set(rng.choice(subjects, size=min(n_test, len(subjects) - 1), replace=False))
    mask = ds.frame["subject"].astype(str).isin(test).to_numpy()
    return ds.select(~mask), ds.select(mask)


def runtime_study(
    synth: Dataset,
    real: Dataset | None,
    workdir: Path,
    seed: int = 0,
    n_test: int = 3,
    network: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """Train, fit the filter, replay; write ``workdir/runtime_study.json``; return it.
    ``network`` replaces :data:`QUICK` (e.g. the demo's tiny settings)."""
    quick = dict(QUICK if network is None else network)
    t0 = time.perf_counter()
    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    if real is not None:
        real_train, test = held_out(real, n_test, seed)
        train = Dataset.concat([synth, real_train])
        source = "real recordings"
    else:
        train, test = held_out(synth, n_test, seed)
        source = "synthetic cohort"
    from anklegait.models.estimator import network_estimator

    est = network_estimator(seed=seed, **quick).fit(train)
    model = RuntimeModel.from_estimator(est)
    params = fit_filter_params(model, train)
    model = model.with_post_filter(params.to_dict())
    model.save(workdir / "runtime_model.npz")
    rows = filter_effect(model, params, test, seed=seed, conditions=CONDITIONS)
    study = {
        "source": source,
        "test_subjects": test.subjects,
        "n_test_samples": len(test.frame),
        "network": {"arch": model.arch, **quick, "macs": model.macs, "seed": seed},
        "filter": params.to_dict(),
        "step_delay_ms": step_delays_ms(params),
        "rows": rows,
        "median_step_us": rows[0]["median_step_us"],
        "max_step_us": max(r["max_step_us"] for r in rows),
        "wall_s": time.perf_counter() - t0,
    }
    write_json(workdir / "runtime_study.json", study)
    return study


def run_runtime(
    settings: RuntimeSettings,
    synth: Dataset,
    real: Dataset | None,
    workdir: Path,
    seed: int = 0,
) -> dict[str, Any]:
    """The stage: :func:`runtime_study` with the settings' network and hold-out."""
    return runtime_study(
        synth, real, workdir, seed=seed, n_test=settings.n_test, network=settings.network
    )

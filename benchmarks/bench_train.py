"""Training speed: in-memory slicing vs a DataLoader, the paper protocol's cost, ``anklegait cv``.

1. One epoch of the paper network (width 64) on 1 million samples, batch 512, one torch
   thread: our loop (index slices of in-memory tensors) vs a plain ``DataLoader`` over a
   ``TensorDataset`` (shuffle, batch 512) — their ratio.
2. The paper's full protocol (5 folds x 200 epochs, batch 512) on the default synthetic
   cohort: a few epochs of one fold are *measured* and the total is *extrapolated*
   (x epochs x folds / parallel workers); the JSON says so.
3. Wall time and peak memory (max RSS of the child) of ``anklegait cv`` on the default
   cohort, with a reduced epoch count (stated).

Run: ``python benchmarks/bench_train.py [--quick]``; writes benchmarks/results/bench_train.json.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path
from typing import Any

import torch
from torch.utils.data import DataLoader, TensorDataset

from anklegait.models.features import Normalizer
from anklegait.models.networks import PAPER, build_network
from anklegait.models.training import _epoch_order, _one_epoch, make_optimizer

RESULTS = Path(__file__).resolve().parent / "results" / "bench_train.json"


def _paper_net() -> tuple[torch.nn.Module, torch.optim.Optimizer]:
    torch.manual_seed(0)
    net = build_network(PAPER, Normalizer((0.0,) * 4, (1.0,) * 4))
    return net, make_optimizer(net, PAPER)


def epoch_ours(x: torch.Tensor, y: torch.Tensor) -> float:
    """Seconds for one epoch of our in-memory loop."""
    net, opt = _paper_net()
    gen = torch.Generator().manual_seed(0)
    t0 = time.perf_counter()
    order = _epoch_order(len(x), 0, None, gen)
    _one_epoch(net, opt, x, y, order, PAPER.batch_size, gen)  # type: ignore[arg-type]
    return time.perf_counter() - t0


def epoch_dataloader(x: torch.Tensor, y: torch.Tensor) -> float:
    """Seconds for one epoch of a plain DataLoader loop (same network and optimiser)."""
    net, opt = _paper_net()
    loader = DataLoader(
        TensorDataset(x, y),
        batch_size=PAPER.batch_size,
        shuffle=True,
        generator=torch.Generator().manual_seed(0),
    )
    t0 = time.perf_counter()
    for xb, yb in loader:
        mid, final = net(xb)
        loss = net.loss(mid, final, yb)  # type: ignore[operator]
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
    return time.perf_counter() - t0


def bench_epoch(n: int) -> dict[str, Any]:
    """Part 1."""
    g = torch.Generator().manual_seed(0)
    x = torch.randn(n, 6, generator=g)
    y = torch.randn(n, 4, generator=g)
    ours = epoch_ours(x, y)
    loader = epoch_dataloader(x, y)
    return {
        "n_samples": n,
        "ours_s": ours,
        "dataloader_s": loader,
        "speedup": loader / ours,
    }


def bench_paper_protocol(measure_epochs: int, workers: int) -> dict[str, Any]:
    """Part 2: measure a few paper epochs on one fold of the default cohort, extrapolate."""
    from anklegait.data.synth import synthesize_cohort
    from anklegait.evaluation.cv import make_folds
    from anklegait.models.estimator import NetworkEstimator
    from anklegait.models.networks import default_config

    ds = synthesize_cohort(seed=0)
    test = make_folds(ds.frame, 5, "frames", seed=0)[0]
    train = ds.select(~test)
    t0 = time.perf_counter()
    est = NetworkEstimator(config=default_config("paper", epochs=measure_epochs), seed=0).fit(train)
    fit_s = time.perf_counter() - t0
    per_epoch = fit_s / measure_epochs
    total = per_epoch * 200 * 5 / workers
    return {
        "cohort_samples": len(ds.frame),
        "fold_train_samples": est.n_train_,
        "measured_epochs": measure_epochs,
        "measured_s": fit_s,
        "s_per_epoch": per_epoch,
        "workers": workers,
        "extrapolated_total_s": total,
        "extrapolated": True,
        "target_s": 1800.0,
        "meets_target": total < 1800.0,
    }


def bench_cv_command(epochs: int) -> dict[str, Any]:
    """Part 3: ``anklegait cv`` on the default cohort in a child process."""
    from anklegait.data.dataset import write_dataset
    from anklegait.data.synth import synthesize_cohort

    with tempfile.TemporaryDirectory() as tmp:
        data = write_dataset(synthesize_cohort(seed=0), Path(tmp) / "synth")
        exe = str(Path(sys.executable).parent / "anklegait")
        cmd = [exe, "cv", "--data", str(data), "--folds", "5", "--split", "subjects"]
        cmd += ["--epochs", str(epochs), "--json", str(Path(tmp) / "cv.json")]
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True, env={**os.environ, "COLUMNS": "100"})
        wall = time.perf_counter() - t0
        doc = json.loads((Path(tmp) / "cv.json").read_text())
    peak_kb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    return {
        "command": " ".join(["anklegait", *cmd[1:]]),
        "epochs": epochs,
        "wall_s": wall,
        "peak_rss_mib_largest_child": peak_kb / 1024.0,
        "pooled_rmse": doc["pooled"]["rmse"],
    }


def main() -> None:
    """Run the three parts, print a table, write the JSON."""
    parser = argparse.ArgumentParser()
    parser.add_argument("--quick", action="store_true", help="100k samples, 1 epoch")
    args = parser.parse_args()
    torch.set_num_threads(1)
    tracemalloc.start()
    n = 100_000 if args.quick else 1_000_000
    results: dict[str, Any] = {"torch_threads": 1, "cpu_count": os.cpu_count()}
    results["epoch"] = bench_epoch(n)
    results["paper_protocol"] = bench_paper_protocol(1 if args.quick else 3, workers=2)
    results["cv_command"] = bench_cv_command(1 if args.quick else 3)
    results["tracemalloc_peak_mib_parent"] = tracemalloc.get_traced_memory()[1] / 2**20
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(json.dumps(results, indent=2))
    _print(results)


def _print(r: dict[str, Any]) -> None:
    from rich.console import Console
    from rich.table import Table

    t = Table(title="bench_train")
    t.add_column("measure")
    t.add_column("value", justify="right")
    e, p, c = r["epoch"], r["paper_protocol"], r["cv_command"]
    t.add_row(f"paper net, 1 epoch on {e['n_samples']:,} samples, ours (s)", f"{e['ours_s']:.2f}")
    t.add_row("same with a plain DataLoader (s)", f"{e['dataloader_s']:.2f}")
    t.add_row("speed-up (DataLoader / ours)", f"{e['speedup']:.2f}x")
    t.add_row(
        f"paper protocol: s/epoch on {p['fold_train_samples']:,} samples", f"{p['s_per_epoch']:.2f}"
    )
    t.add_row(
        f"paper protocol 5x200 epochs, {p['workers']} workers (EXTRAPOLATED, min)",
        f"{p['extrapolated_total_s'] / 60:.1f}",
    )
    t.add_row(f"anklegait cv, 5 folds x {c['epochs']} epochs: wall (s)", f"{c['wall_s']:.1f}")
    t.add_row("  peak RSS of a child (MiB)", f"{c['peak_rss_mib_largest_child']:.0f}")
    t.add_row("parent tracemalloc peak (MiB)", f"{r['tracemalloc_peak_mib_parent']:.0f}")
    Console().print(t)
    print(f"wrote {RESULTS}")


if __name__ == "__main__":
    main()

"""Real-time commands: ``stream`` (replay a dataset through the streaming estimator).

``anklegait export`` (C / ONNX for the board) registers here too (``register``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import typer

from anklegait.cli._common import (
    MODEL_HELP,
    fail,
    model_path,
    require_stage2_table,
    stage2_option,
    write_json,
)


def stream(
    model: Path = typer.Option(
        ...,
        "--model",
        callback=model_path,
        help="Model folder or .npz runtime model; " + MODEL_HELP,
    ),
    data: list[Path] = typer.Option(..., "--data", help="Dataset folder; repeat to pool."),
    use_filter: bool = typer.Option(
        True, "--filter/--no-filter", help="Apply the Lipschitz post-filter (seed §IV.B)."
    ),
    fit_filter: list[Path] | None = typer.Option(
        None,
        "--fit-filter",
        help="Training dataset folder(s) to fit the filter's bounds on (needed when the model "
        "stores none; never the data being replayed).",
    ),
    inject: str = typer.Option(
        "", "--inject", help="Faults to inject: comma list of noise, spikes, drops, nans."
    ),
    seed: int = typer.Option(0, "--seed", help="Seed of the injected faults."),
    stale_after_s: float = typer.Option(
        0.05, "--stale-after-s", help="Health turns stale after this long without an estimate."
    ),
    json_out: Path | None = typer.Option(None, "--json", help="Write the metrics JSON here."),
    save_runtime: Path | None = typer.Option(
        None, "--save-runtime", help="Write the runtime model (.npz, with the filter) here."
    ),
    event_phase_from: list[Path] | None = typer.Option(
        None,
        "--event-phase-from",
        help="Labelled dataset folder(s) to fit the shank-event timer on (their recordings; "
        "all rows when there are only synthetic ones, as train --event-phase does); the "
        "streamed phase is then blended with the time since the last shank event "
        "(docs/models.md; never the data being replayed; --save-runtime keeps it for the C "
        "export).",
    ),
    event_phase_weight: float = typer.Option(
        0.7, "--event-phase-weight", help="Share of the event-timed phase in the blend (0-1)."
    ),
    speed_tau_s: float = typer.Option(
        1.5,
        "--speed-tau-s",
        help="Time constant (s) of the output speed's average, as evaluate's (0: off).",
    ),
    stage2: str = stage2_option(),
) -> None:
    """Replay datasets sample by sample through the streaming estimator; print the metrics,
    the rejected sample count and the worst-case step time."""
    from anklegait.data.schema import DataFormatError
    from anklegait.errors import AnkleGaitError

    try:
        event = (event_phase_from, event_phase_weight) if event_phase_from else None
        _stream(
            model,
            data,
            use_filter,
            fit_filter,
            inject,
            seed,
            stale_after_s,
            json_out,
            save_runtime,
            event,
            speed_tau_s,
            stage2,
        )
    except (AnkleGaitError, DataFormatError, ValueError) as exc:
        fail(exc)


def _stream(
    model: Path,
    data: list[Path],
    use_filter: bool,
    fit_filter: list[Path] | None,
    inject: str,
    seed: int,
    stale_after_s: float,
    json_out: Path | None,
    save_runtime: Path | None,
    event_phase: tuple[list[Path], float] | None = None,
    speed_tau_s: float = 1.5,
    stage2: str = "network",
) -> None:
    from anklegait.cli.models import load_datasets, print_metrics
    from anklegait.evaluation.metrics import compute_metrics
    from anklegait.runtime.filter import FilterParams
    from anklegait.runtime.inject import Injection
    from anklegait.runtime.replay import fit_filter_params, replay
    from anklegait.runtime.spec import RuntimeModelError, load_runtime_model

    injection = Injection.parse(inject)
    rm = load_runtime_model(model)
    require_stage2_table(rm, stage2, model)
    if fit_filter:
        rm = rm.with_post_filter(fit_filter_params(rm, load_datasets(fit_filter)).to_dict())
    if use_filter and rm.post_filter is None:
        raise RuntimeModelError(
            f"{model}: the model stores no post-filter bounds; pass --fit-filter TRAINING_DATA "
            "or --no-filter"
        )
    if event_phase:
        rm = rm.with_event_phase(_event_phase(load_datasets(event_phase[0]), event_phase[1]))
    if save_runtime:
        rm.save(save_runtime)
    params: FilterParams | bool = (
        FilterParams.from_dict(rm.post_filter) if use_filter and rm.post_filter else False
    )
    ds = load_datasets(data)
    res = replay(
        rm,
        ds,
        post_filter=params,
        inject=injection,
        seed=seed,
        stale_after_s=stale_after_s,
        speed_tau_s=speed_tau_s,
        stage2=stage2,
    )
    metrics: dict[str, Any] = compute_metrics(ds.frame, res.pred)
    metrics.update(res.summary())
    metrics.update(
        {
            "model": str(model),
            "filter": bool(params),
            "speed_tau_s": speed_tau_s,
            "stage2": stage2,
            "event_phase": rm.event_phase,
            "inject": list(injection.kinds),
            "seed": seed,
        }
    )
    # evaluate's table printer (in cli.models after the presentation refactor)
    print_metrics(metrics, title=f"stream {model} on {', '.join(map(str, data))}")
    typer.echo(
        f"steps {res.n_steps}, rejected samples {res.rejected_samples}, flagged "
        f"{res.flagged_samples}, dropped {res.dropped_samples}; health {res.health}; "
        f"step time median {res.median_step_us:.1f} us, max {res.max_step_us:.1f} us"
    )
    if json_out:
        write_json(json_out, metrics)


def _event_phase(train: Any, weight: float) -> dict[str, Any]:
    """The event timer fitted as ``anklegait train --event-phase`` fits it (on the
    recordings of ``train``; all rows when it holds only synthetic ones) and the blend
    weight, in the runtime's JSON form."""
    from anklegait.models.phase_fusion import fit_event_phase
    from anklegait.streaming.event_phase import PhaseFusionConfig

    return fit_event_phase(train, PhaseFusionConfig(weight))


def register(app: typer.Typer) -> None:
    """Add the real-time commands to ``app``."""
    app.command("stream")(stream)

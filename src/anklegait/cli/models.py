"""Gait-recognition commands: ``train``, ``evaluate``, ``cv``, ``personalize``.

Their shapes are a contract other tools script against (``docs/models.md``).
"""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any

import typer

from anklegait._extras import require_torch
from anklegait.cli._common import (
    MODEL_HELP,
    backend_option,
    fail,
    model_path,
    print_table,
    write_json,
)
from anklegait.cli.network_options import NetworkOptions, network_options
from anklegait.data.dataset import Dataset, read_datasets

_DATA = typer.Option(..., "--data", help="Dataset folder; repeat to pool several.")


def load_datasets(dirs: list[Path]) -> Dataset:
    """Read and pool dataset folders (:func:`anklegait.data.dataset.read_datasets`: each
    row's ``source`` defaults to its folder name)."""
    return read_datasets(dirs)


def print_metrics(metrics: dict[str, Any], title: str = "metrics", console: Any = None) -> None:
    """Print the per-output table and the relative-error shares of ``metrics``."""
    from anklegait.report.sections.models_tables import (
        METRICS_HEADER,
        RELATIVE_HEADER,
        metrics_table_rows,
        relative_error_rows,
    )

    print_table(METRICS_HEADER, metrics_table_rows(metrics), title, console)
    rel = relative_error_rows(metrics)
    if rel:
        print_table(RELATIVE_HEADER, rel, f"{title}: relative-error shares", console)


@network_options
def train(
    data: list[Path] = _DATA,
    out: Path = typer.Option(..., "--out", help="Model folder to write."),
    seed: int = typer.Option(0, "--seed", help="Seed of weights, hold-out and batches."),
    threads: int = typer.Option(1, "--threads", help="torch threads."),
    event_phase: bool = typer.Option(
        False,
        "--event-phase/--no-event-phase",
        help="Also fit the shank-event timer on the training recordings and write "
        "event_phase.json: evaluate, stream and export then blend its phase in "
        "(docs/models.md; helps population models, not fine-tuned ones).",
    ),
    event_phase_weight: float = typer.Option(
        0.7, "--event-phase-weight", help="Share of the event-timed phase in the blend (0-1)."
    ),
    post_filter: bool = typer.Option(
        True,
        "--post-filter/--no-post-filter",
        help="Fit the seed's Lipschitz post-filter on the training data and write "
        "post_filter.json, which stream, export, simulate, run and evaluate then apply as "
        "the device does.",
    ),
    network: NetworkOptions = NetworkOptions(),
) -> None:
    """Train a network on one or more datasets and save it as a model folder: the weights,
    the post-filter the device runs, the normative table (normative.json, for --stage2
    normative) and, with --event-phase, the shank-event timer."""
    require_torch("anklegait train")
    from anklegait.models.io import save_model
    from anklegait.models.phase_fusion import fit_event_phase, save_event_phase
    from anklegait.streaming.event_phase import PhaseFusionConfig

    ds = load_datasets(data)
    fusion = PhaseFusionConfig(event_phase_weight) if event_phase else None
    est = network.estimator(seed, threads, progress=True).fit(ds)
    save_model(est, out)
    best = min(h["val_loss"] for h in est.history_)
    typer.echo(
        f"trained {est.config_.arch} on {est.n_train_} samples ({est.n_val_} validation); "
        f"best validation loss {best:.4g}; saved to {out}"
    )
    if post_filter:
        _save_training_filter(est, ds, out)
    _save_normative(ds, data, out)
    if fusion is not None:
        params = fit_event_phase(ds, fusion)
        path = save_event_phase(out, params)
        typer.echo(
            f"event timer: {params['event_kind']} of the shank rate at "
            f"{params['event_phase_pct']:.1f} % of the stride, weight {fusion.weight}; "
            f"wrote {path}"
        )


def _save_training_filter(est: Any, ds: Dataset, out: Path) -> None:
    """Fit the post-filter for a freshly trained model and store it in its folder."""
    from anklegait.runtime.replay import fit_filter_params
    from anklegait.runtime.spec import RuntimeModel, RuntimeModelError, save_post_filter

    try:
        rm = RuntimeModel.from_estimator(est)
    except RuntimeModelError as exc:  # a research config the device cannot run
        typer.echo(f"post-filter: not fitted, the streaming runtime cannot run this model ({exc})")
        return
    params = fit_filter_params(rm, ds)
    path = save_post_filter(out, params.to_dict())
    lip = ", ".join(f"{v:.4g}" for v in params.lipschitz)
    typer.echo(
        f"post-filter: bounds {lip} (phase %/s, speed m/s², angle deg/s, velocity deg/s²), "
        f"test jitter {params.jitter_scale:g} x the training fit's, false rejections "
        f"{100 * (params.false_rejection_rate or 0.0):.2f} % of the training samples; "
        f"wrote {path}"
    )


def _save_normative(ds: Dataset, data: list[Path], out: Path) -> None:
    """The normative table of ``ds`` (the training data) into the model folder ``out``."""
    from anklegait.runtime.normative import NormativeTable

    try:
        table = NormativeTable.from_dataset(ds, provenance={"data": [str(d) for d in data]})
    except ValueError as exc:  # no labelled samples
        typer.echo(f"normative table: not written ({exc})")
        return
    path = table.save(out)
    lv = table.speed_levels_mps
    typer.echo(
        f"normative table: {table.n_bins} phase bins x {table.n_levels} speed levels "
        f"({lv[0]:.1f}-{lv[-1]:.1f} m/s) of the training data's mean ankle (used with "
        f"--stage2 normative); wrote {path}"
    )


def normative_cmd(
    model: Path = typer.Option(
        ..., "--model", help="Model folder to add normative.json to (sealed again)."
    ),
    data: list[Path] = _DATA,
) -> None:
    """Add the normative table (normative.json) to an existing model folder without
    retraining: the mean ankle angle and velocity of DATA (the model's training data, as
    train writes it) on 50 phase bins x 0.1 m/s speed levels, which stream, export,
    simulate and run read with --stage2 normative."""
    from anklegait.data.schema import DataFormatError
    from anklegait.errors import AnkleGaitError
    from anklegait.runtime.spec import RuntimeModel

    try:
        if not model.is_dir():
            raise AnkleGaitError(f"--model: {model} is not a model folder")
        RuntimeModel.from_model_dir(model)  # a model folder that verifies
        _save_normative(load_datasets(data), data, model)
    except (AnkleGaitError, DataFormatError, ValueError) as exc:
        fail(exc)


def evaluate(
    model: Path = typer.Option(
        ..., "--model", callback=model_path, help="Model folder; " + MODEL_HELP
    ),
    data: list[Path] = _DATA,
    json_out: Path | None = typer.Option(None, "--json", help="Write the metrics JSON here."),
    use_filter: bool = typer.Option(
        True,
        "--filter/--no-filter",
        help="Score as the device runs it: a folder with post_filter.json (train writes one) "
        "through the streaming runtime and its post-filter, one without it after the causal "
        "speed/phase smoother (streaming/smoothing.py); --no-filter scores the raw network.",
    ),
    speed_tau_s: float | None = typer.Option(
        None, "--speed-tau-s", help="Speed smoothing time constant (s; default the documented)."
    ),
    calibration: Path | None = typer.Option(
        None, "--calibration", help="A wearer's clinic calibration JSON (anklegait calibrate)."
    ),
    use_event_phase: bool = typer.Option(
        True,
        "--event-phase/--no-event-phase",
        help="Blend the shank-event timer's phase in when the model folder has "
        "event_phase.json (as the runtime does); --no-event-phase scores the network's.",
    ),
) -> None:
    """Evaluate a saved model on labelled data; print a table and write the metrics JSON."""
    require_torch("anklegait evaluate")
    from anklegait.evaluation.metrics import compute_metrics
    from anklegait.models.base import OutOfRangeWarning
    from anklegait.models.io import load_model
    from anklegait.models.phase_fusion import apply_event_phase, load_event_phase
    from anklegait.runtime.spec import POST_FILTER_FILE
    from anklegait.streaming.smoothing import SmootherConfig, smooth_predictions

    est = load_model(model)
    try:
        event = load_event_phase(model) if use_event_phase else None
    except ValueError as exc:
        fail(exc)
    ds = load_datasets(data)
    smoother = SmootherConfig() if speed_tau_s is None else SmootherConfig(speed_tau_s=speed_tau_s)
    device = use_filter and (model / POST_FILTER_FILE).is_file()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", OutOfRangeWarning)
        if device:  # the device's own code path: the streaming runtime with its post-filter
            pred = _device_predictions(model, ds, smoother.speed_tau_s, event is not None)
            est.check_speed_range(ds.frame, pred)  # the warnings predict() gives
        else:
            pred = est.predict(ds)
    if use_filter and not device:
        pred = smooth_predictions(ds.frame, pred, smoother)
    if event is not None and not device:
        pred = apply_event_phase(ds, pred, event)
    if calibration is not None:
        from anklegait.models.calibration import load_calibration

        pred = load_calibration(calibration).apply(pred)
    flagged = [str(w.message) for w in caught if issubclass(w.category, OutOfRangeWarning)]
    for msg in flagged:
        typer.echo(f"WARNING: {msg}", err=True)
    metrics = compute_metrics(ds.frame, pred)
    metrics["warnings"] = flagged
    metrics["model"] = str(model)
    metrics["filter"] = smoother.to_dict() if use_filter else None
    metrics["post_filter"] = str(model / POST_FILTER_FILE) if device else None
    metrics["calibration"] = str(calibration) if calibration else None
    metrics["event_phase"] = event
    print_metrics(metrics, title=f"{model} on {', '.join(map(str, data))}")
    if device:
        typer.echo(
            f"scored as the device runs it: the streaming runtime with {model}/"
            f"{POST_FILTER_FILE} (--no-filter scores the network's raw output)"
        )
    if event is not None:
        typer.echo(
            f"phase: the network's blended with the shank-event timer ({model}/event_phase.json, "
            f"weight {event['weight']}); --no-event-phase scores the network's alone"
        )
    if json_out:
        write_json(json_out, metrics)


def _device_predictions(model: Path, ds: Dataset, speed_tau_s: float, use_event_phase: bool) -> Any:
    """What the streaming runtime outputs for ``ds`` with the folder's post-filter."""
    from anklegait.runtime.filter import FilterParams
    from anklegait.runtime.replay import replay
    from anklegait.runtime.spec import RuntimeModel

    rm = RuntimeModel.from_model_dir(model)
    if not use_event_phase:
        rm = rm.with_event_phase(None)
    assert rm.post_filter is not None
    params = FilterParams.from_dict(rm.post_filter)
    return replay(rm, ds, post_filter=params, speed_tau_s=speed_tau_s).pred


@network_options
def cv(
    data: list[Path] = _DATA,
    folds: int = typer.Option(5, "--folds", help="Number of folds."),
    split: str = typer.Option("subjects", "--split", help="frames | trials | subjects."),
    json_out: Path | None = typer.Option(None, "--json", help="Write the CV JSON here."),
    backend: str = backend_option(),
    workers: int | None = typer.Option(None, "--workers", help="Parallel workers."),
    ray_address: str | None = typer.Option(None, "--ray-address", help="Existing Ray cluster."),
    test_source: list[str] | None = typer.Option(
        None,
        "--test-source",
        help="Test only on rows whose source contains this (repeatable), e.g. the real "
        "data's folder name; other rows always train.",
    ),
    personalize: bool = typer.Option(
        False, "--personalize", help="Also run the 40/60 personalisation protocol per fold."
    ),
    refit_template: bool = typer.Option(
        False,
        "--refit-template",
        help="Strict unseen-subject protocol: drop the synthetic rows, and in every fold "
        "re-fit the synthetic template on the training real subjects and synthesise the "
        "default cohort from it (folds over real subjects). Its summary rows score all "
        "trials and, apart, those inside the specified 0.5-5 m/s; with --personalize also "
        "the stride-to-stride floor of the ankle (docs/models.md).",
    ),
    seed: int = typer.Option(0, "--seed", help="Seed of folds and training."),
    repeats: int = typer.Option(
        1,
        "--repeats",
        min=1,
        help="With --refit-template: run the strict protocol on this many fold splits "
        "(seeds --seed, --seed+1, ...; each as its own --seed run) and summarise every "
        "row over them: mean, minimum and maximum, splits meeting each target, population vs "
        "oracle per split.",
    ),
    use_filter: bool = typer.Option(
        True,
        "--filter/--no-filter",
        help="With --refit-template: score after the causal speed/phase smoother (as the "
        "device runs); --no-filter scores the raw network output.",
    ),
    coupling: float = typer.Option(
        0.0,
        "--ankle-shank-coupling",
        help="With --refit-template: each fold's synthetic walkers get K x their shank "
        "offset added to their ankle angle (deg per deg; 0: off, the default; see "
        "'anklegait data synth --help').",
    ),
    network: NetworkOptions = NetworkOptions(),
) -> None:
    """k-fold cross-validation; pooled and per-fold metrics."""
    require_torch("anklegait cv")
    from rich.console import Console

    from anklegait.evaluation.cv import SPLITS, cross_validate
    from anklegait.report.sections.models_tables import FOLD_SUMMARY_HEADER, fold_summary_rows

    if split not in SPLITS:
        raise typer.BadParameter(
            f"{split!r} is not one of {', '.join(SPLITS)}", param_hint="--split"
        )
    ds = load_datasets(data)
    est = network.estimator(seed)
    console = Console()
    if refit_template:
        if split != "subjects":
            raise typer.BadParameter(
                "--refit-template folds over real subjects: use --split subjects"
            )
        opts = _strict_options(use_filter, personalize)
        synth = {"ankle_shank_coupling": coupling} if coupling else None
        if repeats > 1:
            _repeated_cv(
                ds, est, folds, seed, repeats, backend, workers, json_out, console, opts, synth
            )
            return
        _refit_template_cv(ds, est, folds, seed, backend, workers, json_out, console, opts, synth)
        return
    if repeats > 1:
        raise typer.BadParameter(
            "needs --refit-template (the strict protocol)", param_hint="--repeats"
        )
    with console.status(f"{folds}-fold CV ({split}) of {network.arch} on backend {backend}"):
        res = cross_validate(
            est,
            ds,
            folds=folds,
            split=split,
            seed=seed,
            backend=backend,
            workers=workers,
            test_source=test_source,
            ray_address=ray_address,
            personalize=personalize,
        )
    print_metrics(
        res.merged["pooled"], title=f"CV {split}, {network.arch}: pooled", console=console
    )
    print_table(
        FOLD_SUMMARY_HEADER,
        fold_summary_rows(res.merged),
        "per-fold",
        console,
    )
    if res.personal:
        print_metrics(res.personal["population"], "population, last 60 %", console)
        print_metrics(res.personal["personalized"], "personalised (first 40 %)", console)
    console.print(f"wall time {res.wall_s:.1f} s")
    if json_out:
        write_json(json_out, res.to_json())


def _refit_template_cv(
    ds: Dataset,
    est: Any,
    folds: int,
    seed: int,
    backend: str,
    workers: int | None,
    json_out: Path | None,
    console: Any,
    options: Any = None,
    synth_kwargs: dict[str, Any] | None = None,
) -> None:
    from anklegait.evaluation.strict.folds import refit_template_cv
    from anklegait.report.sections.models_tables import FOLD_SUMMARY_HEADER, fold_summary_rows

    with console.status(f"{folds}-fold CV over real subjects, template re-fitted per fold"):
        res = refit_template_cv(
            est, ds, folds, seed, backend, workers, synth_kwargs=synth_kwargs, options=options
        )
    print_metrics(res["pooled"], title="CV, template re-fitted per fold: pooled", console=console)
    print_table(FOLD_SUMMARY_HEADER, fold_summary_rows(res), "per-fold", console)
    if "strict" in res:
        from anklegait.report.sections.models_tables import STRICT_HEADER, strict_rows

        print_table(STRICT_HEADER, strict_rows(res["strict"]), "strict rows, 95 % CI", console)
    console.print(f"wall time {res['wall_s']:.1f} s")
    if json_out:
        write_json(json_out, res)


def _repeated_cv(
    ds: Dataset,
    est: Any,
    folds: int,
    seed: int,
    repeats: int,
    backend: str,
    workers: int | None,
    json_out: Path | None,
    console: Any,
    options: Any,
    synth_kwargs: dict[str, Any] | None,
) -> None:
    from anklegait.evaluation.strict.repeated import repeated_refit_template_cv, split_seeds
    from anklegait.report.sections import models_tables as mt

    seeds = split_seeds(seed, repeats)
    with console.status(f"strict {folds}-fold CV on {repeats} fold splits (seeds {seeds})"):
        res = repeated_refit_template_cv(
            est, ds, folds, seeds, backend, workers, synth_kwargs, options
        )
    over = res.over_splits
    if over is not None:
        print_table(mt.OVER_SPLITS_HEADER, mt.over_splits_rows(over), "over the splits", console)
        if over.oracle:
            rows = mt.oracle_split_rows(over)
            print_table(mt.ORACLE_SPLITS_HEADER, rows, "population vs oracle", console)
    print_table(mt.SPLIT_HEADER, mt.split_rows(seeds, res.splits), "per split", console)
    console.print(f"wall time {res.wall_s:.1f} s")
    if json_out:
        write_json(json_out, res.to_json())


def _strict_options(use_filter: bool, personalize: bool) -> Any:
    from anklegait.evaluation.strict.folds import StrictOptions
    from anklegait.streaming.smoothing import SmootherConfig

    return StrictOptions(SmootherConfig() if use_filter else None, personalize)


def personalize_cmd(
    model: Path = typer.Option(
        ..., "--model", callback=model_path, help="Trained model folder; " + MODEL_HELP
    ),
    data: list[Path] = _DATA,
    out: Path = typer.Option(..., "--out", help="Personalised model folder to write."),
    epochs: int | None = typer.Option(None, "--epochs", help="Fine-tuning epochs."),
    seed: int = typer.Option(0, "--seed", help="Seed of the fine-tuning."),
    pseudo_labels: str = typer.Option(
        "recorded",
        "--pseudo-labels",
        help="Rows outside complete strides: recorded (population phase, recorded "
        "speed/ankle) | no_angle | off (train on complete strides only).",
    ),
    guard_tail: float = typer.Option(
        0.0,
        "--guard-tail",
        help="Hold out this last share of each trial, keep the population model if it "
        "beats the fine-tune there (0: off).",
    ),
) -> None:
    """Fine-tune a trained model on a calibration recording of one wearer."""
    require_torch("anklegait personalize")
    from anklegait.models.io import load_model, save_model
    from anklegait.models.personalize import PersonalizeConfig, personalize

    est = load_model(model)
    ds = load_datasets(data)
    more: dict[str, Any] = {} if epochs is None else {"epochs": epochs}
    try:
        cfg = PersonalizeConfig(pseudo_unlabelled=pseudo_labels, guard_tail=guard_tail, **more)
    except ValueError as exc:
        raise typer.BadParameter(str(exc)) from exc
    tuned = personalize(est, ds, cfg, seed=seed, progress=True)
    save_model(tuned, out)
    guard = tuned.provenance_["personalized_on"].get("guard")
    kept = f"; guard kept the {guard['kept']}" if guard else ""
    typer.echo(f"personalised {model} on {len(ds.frame)} samples{kept}; saved to {out}")
    _drop_event_phase(model, out)


def _drop_event_phase(model: Path, out: Path) -> None:
    """A fine-tuned model gets no ``event_phase.json``: the blend makes it worse (1.42 ->
    1.50 % on the strict folds, docs/research/event-phase.md); say so when the source model
    had one."""
    from anklegait.streaming.event_phase import EVENT_PHASE_FILE

    stale = out / EVENT_PHASE_FILE
    if stale.is_file():
        stale.unlink()
    if (model / EVENT_PHASE_FILE).is_file():
        typer.echo(
            f"not copied: {EVENT_PHASE_FILE} (the event-timed phase makes fine-tuned models "
            "worse; docs/research/event-phase.md)"
        )


def calibrate_cmd(
    model: Path = typer.Option(
        ..., "--model", callback=model_path, help="Trained (population) model folder; " + MODEL_HELP
    ),
    data: list[Path] = _DATA,
    reference: list[Path] = typer.Option(
        ...,
        "--reference",
        help="Labelled training recordings (not the wearer) for the population's mid-stance "
        "ankle-shank relation; repeatable.",
    ),
    out: Path = typer.Option(..., "--out", help="Calibration JSON to write."),
    no_ankle: bool = typer.Option(False, "--no-ankle", help="Correct the speed only."),
) -> None:
    """Clinic calibration from a short walk at known belt speeds (speed labels only): a
    per-wearer speed line and an ankle offset from the shank's mid-stance inclination."""
    require_torch("anklegait calibrate")
    from anklegait.models.calibration import (
        fit_clinic_calibration,
        midstance_constant,
        save_calibration,
    )
    from anklegait.models.io import load_model
    from anklegait.streaming.smoothing import smooth_predictions

    est = load_model(model)
    ds = load_datasets(data)
    k = None if no_ankle else midstance_constant(load_datasets(reference).frame)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        pred = smooth_predictions(ds.frame, est.predict(ds))
    walk = ds.frame.drop(
        columns=[c for c in ("phase_pct", "ankle_angle_deg", "ankle_velocity_dps") if c in ds.frame]
    )
    cal = fit_clinic_calibration(walk, pred, k)
    save_calibration(cal, out)
    typer.echo(
        f"speed = {cal.speed_gain:.3f} x estimate {cal.speed_offset_mps:+.3f} m/s (belt speeds "
        f"{', '.join(f'{v:g}' for v in cal.speeds_mps)}); ankle offset "
        f"{cal.ankle_offset_deg:+.2f} deg; saved to {out}"
    )


def seal_model_cmd(
    model: Path = typer.Option(..., "--model", help="Model folder to seal."),
) -> None:
    """Write the checksum manifest (checksums.json) of a model folder saved before
    manifests existed, after checking that its weights load and are finite; a folder that
    has one is only verified (a changed file stays refused: retrain or restore it)."""
    from anklegait.models.checksums import CHECKSUM_FILE, UnverifiedModelWarning, seal, verify
    from anklegait.runtime.spec import RuntimeModel

    if (model / CHECKSUM_FILE).is_file():
        verify(model)
        typer.echo(f"{model}: already sealed; every file matches {CHECKSUM_FILE}")
        return
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UnverifiedModelWarning)
        RuntimeModel.from_model_dir(model)  # readable, consistent, finite weights
    path = seal(model)
    typer.echo(f"sealed {model}: wrote {path}")


def register(app: typer.Typer) -> None:
    """Add the gait-recognition commands to the root app."""
    app.command("train")(train)
    app.command("evaluate")(evaluate)
    app.command("cv")(cv)
    app.command("personalize")(personalize_cmd)
    app.command("calibrate")(calibrate_cmd)
    app.command("seal-model")(seal_model_cmd)
    app.command("normative")(normative_cmd)

"""``anklegait export``: a trained model as C for the board (or as ONNX)."""

from __future__ import annotations

import importlib
import json
from pathlib import Path
from typing import TYPE_CHECKING, Any

import typer

from anklegait.cli._common import (
    MODEL_HELP,
    fail,
    model_path,
    require_stage2_table,
    stage2_option,
    write_json,
)
from anklegait.errors import AnkleGaitError

if TYPE_CHECKING:
    from anklegait.runtime.export.cgen import StepOptions

FORMATS = ("c", "onnx")
#: --weight-format / --weights-in choices (cgen.WEIGHT_FORMATS / WEIGHT_PLACES; kept here so
#: that --help does not import the exporter).
WEIGHT_FORMATS = ("f32", "q15")
WEIGHT_PLACES = ("auto", "flash", "sram", "ccm")


class ExportError(AnkleGaitError):
    """A bad export request (the message names the option)."""


def check_samples(data: list[Path] | None, n: int, seed: int) -> tuple[Any, Any, str]:
    """``(time_s, imu, source)`` of one trial: the longest of ``data``, or a synthetic one."""
    from anklegait.data.schema import IMU_COLUMNS

    if data:
        from anklegait.cli.models import load_datasets

        frame = load_datasets(data).frame
        where = ", ".join(str(d) for d in data)
    else:
        from anklegait.data.synth.cohort import synthesize_cohort

        frame = synthesize_cohort(1, speeds_mps=(1.25,), ramps=False, seed=seed).frame
        where = f"synthetic trial (no --data; synthesize_cohort seed {seed})"
    keys = ["subject", "trial", "side"]
    sizes = frame.groupby(keys, observed=True).size()
    key: tuple[Any, ...] = tuple(sizes.idxmax())  # type: ignore[arg-type]
    sel = (frame[keys] == list(key)).all(axis=1)
    trial = frame[sel].sort_values("time_s").iloc[:n]
    imu = trial[list(IMU_COLUMNS)].to_numpy(dtype=float)
    source = f"{where}: trial {'/'.join(str(k) for k in key)}, first {len(trial)} samples"
    return trial["time_s"].to_numpy(dtype=float), imu, source


def export(
    model: Path = typer.Option(
        ...,
        "--model",
        callback=model_path,
        help="Model folder or .npz runtime model; " + MODEL_HELP,
    ),
    fmt: str = typer.Option("c", "--format", help="c (C99 for the STM32F427) or onnx."),
    out: Path = typer.Option(..., "--out", help="Output folder (created)."),
    data: list[Path] | None = typer.Option(
        None, "--data", help="Dataset folder for the check (default: a synthetic trial)."
    ),
    samples: int = typer.Option(2000, "--samples", help="Samples of the host check."),
    m4f_samples: int = typer.Option(300, "--m4f-samples", help="Samples run on the M4F."),
    no_m4f: bool = typer.Option(False, "--no-m4f", help="Skip the Cortex-M4F build and run."),
    rate_hz: float = typer.Option(100.0, "--rate-hz", help="Sample rate of the stream (Hz)."),
    speed_tau_s: float = typer.Option(
        1.5,
        "--speed-tau-s",
        help="Time constant (s) of the output speed's average, as evaluate's (0: off).",
    ),
    seed: int = typer.Option(0, "--seed", help="Seed of the synthetic check trial."),
    weight_format: str = typer.Option(
        "q15",
        "--weight-format",
        help="Weights of the C network: q15 (int16 weights and block-scaled activations, "
        "Cortex-M4 smlad kernels: the default, about 3x fewer cycles) or f32 (float32, vfma). "
        "One of: f32, q15.",
    ),
    weights_in: str = typer.Option(
        "auto",
        "--weights-in",
        help="Where the weights live on the board: auto (the default: flash, with as many "
        "q15 row blocks in SRAM as the 32 KB RAM budget leaves room for), flash (all const), "
        "sram or ccm (all in RAM). RAM weights are initialised arrays the firmware's "
        "start-up code copies from flash; they skip the flash wait states and count in "
        "ram_bytes. One of: auto, flash, sram, ccm.",
    ),
    stage2: str = stage2_option(),
) -> None:
    """Export a model: C (header, source, report.json with flash/RAM/cycles) or ONNX."""
    from anklegait.data.schema import DataFormatError

    try:
        from anklegait.runtime.export.cgen import StepOptions

        options = StepOptions(rate_hz=rate_hz, speed_tau_s=speed_tau_s, stage2=stage2)
        if weight_format not in WEIGHT_FORMATS:
            raise ExportError(
                f"--weight-format: must be one of {', '.join(WEIGHT_FORMATS)}, "
                f"got {weight_format!r}"
            )
        if weights_in not in WEIGHT_PLACES:
            raise ExportError(
                f"--weights-in: must be one of {', '.join(WEIGHT_PLACES)}, got {weights_in!r}"
            )
        weights = (weight_format, weights_in)
        _export(model, fmt, out, data, samples, m4f_samples, no_m4f, options, seed, weights)
    except (AnkleGaitError, DataFormatError, ValueError) as exc:
        fail(exc)


def _export(
    model: Path,
    fmt: str,
    out: Path,
    data: list[Path] | None,
    samples: int,
    m4f_samples: int,
    no_m4f: bool,
    options: StepOptions,
    seed: int,
    weights: tuple[str, str] = ("q15", "auto"),
) -> None:
    from anklegait.runtime.spec import load_runtime_model

    if fmt not in FORMATS:
        raise ExportError(f"--format: must be one of {', '.join(FORMATS)}, got {fmt!r}")
    if samples < 1 or m4f_samples < 1:
        raise ExportError("--samples/--m4f-samples: need >= 1")
    rm = load_runtime_model(model)
    if fmt == "onnx" and options.stage2 != "network":
        raise ExportError("--stage2 normative: the ONNX export has the network's stage 2 only")
    require_stage2_table(rm, options.stage2, model)
    out.mkdir(parents=True, exist_ok=True)
    if fmt == "onnx":
        _export_onnx(rm, out)
        return
    from anklegait.runtime.export.cgen import WeightOptions
    from anklegait.runtime.export.report import export_c

    t, imu, source = check_samples(data, samples, seed)
    report = export_c(
        rm,
        out,
        t,
        imu,
        options=options,
        m4f_samples=m4f_samples,
        m4f=not no_m4f,
        check_source=source,
        weights=WeightOptions(*weights),
    )
    _print_report(report, out)


def _export_onnx(rm: Any, out: Path) -> None:
    try:
        mod = importlib.import_module("anklegait.runtime.onnx")
    except ImportError as exc:
        raise ExportError(f"--format onnx: the ONNX exporter is not available ({exc})") from exc
    result = mod.export_onnx(rm, out)
    write_json(out / "report.json", result)
    errors = result.get("max_abs_error", {})
    worst = max((float(v) for v in errors.values()), default=float("nan"))
    typer.echo(f"wrote {result['onnx']} (onnxruntime vs numpy runtime: max |error| {worst:.2e})")


#: The C-vs-Python criterion: |error| per unit of max(1, |value|) (report.max_scaled_error).
_SCALED = "<= 1e-4 x max(1, |value|)"
#: The core's limits per MAC (cycles.CycleModel): one float MAC per 3-cycle vfma, two q15
#: MACs per 1-cycle smlad.
_CORE_LIMIT = {
    "f32": "core limit 3 (1 MAC per 3-cycle vfma)",
    "q15": "core limit 0.5 (2 MACs per smlad cycle)",
}


def _print_report(r: dict[str, Any], out: Path) -> None:
    from anklegait.runtime.export.report import BUDGET

    b = BUDGET
    q15 = r["weight_format"] == "q15"
    vs_python = "quantisation, not a check" if q15 else _SCALED
    rows = [
        ("weights", f"{r['weight_format']} in {r['weights_in']}", _ram_share(r)),
        (
            "weight bytes",
            f"{r['weight_bytes'] / 1024:.1f} KiB",
            f"<= {b.weight_bytes // 1024} KiB flash",
        ),
        ("RAM (static + stack)", _kib(r.get("ram_bytes")), f"<= {b.ram_bytes // 1024} KiB"),
        ("MACs per step", f"{r['macs_per_step']}", ""),
        ("M4F instructions/step", _num(r.get("m4f_instructions_per_step")), ""),
        ("M4F cycles/step", _num(r.get("m4f_cycles_per_step"), ".0f"), ""),
        ("M4F cycles/MAC", _num(r.get("cycles_per_mac"), ".2f"), _CORE_LIMIT[r["weight_format"]]),
        ("M4F step @180 MHz", _num(r.get("m4f_step_ms"), ".3f", " ms"), f"<= {b.step_ms:g} ms"),
        ("host C vs Python (f32)", _num(r["host_max_scaled_error"], ".2e"), vs_python),
        ("M4F vs Python (f32)", _num(r.get("m4f_max_scaled_error"), ".2e"), vs_python),
    ]
    if q15:
        rows.append(
            ("q15 numpy ref = host C", str(r.get("quant_reference_bit_exact")), "bit-exact")
        )
    if r.get("m4f_targets_equal_host") is not None:
        note = "bit-exact" if q15 else "not expected: two FPUs' float32 rounding"
        rows.append(("M4F network = host C", str(r["m4f_targets_equal_host"]), note))
    if r.get("stage2") == "normative":
        rows.insert(
            3,
            (
                "stage 2",
                f"normative, {r['normative_table_bytes'] / 1024:.1f} KiB",
                "table in flash (counts in the flash budget)",
            ),
        )
    for name, value, target in rows:
        typer.echo(f"{name:<24} {value:>14}  {target}")
    if "fits_board" in r:
        typer.echo(
            f"fits the board: {'yes' if r['fits_board'] else 'NO'} {json.dumps(r['fits_budget'])}"
        )
    typer.echo(f"wrote {out}/anklegait_model.h, anklegait_model.c, report.json")


def _ram_share(r: dict[str, Any]) -> str:
    n = r.get("ram_weight_bytes") or 0
    return f"{n / 1024:.1f} KiB of them in RAM" if n else ""


def _kib(v: Any) -> str:
    return "n/a" if v is None else f"{v / 1024:.1f} KiB"


def _num(v: Any, fmt: str = "d", unit: str = "") -> str:
    if v is None:
        return "n/a"
    return f"{int(v) if fmt == 'd' else float(v):{fmt}}{unit}"


def register(app: typer.Typer) -> None:
    """Add the command to the ``anklegait`` app."""
    app.command("export")(export)

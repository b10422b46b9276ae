"""``anklegait data ankle-moment``: the ankle-load template from inverse dynamics."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import typer

from anklegait import __version__
from anklegait.cli._common import fail, write_json


def _table(rows: list[dict[str, Any]], load: Any) -> list[str]:
    """The per-bin peak table, with the template's values at each bin's mean speed."""
    lines = [
        "| speed bin | strides | subjects | mean speed (m/s) | peak plantarflexion moment "
        "(Nm/kg, mean ± sd) | template peak (Nm/kg) | toe-off (%) | template toe-off (%) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        cyc = load.cycle(r["speed_mps"], regime=r["bin"].split()[0])
        sd = "" if r["peak_moment_sd"] != r["peak_moment_sd"] else f" ± {r['peak_moment_sd']:.2f}"
        lines.append(
            f"| {r['bin']} | {r['strides']} | {r['subjects']} | {r['speed_mps']:.2f} | "
            f"{r['peak_moment_nm_per_kg']:.2f}{sd} | {cyc.peak_plantarflexion_moment_nm_per_kg:.2f}"
            f" | {r['toe_off_pct']:.1f} | {cyc.toe_off_pct:.1f} |"
        )
    return lines


def ankle_moment(
    root: Path = typer.Argument(..., help="Folder with MANIFEST.tsv (IK, GRF, models)."),
    out: Path = typer.Option(..., "--out", help="Ankle-load JSON to write."),
    engine: str = typer.Option(
        "auto",
        "--engine",
        help="Inverse dynamics: opensim, builtin, or auto (opensim if installed).",
    ),
    lowpass_hz: float = typer.Option(6.0, "--lowpass-hz", help="Kinematics low-pass (Hz)."),
    compare: str | None = typer.Option(
        None, "--compare", help="Trial id(s), comma-separated: OpenSim vs built-in on each."
    ),
    trials: str | None = typer.Option(
        None, "--trials", help="Only these trial ids (dataset/subject/trial), comma-separated."
    ),
    report: Path | None = typer.Option(None, "--report", help="Also write a JSON report here."),
    allow_outside_root: bool = typer.Option(
        False,
        "--allow-outside-root",
        help="Let MANIFEST.tsv name files outside ROOT (../ or absolute paths; off: refused).",
    ),
) -> None:
    """Derive the biological ankle moment by inverse dynamics from recordings, fit the
    speed-parameterised template (walk and run) and write it for ``anklegait.sim``."""
    from anklegait._extras import MissingExtraError
    from anklegait.data.kinetics import KineticsFitError, fit_ankle_load, peak_table
    from anklegait.data.opensim import read_manifest
    from anklegait.data.opensim.ankle_strides import collect_strides
    from anklegait.data.opensim.inverse_dynamics import compare_engines
    from anklegait.data.opensim.kinematics import ENGINES, resolve_engine
    from anklegait.data.schema import DataFormatError
    from anklegait.sim.ankle_load import AnkleLoad

    if engine not in ENGINES:
        raise typer.BadParameter(f"--engine must be one of {ENGINES}, got {engine!r}")
    try:
        used = resolve_engine(engine)
        specs = everything = read_manifest(root, allow_outside=allow_outside_root)
        if trials:
            wanted = [t.strip() for t in trials.split(",") if t.strip()]
            unknown = sorted(set(wanted) - {s.trial_id for s in specs})
            if unknown:
                raise DataFormatError(f"--trials: not in the manifest: {', '.join(unknown)}")
            specs = [s for s in specs if s.trial_id in wanted]
        by_id = {s.trial_id: s for s in everything}
        to_compare = [t.strip() for t in (compare or "").split(",") if t.strip()]
        unknown = sorted(set(to_compare) - set(by_id))
        if unknown:
            raise DataFormatError(f"--compare: not in the manifest: {', '.join(unknown)}")
        strides, reports, skipped = collect_strides(
            specs, used, lowpass_hz, progress=lambda s: typer.echo(f"  {s.trial_id}", err=True)
        )
        command = (
            f"anklegait data ankle-moment {root} --out {out} --engine {used} "
            f"--lowpass-hz {lowpass_hz:g}" + (f" --trials {trials}" if trials else "")
        )
        source = {
            "kind": "fitted to inverse dynamics of recordings",
            "recordings": sorted(set(strides.trial_id.tolist())),
            "datasets": sorted({t.split("/")[0] for t in strides.trial_id.tolist()}),
            "root": str(root.resolve()),
            "inverse_dynamics": (
                "OpenSim InverseDynamicsTool" if used == "opensim" else "built-in foot Newton-Euler"
            ),
            "lowpass_hz": lowpass_hz,
            "body_mass": "sum of the scaled model's body masses",
            "command": command,
            "anklegait_version": __version__,
        }
        data, lines = fit_ankle_load(strides, source)
        load = AnkleLoad.from_dict(data, str(out))
        load.save(out)
        comparisons = [compare_engines(by_id[tid], lowpass_hz) for tid in to_compare]
    except (DataFormatError, KineticsFitError, MissingExtraError) as exc:
        fail(exc)
    for line in lines:
        typer.echo(line)
    rows = peak_table(strides)
    typer.echo("\n".join(_table(rows, load)))
    for c in comparisons:
        for side in ("right", "left"):
            s = c[side]
            rms, top = s["rms_difference_nm_per_kg"], s["max_difference_nm_per_kg"]
            peaks = s["peak_opensim_nm_per_kg"], s["peak_builtin_nm_per_kg"]
            typer.echo(
                f"{c['trial_id']} {side}: OpenSim vs built-in RMS difference {rms:.4f} Nm/kg "
                f"(max {top:.4f}); peak {peaks[0]:.3f} vs {peaks[1]:.3f} Nm/kg"
            )
    for tid, why in skipped:
        typer.echo(f"skipped {tid}: {why}", err=True)
    typer.echo(f"wrote {out} ({strides.n_strides} strides)")
    if report is not None:
        payload = {"command": command, "fit": lines, "bins": rows, "comparisons": comparisons,
                   "trials": [r.to_dict() for r in reports], "skipped": skipped}  # fmt: skip
        write_json(report, payload, indent=1)


def register(app: typer.Typer) -> None:
    """Add the command to ``anklegait data``."""
    app.command("ankle-moment")(ankle_moment)

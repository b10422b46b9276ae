"""``anklegait drive-train``: which belt ratio, bus voltage and SEA stiffness serve a wearer."""

from __future__ import annotations

import shlex
import sys
import time
from pathlib import Path

import typer
from rich.console import Console

from anklegait.cli._common import fail, print_table, write_json
from anklegait.errors import AnkleGaitError

console = Console()


def _numbers(text: str, flag: str) -> tuple[float, ...]:
    try:
        vals = tuple(float(x) for x in text.split(",") if x.strip())
    except ValueError as exc:
        raise typer.BadParameter(f"comma-separated numbers, got {text!r}", param_hint=flag) from exc
    if not vals:
        raise typer.BadParameter("give at least one value", param_hint=flag)
    return vals


def _stiffnesses(text: str) -> tuple[float | None, ...]:
    out: list[float | None] = []
    for x in text.split(","):
        x = x.strip()
        if x == "rigid":
            out.append(None)
        elif x:
            out.append(_numbers(x, "--stiffnesses")[0])
    return tuple(out)


def drive_train(
    out: Path = typer.Option(
        Path("drive_train"), "--out", help="Folder for the JSON, map, report."
    ),
    speeds: str = typer.Option("0.8,1.2,1.5,3.2,3.9,4.5", "--speeds", help="Speeds (m/s)."),
    teeth: str = typer.Option(
        "54,83,108,135",
        "--belt-teeth",
        help="Ankle-pulley teeth (motor pulley 18; the seed's 83 = 4.61:1).",
    ),
    voltages: str = typer.Option("24,36,48", "--voltages", help="Bus voltages (V)."),
    stiffnesses: str = typer.Option(
        "rigid,22.5,40", "--stiffnesses", help="SEA stack stiffnesses (Nm/deg) or 'rigid'."
    ),
    masses: str = typer.Option("50,75,100", "--body-masses", help="Body masses (kg)."),
    cycles: int = typer.Option(10, "--cycles", min=1, help="Gait cycles per run."),
    seed: int = typer.Option(1, "--seed", help="Seed of the trials."),
    replay_noise: float = typer.Option(
        1.0,
        "--replay-noise",
        help="The label replay's angle noise (deg sd): 1 stands for a "
        "good estimator, 0 isolates the drive train.",
    ),
    backend: str = typer.Option("process", "--backend", help="serial | process | ray"),
    workers: int | None = typer.Option(None, "--workers", min=1, help="Parallel workers."),
) -> None:
    """Sweep the drive train (grid × speeds, pid-ff): walking targets, running demand,
    energy per stride, peak current; write drive_train.json, the map and report/index.html."""
    from anklegait.control.drivetrain import answer_at, grid, sweep, to_json, verdicts
    from anklegait.report import Report
    from anklegait.report.sections.drivetrain import add_drive_train_section

    t0 = time.perf_counter()
    try:
        configs = grid(tuple(int(t) for t in _numbers(teeth, "--belt-teeth")),
                       _numbers(voltages, "--voltages"), _stiffnesses(stiffnesses),
                       _numbers(masses, "--body-masses"))  # fmt: skip
        v = _numbers(speeds, "--speeds")
        console.print(
            f"{len(configs)} configurations × {len(v)} speeds = {len(configs) * len(v)} runs"
        )
        runs = sweep(configs, v, cycles=cycles, seed=seed, backend=backend, workers=workers,
                     replay_noise_deg=replay_noise)  # fmt: skip
    except (AnkleGaitError, ValueError) as exc:
        fail(exc)
    wall = time.perf_counter() - t0
    data = to_json(runs)
    data["wall_s"] = wall
    write_json(out / "drive_train.json", data)
    vs = verdicts(runs)
    print_table(["teeth", "V", "k Nm/°", "kg", "walk ok", "run ok", "walk RMS °", "run work"],
                [[x.config.belt_driven_teeth, x.config.bus_voltage_v,
                  x.config.stiffness_nm_per_deg or "rigid", x.config.body_mass_kg, x.walking_ok,
                  x.running_ok, x.worst_walking_rms_deg, x.least_running_work_fraction]
                 for x in vs], "drive-train sweep", console)  # fmt: skip
    run_speeds = [s for s in v if s >= 2.5 and s <= 4.0]
    if run_speeds:
        mass = 75.0 if 75.0 in {c.body_mass_kg for c in configs} else configs[0].body_mass_kg
        console.print(answer_at(runs, max(run_speeds), mass))
    report = Report(out / "report", title="anklegait drive-train sweep")
    add_drive_train_section(report, runs, "anklegait " + shlex.join(sys.argv[1:]))
    console.print(f"{len(runs)} runs in {wall:.0f} s; wrote {out / 'drive_train.json'}, "
                  f"{report.write()}")  # fmt: skip


def register(root: typer.Typer) -> None:
    """Add ``drive-train`` to the root app."""
    root.command("drive-train")(drive_train)

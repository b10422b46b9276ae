"""``anklegait spec`` and ``anklegait simulate``: the prosthesis' spec sheet and field test."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import typer
from rich.console import Console
from rich.table import Table

from anklegait.cli._common import MODEL_HELP, fail, model_path, stage2_option, write_json
from anklegait.errors import AnkleGaitError

console = Console()

BODY_MASS = typer.Option(75.0, "--body-mass", help="Body mass (kg) scaling the ankle load.")
KT = typer.Option(
    None,
    "--kt",
    help="Motor torque constant (Nm/A, rotor side); default 1/KV100 = 0.0955. The paper's "
    "0.16 = 1/KV60.",
)


def _fmt(v: Any) -> str:
    if isinstance(v, bool):
        return "yes" if v else "NO"
    if isinstance(v, float):
        return f"{v:.4g}"
    return "–" if v is None else str(v)


def _table(title: str, header: list[str], rows: list[list[Any]]) -> None:
    t = Table(title=title)
    for h in header:
        t.add_column(h)
    for r in rows:
        t.add_row(*(_fmt(v) for v in r))
    console.print(t)


def _json(path: Path, data: dict[str, Any]) -> None:
    clean = {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
             for k, v in data.items()}  # fmt: skip
    write_json(path, clean)


def simulate_json(res: Any) -> dict[str, Any]:
    """The ``simulate --json`` document: the metrics (``vs_reference.*`` nested), what the
    run used, the PID gains, the controller's gains and parameters, the config."""
    data: dict[str, Any] = {}
    for k, v in res.metrics.items():
        head, _, tail = k.partition(".")
        if tail:
            data.setdefault(head, {})[tail] = v
        else:
            data[k] = v
    data.update({k: v for k, v in res.used.items() if k != "gains"})
    data["gains"] = res.used["gains"].__dict__
    opt = getattr(res.controller, "optimisation_", None)
    data["controller_gains"] = [float(g) for g in getattr(res.controller, "gains_", [])]
    data["optimisation"] = None if opt is None else opt.__dict__
    data["config"] = res.config.__dict__
    return data


def spec(
    json_out: Path | None = typer.Option(None, "--json", help="Write the spec sheet as JSON."),
    actuator: str = typer.Option("rigid", "--actuator", help="rigid | sea"),
    body_mass: float = BODY_MASS,
    kt: float | None = KT,
) -> None:
    """Derive the seed's Table 1 from the components and check the gait demands."""
    from anklegait.sim.ankle_load import load_ankle_load
    from anklegait.sim.components import default_prosthesis
    from anklegait.sim.spec import (
        DEMAND_HEADER,
        PAPER_TABLE1,
        TABLE1_HEADER,
        demand_rows,
        demands,
        derive_spec,
        table1_rows,
    )

    try:
        p = default_prosthesis(actuator)  # type: ignore[arg-type]
        if kt is not None:
            p = p.with_kt(kt)
        s = derive_spec(p)
        dem = demands(p, load_ankle_load(), body_mass)
    except AnkleGaitError as exc:
        fail(exc)
    _table("Table 1, derived from the components", list(TABLE1_HEADER), table1_rows(s))
    _table(
        f"Demands of the biological ankle ({body_mass:g} kg) vs the design",
        list(DEMAND_HEADER),
        demand_rows(dem),
    )
    console.print(
        f"Paper's Table 1 for comparison: {PAPER_TABLE1}. Kt used: "
        f"{s.torque_constant_nm_per_a:.4f} Nm/A."
    )
    if json_out is not None:
        data = s.as_dict()
        data["body_mass_kg"] = body_mass
        data["demands"] = [d.__dict__ for d in dem]  # type: ignore[assignment]
        _json(json_out, data)


def _model_for(estimator: str | None, model: Path | None) -> str | None:
    """The model a field test streams: the given one, else the shipped one for the network."""
    if model is not None:
        return str(model)
    if estimator in (None, "network"):
        from anklegait.models.pretrained import default_model_dir

        return str(default_model_dir())
    return None


def simulate(
    speed: float = typer.Option(1.2, "--speed", help="Constant speed (m/s)."),
    actuator: str = typer.Option("rigid", "--actuator", help="rigid | sea"),
    cycles: int = typer.Option(30, "--cycles", help="Gait cycles analysed (after 2 warm-up)."),
    seed: int = typer.Option(0, "--seed", help="Seed of the synthetic trial and estimator."),
    json_out: Path | None = typer.Option(None, "--json", help="Write the metrics as JSON."),
    stiffness: float | None = typer.Option(
        None, "--stiffness", help="SEA stack stiffness (Nm/deg); default the seed's 3 × 7.5."
    ),
    controller: str = typer.Option(
        "pid",
        "--controller",
        help="pid (the seed's) | pid-ff (feed-forward + preview + governor) | cascade (SEA) "
        "| impedance.",
    ),
    estimator: str | None = typer.Option(
        None,
        "--estimator",
        help="network (--model, default the shipped model, through the streaming runtime: "
        "the default) | replay (the labels 20 ms late + --replay-noise: the actuator "
        "isolated).",
    ),
    replay_noise: float = typer.Option(
        1.0,
        "--replay-noise",
        help="The replay's smooth angle noise (deg sd, 0-20; velocity 10 deg/s per deg): 1 "
        "stands for a good estimator, 0 isolates the actuator entirely.",
    ),
    sea_feedback: str = typer.Option(
        "output", "--sea-feedback", help="SEA loop: output (encoder − deflection) | motor."
    ),
    model: Path | None = typer.Option(
        None,
        "--model",
        callback=model_path,
        help="Trained model (folder or runtime .npz) for the streaming estimator; " + MODEL_HELP,
    ),
    body_mass: float = BODY_MASS,
    kt: float | None = KT,
    stage2: str = stage2_option(),
    fit_on: str = typer.Option(
        "replay",
        "--fit-on",
        help="What the cascade's and impedance's gains are fitted on (training trials "
        "only): replay (the label replay, against the biological angle) | network (the "
        "--model network's estimates, against the reference it gives).",
    ),
    inertial: str = typer.Option(
        "template",
        "--inertial",
        help="The inertial feed-forward's acceleration (pid-ff, cascade, impedance): "
        "template (the load model's at the estimated phase) | learned (from the "
        "reference's own past strides, per phase bin; the template for the first 2).",
    ),
) -> None:
    """Run the seed's field test on the plant model (one speed, one actuator)."""
    from anklegait.control.fieldtest import PAPER_FIGURES, FieldTestConfig, run_field_test

    try:
        cfg = FieldTestConfig(
            speed_mps=speed, actuator=actuator, cycles=cycles, seed=seed,  # type: ignore[arg-type]
            body_mass_kg=body_mass, stiffness_nm_per_deg=stiffness, kt_nm_per_a=kt,
            controller=controller, estimator=estimator or "network",
            model_path=_model_for(estimator, model),
            sea_feedback=sea_feedback, stage2=stage2, replay_noise_deg=replay_noise,
            fit_on=fit_on, inertial=inertial,
        )  # fmt: skip
        res = run_field_test(cfg)
    except AnkleGaitError as exc:
        fail(exc)
    m = res.metrics
    rows = [[k, v, PAPER_FIGURES.get(k, "")] for k, v in m.items()]
    _table(f"Field test {speed:g} m/s, {actuator}, {res.controller.name}, {cycles} cycles, "
           f"seed {seed}",
           ["metric", "simulated", "paper"], rows)  # fmt: skip
    u = res.used
    console.print(
        f"Kt {u['torque_constant_nm_per_a']:.4f} Nm/A "
        f"(measurement {u['measurement_kt_nm_per_a']:.4f}),"
        f" idle current: calibrated without load ({_idle_text(u['idle_model'])}; the "
        f"seed's constant {u['idle_current_a']:.2f} A), estimator: {u['estimator_name']} "
        f"(latency {u['estimator_latency_s'] * 1e3:.0f} ms), controller: {u['controller']}; "
        f"PID loop: {u['feedback']}, crossover {res.tuning.crossover_rad_s:.0f} rad/s, "
        f"PM {res.tuning.phase_margin_deg:.0f}°."
    )
    if json_out is not None:
        _json(json_out, simulate_json(res))


def _idle_text(m: dict[str, float]) -> str:
    return (f"{m['inertia_a_per_rad_s2']:.3f} A per rad/s², {m['viscous_a_per_rad_s']:.3f} A "
            f"per rad/s, {m['coulomb_a']:.2f} A Coulomb")  # fmt: skip


def register(root: typer.Typer) -> None:
    """Add ``spec`` and ``simulate`` to the root app."""
    root.command("spec")(spec)
    root.command("simulate")(simulate)

"""Which controller tracks best? Every controller and actuator at walking and running speeds.

The issue's protocol: 30 cycles, one seed, the label replay (the actuator isolated), scored
against the biological angle and moment and against the estimator's own reference
(``vs_reference``); gains by each controller's criterion or its seeded optimisation over
training strides (never these). Prints one markdown table per speed group and writes JSON.

Run: ``PYTHONPATH=src python experiments/controller_table.py OUT.json [--cycles 30]
[--seed 1] [--walk 0.8,1.2,1.5] [--run 3.2,3.9,4.5] [--model MODEL] [--replay-noise DEG]``

``--replay-noise 0`` isolates the actuator entirely (the replay's default 1° of smooth noise
is an estimator's error, a floor under the angle RMS error).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from anklegait.control.controllers import CONTROLLERS
from anklegait.control.fieldtest import FieldTestConfig, run_field_test

KEYS = ("delay_pct_cycle", "peak_angle_error_pct", "angle_rms_error_deg",
        "torque_rms_error_pct", "torque_rms_error_pct_constant_idle",
        "spring_torque_rms_error_pct", "work_fraction_delivered",
        "governor_min_scale", "energy_per_stride_j")  # fmt: skip
PAIRS = [
    (a, c) for c in CONTROLLERS for a in ("rigid", "sea") if not (c == "cascade" and a == "rigid")
]


def _speeds(text: str) -> list[float]:
    return [float(x) for x in text.split(",") if x.strip()]


def run(speeds: list[float], cycles: int, seed: int, model: str | None,
        noise_deg: float = 1.0) -> list[dict[str, object]]:  # fmt: skip
    """One row per (speed, actuator, controller)."""
    rows: list[dict[str, object]] = []
    for v in speeds:
        for act, ctrl in PAIRS:
            cfg = FieldTestConfig(speed_mps=v, actuator=act, cycles=cycles, seed=seed,  # type: ignore[arg-type]
                                  controller=ctrl, model_path=model,
                                  replay_noise_deg=noise_deg)  # fmt: skip
            m = run_field_test(cfg).metrics
            row: dict[str, object] = {"speed_mps": v, "actuator": act, "controller": ctrl}
            row.update({k: m.get(k) for k in KEYS})
            row.update({k: v for k, v in m.items() if k.startswith("vs_reference.")})
            rows.append(row)
    return rows


def markdown(rows: list[dict[str, object]]) -> str:
    """The rows as a markdown table (one line per run)."""
    cols = ["speed_mps", "actuator", "controller", *KEYS, "vs_reference.delay_pct_cycle",
            "vs_reference.angle_rms_error_deg"]  # fmt: skip
    out = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for r in rows:
        cells = [f"{x:.3g}" if isinstance(x, float) else ("–" if x is None else str(x))
                 for x in (r.get(c) for c in cols)]  # fmt: skip
        out.append("| " + " | ".join(cells) + " |")
    return "\n".join(out)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", type=Path, help="JSON file to write")
    ap.add_argument("--cycles", type=int, default=30)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--walk", default="0.8,1.2,1.5")
    ap.add_argument("--run", default="3.2,3.9,4.5")
    ap.add_argument("--model", default=None, help="a trained model: the network in the loop")
    ap.add_argument("--replay-noise", type=float, default=1.0, help="replay angle noise (deg)")
    a = ap.parse_args()
    rows = run(_speeds(a.walk) + _speeds(a.run), a.cycles, a.seed, a.model, a.replay_noise)
    a.out.write_text(json.dumps(rows, indent=1))
    print(markdown(rows))


if __name__ == "__main__":
    main()

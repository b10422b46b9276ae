"""The prosthesis in simulation: spec sheet, the seed's field test (Fig. 6), stiffness sweep
(computed by :mod:`anklegait.demo.prosthesis` and the ``control`` and ``sim`` packages)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from anklegait.control.fieldtest import PAPER_FIGURES, FieldTestResult
from anklegait.control.sweep import SweepPoint, best_stiffness
from anklegait.report import Report
from anklegait.sim.spec import DEMAND_HEADER, TABLE1_HEADER, demand_rows, table1_rows

if TYPE_CHECKING:
    from anklegait.demo.prosthesis import ProsthesisResult, SpecResult

FIELD_KEYS = ("delay_pct_cycle", "peak_angle_error_pct", "angle_rms_error_deg",
              "torque_rms_error_pct", "torque_rms_error_pct_constant_idle",
              "torque_peak_error_pct", "power_rms_error_pct", "power_peak_error_pct",
              "peak_current_a", "winding_temp_10min_c",
              "energy_per_stride_j", "battery_time_h", "battery_distance_km",
              "work_fraction_delivered", "governor_min_scale",
              "estimator_angle_rms_error_deg", "realtime_factor")  # fmt: skip


def _fmt(v: Any) -> Any:
    if isinstance(v, bool):
        return "yes" if v else "NO"
    return v


def add_spec_section(report: Report, spec: SpecResult) -> None:
    """Table 1 derived from the components and the demand check
    (:func:`anklegait.demo.prosthesis.run_spec`)."""
    s, body_mass_kg = spec.spec, spec.body_mass_kg
    sec = report.section("Prosthesis: spec sheet (Table 1 from the components)")
    sec.text(
        "`anklegait spec`: torques = the AK10-9's 18 / 48 Nm output ratings × the 83:18 belt "
        "(the paper rounds to 4.6, giving its 82.8 / 220.8 Nm); speed = bus voltage over the "
        f"back-EMF constant and the {spec.ratio:.1f}:1 total ratio. Kt used: "
        f"{s.torque_constant_nm_per_a:.4f} Nm/A (1/KV100; the paper's 0.16 is 1/KV60 and "
        "cannot reach its own 5.65 rad/s at 24 V)."
    )
    sec.table(list(TABLE1_HEADER), [[_fmt(v) for v in r] for r in table1_rows(s)])
    sec.table(
        list(DEMAND_HEADER),
        [[_fmt(v) for v in r] for r in demand_rows(spec.demands)],
        caption=f"Biological demands ({body_mass_kg:g} kg, ankle-load template) vs the design",
    )
    if spec.provisional_load:
        sec.warning("The ankle-load template is marked provisional in its JSON.")


def fig6(results: dict[tuple[float, str], FieldTestResult], out: Path) -> Path:
    """The seed's Fig. 6: columns speeds, rows angle / torque / power; bio vs prosthesis."""
    speeds = sorted({v for v, _ in results})
    fig, axes = plt.subplots(3, len(speeds), figsize=(4.2 * len(speeds), 8), squeeze=False)
    rows = (("angle_deg", "bio_angle_deg", "angle (°)"), ("torque_nm", "bio_torque_nm",
            "torque (Nm, PF+)"), ("power_w", "bio_power_w", "power (W)"))  # fmt: skip
    for j, v in enumerate(speeds):
        for i, (key, bio_key, label) in enumerate(rows):
            ax = axes[i][j]
            rig = results.get((v, "rigid"))
            sea = results.get((v, "sea"))
            base = rig or sea
            assert base is not None
            c = base.curves
            ax.plot(c.phase_pct, getattr(c, bio_key), "k-", lw=2, label="Bio")
            if rig is not None:
                ax.plot(c.phase_pct, getattr(rig.curves, key), "r-", label="Exp (rigid)")
            if sea is not None:
                ax.plot(c.phase_pct, getattr(sea.curves, key), "b--", label="SEA")
            for name, style in (("rigid+impedance", "m-."), ("sea+impedance", "g:")):
                r = results.get((v, name))
                if r is not None:
                    ax.plot(c.phase_pct, getattr(r.curves, key), style, label=name)
            if i == 0:
                ax.set_title(f"{v:g} m/s")
            if j == 0:
                ax.set_ylabel(label)
            if i == 2:
                ax.set_xlabel("gait phase (%)")
            ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=90)
    plt.close(fig)
    return out


def add_field_test_section(
    report: Report, results: dict[tuple[float, str], FieldTestResult], note: str
) -> None:
    """Per speed and actuator the metrics with the paper's figures beside."""
    sec = report.section("Prosthesis: the seed's field test in simulation (Fig. 6)")
    sec.text(note)
    keys = sorted(results, key=lambda k: (k[0], k[1]))
    for speed in sorted({v for v, _ in keys}):  # a table per speed and drive: a narrow page
        for drive in ("rigid", "sea"):
            cols = [k for k in keys if k[0] == speed and k[1].split("+")[0] == drive]
            if not cols:
                continue
            header = ["metric", "paper"] + [f"{v:g} m/s {a}" for v, a in cols]
            rows = [[k, PAPER_FIGURES.get(k, "")] + [results[c].metrics[k] for c in cols]
                    for k in FIELD_KEYS]  # fmt: skip
            sec.table(header, rows)
    any_r = next(iter(results.values()))
    u = any_r.used
    v0 = keys[0][0]
    loops = [
        f"{a}: crossover {t.crossover_rad_s:.0f} rad/s, PM {t.phase_margin_deg:.0f}°, {t.feedback}"
        for a in ("rigid", "sea")
        if (v0, a) in results
        for t in [results[(v0, a)].tuning]
    ]
    sec.text(
        f"Kt {u['torque_constant_nm_per_a']:.4f} Nm/A (torque measured with "
        f"{u['measurement_kt_nm_per_a']:.4f}), idle current calibrated without load "
        f"(inertia, viscous and Coulomb terms; the seed's constant {u['idle_current_a']:.2f} A "
        "gives the torque_rms_error_pct_constant_idle row), "
        f"estimator: {u['estimator_name']}, body mass {u['body_mass_kg']:g} kg. Controllers "
        "per column (pid = the seed's; pid-ff = + model feed-forward, preview, governor; "
        "cascade = SEA torque loop + observer; impedance = stiffness and damping per gait-phase "
        "region about the previewed reference). Loops: " + "; ".join(loops)
    )
    fig6(results, report.path("prosthesis_fig6.png"))
    sec.figure(
        "prosthesis_fig6.png",
        "Fig. 6 reproduced: mean over the analysed strides; black biological reference, red "
        "rigid actuator, blue dashed SEA (both the seed's PID), magenta dash-dot rigid and "
        "green dotted SEA with phase-indexed impedance, the best controller on both drives "
        "(the table has pid-ff and the cascade too). Look for how far the coloured curves lag "
        "or fall short of the black one in stance: at running speeds the motor's voltage and "
        "current limits flatten the torque and power peaks.",
    )


def _sweep_plot(points: Sequence[SweepPoint], out: Path) -> Path:
    speeds = sorted({p.speed_mps for p in points})
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.6))
    for v in speeds:
        sea = [p for p in points if p.speed_mps == v and p.stiffness_nm_per_deg is not None]
        rig = [p for p in points if p.speed_mps == v and p.stiffness_nm_per_deg is None]
        ks = [p.stiffness_nm_per_deg for p in sea]
        for ax, attr in zip(axes, ("energy_per_stride_j", "peak_motor_power_w",
                                   "angle_rms_error_deg"), strict=True):  # fmt: skip
            line = ax.plot(ks, [getattr(p, attr) for p in sea], "o-", label=f"{v:g} m/s")[0]
            if rig:
                ax.axhline(getattr(rig[0], attr), color=line.get_color(), ls=":", lw=1)
    for ax, lab in zip(axes, ("electrical energy per stride (J)", "peak motor power (W)",
                              "angle RMS error (°)"), strict=True):  # fmt: skip
        ax.set_xscale("log")
        ax.set_xlabel("SEA stiffness (Nm/°); dotted: rigid")
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=90)
    plt.close(fig)
    return out


def add_sweep_section(report: Report, points: list[SweepPoint], cycles: int) -> None:
    """The stiffness sweep table, figure and the energy-minimising stiffness per speed."""
    sec = report.section("Prosthesis: SEA stiffness sweep (beyond the paper)")
    sec.text(
        f"Each stiffness re-tuned by the same procedure; {cycles} cycles per point, PID with "
        "the moment feed-forward. Energy = electrical energy drawn per stride (no credit for "
        "regeneration)."
    )
    rows = [["rigid" if p.stiffness_nm_per_deg is None else p.stiffness_nm_per_deg, p.speed_mps,
             p.energy_per_stride_j, p.peak_motor_power_w, p.angle_rms_error_deg,
             p.delay_pct_cycle, p.peak_current_a] for p in points]  # fmt: skip
    sec.table(["stiffness (Nm/°)", "speed (m/s)", "energy/stride (J)", "peak motor power (W)",
               "angle RMS (°)", "delay (% cycle)", "peak current (A)"], rows)  # fmt: skip
    best = best_stiffness(points)
    parts = []
    for v, b in sorted(best.items()):
        k = "rigid" if b.stiffness_nm_per_deg is None else f"{b.stiffness_nm_per_deg:g} Nm/°"
        parts.append(f"{v:g} m/s → {k} ({b.energy_per_stride_j:.1f} J)")
    sec.text("Least energy per stride: " + "; ".join(parts))
    _sweep_plot(points, report.path("prosthesis_sweep.png"))
    sec.figure(
        "prosthesis_sweep.png",
        "Energy per stride, peak motor power and tracking error against the SEA stiffness, one "
        "line per speed. Look for the minimum of each energy curve (the stiffness named above) "
        "and whether it costs tracking.",
    )


def add_prosthesis_sections(report: Report, result: ProsthesisResult) -> None:
    """The demo stage's sections (:func:`anklegait.demo.prosthesis.run_prosthesis`): spec,
    field test, sweep."""
    st, seed = result.settings, result.seed
    add_spec_section(report, result.spec)
    speeds = ", ".join(f"{v:g}" for v in st.speeds_mps)
    note = (
        f"`anklegait simulate --speed S --actuator A --cycles {st.field_cycles} --seed {seed}` "
        f"for S in {speeds} m/s and A in rigid, sea (the seed's PID-only low level); "
        "estimator: the label replay stand-in (20 ms, 1° error); 'rigid+pid-ff', "
        "'sea+cascade', 'rigid+impedance' and 'sea+impedance' columns: the same with "
        "`--controller pid-ff|cascade|impedance` (the field's controllers, gains optimised on "
        "training strides "
        "that are never scored); 'rigid+net' columns (when the gait recognition stage ran): the "
        "trained network through the runtime streaming estimator (`--model work/models/model`)."
    )
    add_field_test_section(report, result.suite, note)
    add_sweep_section(report, result.points, st.sweep_cycles)
    if result.drive_train:
        from anklegait.report.sections.drivetrain import add_drive_train_section

        def _csv(xs: tuple[object, ...]) -> str:
            return ",".join("rigid" if x is None else f"{x:g}" for x in xs)

        cmd = (
            f"anklegait drive-train --speeds {_csv(st.drive_train_speeds)} --belt-teeth "
            f"{_csv(st.drive_train_teeth)} --voltages {_csv(st.drive_train_voltages)} "
            f"--stiffnesses {_csv(st.drive_train_stiffnesses)} --body-masses "
            f"{_csv(st.drive_train_masses)} --cycles {st.drive_train_cycles} --seed {seed}"
        )
        add_drive_train_section(report, result.drive_train, cmd)

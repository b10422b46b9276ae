"""The gait-recognition sections of the report: held-out-subject results of every estimator,
the personalisation targets, the paper comparison, Fig. 5 and the error histograms.

The numbers come from :func:`anklegait.evaluation.protocol.evaluate_gait_recognition`
(run by :mod:`anklegait.demo.gait`); this module only turns them into tables, figures and
text.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd

from anklegait.evaluation.metrics import OPERATING_RANGE_TEXT, OUTPUTS, UNITS
from anklegait.evaluation.protocol import STRICT, TARGETS, GaitEvaluation
from anklegait.evaluation.strict.rows import (
    FLOOR_ROWS,
    FUSED_RANGE_ROW,
    OFFSET_BOUND_ROW,
    PERSONAL_LAST60_ROW,
    POP_RANGE_ROW,
    POPULATION_ROW,
    TIMER_FUSED_ROW,
    TIMER_POP_ROW,
    TIMER_ROW,
    StrictRow,
    StrictSummary,
)
from anklegait.evaluation.strict.stride_floor import MIN_STRIDES
from anklegait.report.html import Report, Section
from anklegait.report.sections.models_plots import plot_error_histograms, plot_fig5
from anklegait.report.sections.models_tables import (
    PAPER_COMPARISON_HEADER,
    STRICT_HEADER,
    comparison_table,
    paper_comparison_rows,
    strict_rows,
    strict_subject_rows,
)

#: What to look for in the figures (their captions).
FIG5_CAPTION = (
    "Ankle angle (top) and velocity (bottom) over gait phase × speed, measured (left) and "
    "predicted (right; cf. paper Fig. 5). Look for the same stripes at the same phases: a "
    "predicted map that is smoother or shifted along the phase axis means the network lags "
    "or averages over speeds."
)
HIST_CAPTION = (
    "Signed error (predicted − true) per output, all held-out samples. Look for a narrow peak "
    "centred on 0: an offset peak is a bias, heavy tails are phase slips or speed changes."
)


def add_gait_recognition_section(report: Report, ev: GaitEvaluation) -> None:
    """Add the gait-recognition sections of an :func:`evaluate_gait_recognition` result (the
    demo's: :func:`anklegait.demo.gait.run_gait`)."""
    _results_section(report, ev)
    pred = ev.predictions
    truth = pred[[c for c in pred.columns if not c.startswith("pred_")]]
    guess = pred[[f"pred_{c}" for c in OUTPUTS]].rename(columns=lambda c: c[5:])
    strict = ev.results.get(STRICT)
    if strict is not None:
        title = (
            "Gait recognition: ours on held-out subjects (strict protocol: template re-fitted "
            "per fold; outputs after the causal smoother)"
        )
        metrics = strict["pooled"]
    else:
        title = "Gait recognition: ours on held-out subjects"
        metrics = ev.results["ours (default)"]["pooled"]
    add_gait_figures(report, title, truth, guess, metrics, prefix="gait_ours")


def _results_section(report: Report, ev: GaitEvaluation) -> None:
    proto = ev.summary["protocol"]
    sec = report.section("Gait recognition: held-out subjects")
    mode = (
        "quick mode: the paper network trains 20 epochs of 60 000 drawn samples instead of "
        "200 passes over all samples, and with real data "
        "our network is scored under the strict protocol only (the shipped-template row, "
        "which has seen the held-out subjects through the template, needs --full)."
        if proto["quick"]
        else "full protocols."
    )
    sec.text(
        f"{proto['folds']}-fold cross-validation grouped by subject; test subjects from "
        f"{proto['test_source']}; each fold trains on every other subject (synthetic cohort "
        "included) and metrics are pooled over all held-out samples. Our network: "
        f"{json.dumps(proto['ours_params'] or 'documented defaults')}; " + mode
    )
    for stat in ("rmse", "mae"):  # one table per statistic, so each fits the page
        header, rows = comparison_table(ev.results, stats=(stat,))
        sec.table(
            header,
            rows,
            f"{stat.upper()} on the same folds; n/a: the estimator has no such output",
        )
    if STRICT in ev.results and "ours (default)" in ev.results:
        sec.warning(
            "The shipped synthetic template is fitted on every real subject, so the 'ours "
            "(default)' row (and every other row trained with the synthetic cohort) has seen "
            "the held-out subject's mean curves through it. The strict row re-fits the "
            "template on the training real subjects of each fold (`anklegait cv "
            "--refit-template`): that is the unseen-subject figure to quote."
        )
    elif STRICT in ev.results:
        sec.warning(
            "Every row but ours is fitted on the training folds together with the cohort of "
            "the shipped synthetic template, which is fitted on every real subject, so those "
            "rows (the paper network, the fitted baselines, the oracle) have seen the held-out "
            "subject's mean curves; our network's row is strict (template re-fitted on the "
            "training real subjects of each fold). The strict oracle, fitted on the training "
            "real subjects only, is in the strict table below."
        )
    for w in ev.warnings[:5]:
        sec.warning(w)
    _targets_table(sec, ev.summary)
    if "strict" in ev.summary:
        _strict_tables(sec, ev.summary["strict"])


def _strict_tables(sec: Section, strict: StrictSummary) -> None:
    """Strict rows with bootstrap intervals over subjects, and per-subject RMSE."""
    sec.table(
        list(STRICT_HEADER),
        strict_rows(strict),
        "strict protocol (template re-fitted per fold), outputs after the causal smoother; "
        "RMSE pooled over held-out subjects [95 % bootstrap interval over subjects]",
    )
    outside = strict.trials_outside_range
    if outside:
        speeds = [t.speed_mps for t in outside]
        people = sorted({t.subject for t in outside})
        sec.text(
            f"Rows marked {OPERATING_RANGE_TEXT} leave out the {len(outside)} trials outside "
            f"the specified speed range ({min(speeds):.2f}-{max(speeds):.2f} m/s; "
            f"{'subject' if len(people) == 1 else 'subjects'} {', '.join(people)})."
        )
    floors = [strict[row] for row in FLOOR_ROWS if row in strict]
    if floors:
        sec.text(
            "The floor rows bracket the stride-to-stride scatter of the ankle around the "
            f"wearer's own mean curve (true phase; trial sides with at least {MIN_STRIDES} "
            f"scored strides, {floors[0].n_subjects} subjects): against the mean of the "
            "other strides (an upper estimate) and of all strides with the scored one (a lower "
            "estimate). An "
            "estimator that knows the true phase and the wearer's mean curve but nothing of "
            "the current stride does not beat the scatter, which lies between the two."
        )
    bound = strict.get(OFFSET_BOUND_ROW)
    if bound is not None:
        sec.text(_offset_bound_text(bound.pooled))
    if TIMER_ROW in strict:
        sec.text(_event_timing_text(strict))
    for row in (POPULATION_ROW, PERSONAL_LAST60_ROW):
        scored = strict.get(row)
        if scored is not None:
            sec.table(
                ["subject", "n", *(f"{o} ({UNITS[o]})" for o in OUTPUTS)],
                strict_subject_rows(scored),
                f"per held-out subject, strict: {row.label}",
            )


def _offset_bound_text(pooled: Mapping[str, float]) -> str:
    """What the offset bound row says about the population ankle targets."""
    target = TARGETS["population"]
    return (
        "The bound row is not an estimator: it takes each held-out subject's own mean "
        "ankle error over the scored samples (their labels) out of the population "
        "estimate, which is the most that a perfect reading of the wearer's offset could "
        f"give. It scores {pooled['ankle_angle_deg']:.2f} deg and "
        f"{pooled['ankle_velocity_dps']:.1f} deg/s against the population targets of "
        f"{target['ankle_angle_deg']:g} deg and {target['ankle_velocity_dps']:g} deg/s. "
        "What remains is how each person's curve differs in shape and timing."
    )


def _event_timing_text(strict: StrictSummary) -> str:
    """What the time-based baseline and the fused phase rows say, in one paragraph."""

    def n_scored(row: StrictRow) -> int:
        return sum(r.n for r in strict[row].per_subject.values())

    def phase(row: StrictRow) -> str:
        scored = strict.get(row)
        return f"{scored.pooled['phase_pct']:.2f} %" if scored is not None else "n/a"

    share = n_scored(TIMER_ROW) / max(n_scored(POP_RANGE_ROW), 1) if POP_RANGE_ROW in strict else 0
    return (
        "The time-based baseline (phase from the time since the shank's last forward peak, "
        "fitted on each fold's training real subjects) has an estimate on "
        f"{100 * share:.0f} % of the scored samples at {OPERATING_RANGE_TEXT} (overground "
        f"trials rarely hold a timed stride). There it scores {phase(TIMER_ROW)}, the "
        f"network {phase(TIMER_POP_ROW)} and the network's phase blended with it "
        f"{phase(TIMER_FUSED_ROW)}; over every scored sample at {OPERATING_RANGE_TEXT} "
        "the blend scores "
        f"{phase(FUSED_RANGE_ROW)} against the network's {phase(POP_RANGE_ROW)}. The blend "
        "(models/phase_fusion.py; streaming/event_phase.py per sample) is causal; the "
        "streaming runtime runs it when asked "
        "('anklegait stream --event-phase-from TRAIN', or event_phase.json in the model "
        "folder, which 'anklegait train --event-phase' writes), the generated C runs it too, "
        "and the targets table keeps the network's own phase."
    )


def _cell(v: float | None) -> Any:
    return "n/a" if v is None else round(float(v), 3)


def _targets_table(sec: Section, summary: Mapping[str, Any]) -> None:
    rows = []
    scopes = [("all trials", "")]
    if summary.get("personalized_last60_range"):
        scopes.append((f"trials at {OPERATING_RANGE_TEXT}", "_range"))
    for kind in ("population", "personalized"):
        for scope, suffix in scopes:
            got = summary.get(f"{kind}_last60{suffix}") or {}
            for out in OUTPUTS:
                value, target = got.get(out), TARGETS[kind][out]
                ok = value is not None and value <= target
                row = [kind, scope, out, UNITS[out], _cell(value), target, "yes" if ok else "no"]
                rows.append(row)
    protocol = summary.get(
        "targets_protocol", "shipped template (LEAKY: it has seen the test subjects)"
    )
    sec.table(
        ["model", "scored", "output", "unit", "RMSE (last 60 % of each trial)", "target", "met"],
        rows,
        "personalisation: first 40 % of each held-out trial calibrates, last 60 % tests; "
        f"protocol: {protocol}",
    )
    walls = summary.get("personalize_wall_s_per_subject") or {}
    if walls:
        sec.text(
            f"fine-tuning time per wearer: max {max(walls.values()):.1f} s "
            f"(mean {np.mean(list(walls.values())):.1f} s)"
        )


def add_gait_figures(
    report: Report,
    title: str,
    truth: pd.DataFrame,
    pred: pd.DataFrame,
    metrics: Mapping[str, Any],
    prefix: str = "gait",
) -> Section:
    """Add a section: the paper comparison table, Fig. 5 and the error histograms (saved as
    ``<prefix>_fig5.png``/``<prefix>_errors.png`` next to the page)."""
    section = report.section(title)
    section.table(PAPER_COMPARISON_HEADER, paper_comparison_rows(metrics), "ours vs the seed paper")
    fig5 = plot_fig5(truth, pred, report.path(f"{prefix}_fig5.png"), title)
    section.figure(fig5.name, FIG5_CAPTION)
    hist = plot_error_histograms(truth, pred, report.path(f"{prefix}_errors.png"), title)
    section.figure(hist.name, HIST_CAPTION)
    return section

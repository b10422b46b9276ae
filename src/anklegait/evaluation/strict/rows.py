"""The names of the strict protocol's summary rows, and what each one scores.

Kept apart from :mod:`.scoring` (which trains and fine-tunes, so it imports torch)
so that the report and the command line can name rows without importing torch.
"""

from __future__ import annotations

from anklegait.evaluation.metrics import OPERATING_RANGE_TEXT

_RANGE = OPERATING_RANGE_TEXT
#: The population and personalised rows on the trials inside the range (the targets table).
POP_RANGE_ROW = f"population (smoothed), last 60 %, {_RANGE}"
PERSONAL_RANGE_ROW = f"personalised fine-tune (smoothed), last 60 %, {_RANGE}"
#: Rows of the stride-to-stride floor (both estimates) and of the personalised model on the
#: rows the floor covers (trial sides with >= 3 strides in the last 60 %: the runners).
FLOOR_ROWS: dict[str, str] = {
    "floor_loo": f"floor: own other strides' mean curve, true phase, last 60 %, {_RANGE}",
    "floor_in": f"floor: own mean curve incl. the stride, true phase, last 60 %, {_RANGE}",
}
FLOOR_PERSONAL_ROW = f"personalised fine-tune (smoothed), last 60 %, {_RANGE}, floor's rows"
#: The population estimate less each subject's own mean ankle error (a bound that reads the
#: labels, :mod:`.offset_bound`): how far a perfect reading of the wearer's offset goes.
OFFSET_BOUND_ROW = (
    f"bound: population less each subject's own mean ankle error, last 60 %, {_RANGE}"
)
#: Rows of the shank-event timing: the time-based baseline where it has an estimate, the
#: population network and the fused phase on those rows, and the fused phase on all rows in
#: range (population and personalised; :mod:`anklegait.models.phase_fusion`).
_TIMED = "the time-based baseline's rows"
_FUSED = "+ event-timed phase (opt-in), last 60 %"
TIMER_ROW = f"time-based baseline (shank events), last 60 %, {_RANGE}, where it estimates"
TIMER_POP_ROW = f"population (smoothed), last 60 %, {_RANGE}, {_TIMED}"
TIMER_FUSED_ROW = f"population {_FUSED}, {_RANGE}, {_TIMED}"
FUSED_RANGE_ROW = f"population {_FUSED}, {_RANGE}"
PERSONAL_FUSED_RANGE_ROW = f"personalised {_FUSED}, {_RANGE}"
TIMED_ROWS: dict[str, tuple[str, str]] = {
    TIMER_ROW: ("time_based", "timed"),
    TIMER_POP_ROW: ("population", "timed"),
    TIMER_FUSED_ROW: ("population_fused", "timed"),
    FUSED_RANGE_ROW: ("population_fused", "last60_range"),
    PERSONAL_FUSED_RANGE_ROW: ("personal_fused", "last60_range"),
}

#: Summary rows: name -> (prediction key, scored rows: "all" samples, the "last60" %, the
#: last 60 % of the trials inside the specified speed range ("last60_range"), those of them
#: that the stride-to-stride floor covers ("floor") or where the time-based baseline has an
#: estimate ("timed")).
VARIANT_ROWS: dict[str, tuple[str, str]] = {
    "population, raw network output": ("population_raw", "all"),
    "population (smoothed)": ("population", "all"),
    "population (smoothed), last 60 %": ("population", "last60"),
    "oracle (true phase+speed), last 60 %": ("oracle", "last60"),
    "clinic calibration (belt speeds), last 60 %": ("clinic", "last60"),
    "personalised fine-tune (smoothed), last 60 %": ("personal", "last60"),
    "personalised fine-tune, raw, last 60 %": ("personal_raw", "last60"),
    "personalised, previous default (tail early stop, raw), last 60 %": (
        "personal_before",
        "last60",
    ),
    POP_RANGE_ROW: ("population", "last60_range"),
    f"oracle (true phase+speed), last 60 %, {_RANGE}": ("oracle", "last60_range"),
    f"clinic calibration (belt speeds), last 60 %, {_RANGE}": ("clinic", "last60_range"),
    PERSONAL_RANGE_ROW: ("personal", "last60_range"),
    FLOOR_ROWS["floor_loo"]: ("floor_loo", "floor"),
    FLOOR_ROWS["floor_in"]: ("floor_in", "floor"),
    FLOOR_PERSONAL_ROW: ("personal", "floor"),
    OFFSET_BOUND_ROW: ("offset_bound", "last60_range"),
    **TIMED_ROWS,
}

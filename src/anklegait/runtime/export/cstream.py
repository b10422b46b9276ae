"""The C text of the streaming step: the same loop as ``runtime.stream.StreamingEstimator``.

One call of ``ag_step(state, time_us, imu, out)`` does what ``StreamingEstimator.step``
does (in float32, times as unsigned microseconds so differences stay exact and wrap
safely): the sensor check of the signals the model uses (NaN/infinite or beyond
:class:`~anklegait.runtime.health.SensorLimits` -> flagged, the last good sample fills the
history), gap filling from the timestamps, dropping a sample whose time does not advance,
the ring-buffer window, the network, decoding, clamping to
:class:`~anklegait.runtime.health.MotionLimits`, the post-filter of ``runtime.filter``
(Lipschitz z-test against the last accepted value, re-acquisition, alpha-beta trackers with
speed level-only, warm-up passes while the history fills, the phase on the circle predicted
with the network's phase rate and advancing at it while coasting, a rejected speed, angle or
velocity clipped and taken, the speed around its level), the output speed's average
(``streaming.smoothing.SpeedAverage``: warm-up, running mean, exponential average;
``1 - exp(-x)`` by a series with halving, since the image has no libm) and the health status
(0 ok, 1 degraded, 2 stale, 3 warming). The flags use ``SampleFlag``'s bit values.

With ``stage2="normative"`` (:func:`normative_source`) the model's
:class:`~anklegait.runtime.normative.NormativeTable` is emitted as one ``static const``
array (flash), angle and velocity interleaved per cell: float32 with float32 weights, int16
codes with a float32 step per quantity with q15 weights (half the bytes; a read is off by at
most half a step, :func:`normative_steps`), and ``ag_nt_read`` replaces
the ankle outputs after everything else ran on the network's (``NormativeTable.read_one``'s
arithmetic, in float32); without it ``AG_NORMATIVE`` is 0 and the step is unchanged.
"""

from __future__ import annotations

import math

import numpy as np

from anklegait.data.schema import IMU_COLUMNS
from anklegait.errors import ParameterError
from anklegait.runtime.export.cevents import event_source, event_state_fields
from anklegait.runtime.export.kernels import c_float
from anklegait.runtime.filter import (
    CLIP_AT_LEVEL,
    CLIP_REJECTED,
    GAP_RESEED,
    GAP_SAMPLES,
    LEVEL_ONLY,
    OUTPUTS,
    FilterParams,
)
from anklegait.runtime.health import MotionLimits, SampleFlag, SensorLimits
from anklegait.runtime.normative import NormativeTable, check_stage2
from anklegait.runtime.spec import RuntimeModel
from anklegait.runtime.stream import PINNED_TICKS, normative_table
from anklegait.streaming.smoothing import SmootherConfig


def _list(values: list[float]) -> str:
    return "{" + ", ".join(c_float(v) for v in values) + "}"


def state_fields(model: RuntimeModel) -> str:
    """Members of ``ag_state_t`` beyond the ring buffer."""
    return _STATE + event_state_fields(model.event_phase)


_STATE = """    int32_t n_seen;
    int32_t filled;          /* slots since the last filled-in sample */
    int32_t fill_run;        /* filled-in samples in a row (a history's worth: a restart) */
    int32_t warming;         /* the history has not been all real since the (re)start */
    int32_t have_last_t, have_good, have_last_good;
    uint32_t last_t_us, last_good_t_us;
    float good[AG_N_SIGNALS]; /* last good sample (the network's signals) */
    float held[4];           /* last output before clamping */
    float rate;              /* network phase rate (%/s) */
    float net[4];            /* the network's estimate (decoded) */
    int32_t n_rejected;
    int32_t pinned;          /* estimates in a row with the angle at a clamp bound */
    int32_t flags;           /* SampleFlag bits of the last step */
    float raw[4];            /* clamped network estimate of the last step (NaN if none) */
    /* post-filter (runtime.filter.PostFilter) */
    int32_t fx_ok[4], fref_ok[4], rejected[4];
    float fx[4], fv[4], fref[4], fvalue[4], fused[4];
    uint32_t ft_us[4], fref_t_us[4];
    /* speed average (streaming.smoothing.SpeedAverage) */
    int32_t sp_have_t0, sp_have_t, sp_have, sp_n;
    uint32_t sp_t0_us, sp_t_us;
    float sp_value, sp_out;"""


def step_source(
    model: RuntimeModel,
    rate_hz: float,
    stale_after_s: float,
    limits: MotionLimits,
    sensor: SensorLimits,
    speed_tau_s: float = SmootherConfig().speed_tau_s,
    pinned_ticks: int = PINNED_TICKS,
    stage2: str = "network",
    table_fmt: str = "f32",
) -> str:
    """``ag_init`` and ``ag_step`` (and the filter and speed average) for ``model``;
    ``stage2="normative"``: the ankle from the model's normative table (cells in
    ``table_fmt``, :data:`TABLE_FORMATS`)."""
    check_stage2(stage2)
    table = normative_table(model) if stage2 == "normative" else None
    params = FilterParams.from_dict(model.post_filter) if model.post_filter else None
    bounds = [float(sensor.bound(c)) for c in IMU_COLUMNS]
    lo = [-math.inf, limits.speed_mps[0], limits.ankle_angle_deg[0], limits.ankle_velocity_dps[0]]
    hi = [math.inf, limits.speed_mps[1], limits.ankle_angle_deg[1], limits.ankle_velocity_dps[1]]
    if params is not None:
        gains = params.gains(1.0 / rate_hz)
        has_rate = ", ".join(str(int(c not in LEVEL_ONLY)) for c in OUTPUTS)
        reseed = ", ".join(str(int(c in GAP_RESEED)) for c in OUTPUTS)
        clip = ", ".join(str(int(c in CLIP_REJECTED and c != OUTPUTS[0])) for c in OUTPUTS)
        clip_ref = _list([CLIP_AT_LEVEL.get(c, 0.0) for c in OUTPUTS])
        filt = f"""#define AG_HAS_FILTER 1
static const float ag_f_lip[4] = {_list(list(params.lipschitz))};
static const float ag_f_thr[4] = {_list([params.z_crit * s for s in params.jump_sd])};
static const float ag_f_g[4] = {_list([g for g, _ in gains])};
static const float ag_f_h[4] = {_list([h for _, h in gains])};
static const int32_t ag_f_reacquire_us = {round(params.reacquire_s * 1e6)};
static const float ag_f_horizon_s = {c_float(params.horizon_s)};
static const int32_t ag_f_has_rate[4] = {{{has_rate}}};
static const int32_t ag_f_reseed[4] = {{{reseed}}};
static const float ag_f_gap_s = {c_float(GAP_SAMPLES / rate_hz)};
static const int32_t ag_f_clip[4] = {{{clip}}};
static const float ag_f_clip_ref[4] = {clip_ref}; /* > 0: clip around the level, relative */
"""
    else:
        filt = "#define AG_HAS_FILTER 0\n"
    lims = "\n".join(
        [
            f"static const float ag_lo[4] = {_list([0.0, *lo[1:]])};",  # phase: not clamped
            f"static const float ag_hi[4] = {_list([0.0, *hi[1:]])};",
            f"static const float ag_bound[AG_N_IMU] = {_list(bounds)};",
            f"static const float ag_rate_hz = {c_float(rate_hz)};",
            f"static const int32_t ag_stale_us = {round(stale_after_s * 1e6)};",
            f"#define AG_PINNED_TICKS {int(pinned_ticks)}",
            f"#define AG_RATE_GATED {int(model.arch != 'paper')}",
        ]
    )
    flags = {f.name: int(f.value) for f in SampleFlag if f.name}
    defs = "\n".join(f"#define AG_FLAG_{k} {v}" for k, v in flags.items() if v)
    events = event_source(model.event_phase, rate_hz)
    step = STEP_C.replace("/* @EVENTS@ */\n", events)
    nt = normative_source(table, table_fmt)
    return "\n".join([defs, lims, filt, _speed_defs(speed_tau_s), nt, step])


#: The table's cell formats: ``f32`` (float32) and ``int16`` (a step per quantity).
TABLE_FORMATS: tuple[str, ...] = ("f32", "int16")

#: The int16 table's largest code: max |value| maps to it (a 9 % margin below 32767).
TABLE_CODE_MAX = 30000


def table_format(weight_format: str) -> str:
    """The normative table's cell format for a weight format: float32 with ``f32`` weights,
    int16 with the quantised ones (q15)."""
    return "f32" if weight_format == "f32" else "int16"


def normative_steps(table: NormativeTable) -> tuple[float, float]:
    """The int16 table's steps (deg, deg/s per code; float32 values): max |value| /
    :data:`TABLE_CODE_MAX` per quantity (1 for an all-zero curve). A cell is off by at most
    half a step, and so is the bilinear read (a convex combination of four cells)."""
    steps = []
    for curve in (table.angle_deg, table.velocity_dps):
        top = float(np.max(np.abs(curve)))
        steps.append(float(np.float32(top / TABLE_CODE_MAX)) if top > 0 else 1.0)
    return steps[0], steps[1]


def normative_table_bytes(table: NormativeTable | None, fmt: str = "f32") -> int:
    """Flash bytes of :func:`normative_source`'s arrays: the grid (float32, or int16 and the
    two float32 steps) and the float32 speed levels."""
    if table is None:
        return 0
    if fmt == "int16":
        return 2 * table.n_values + 4 * table.n_levels + 8
    return 4 * (table.n_values + table.n_levels)


def normative_source(table: NormativeTable | None, fmt: str = "f32") -> str:
    """The table's constants (``AG_NORMATIVE`` 0 without one); ``fmt`` in
    :data:`TABLE_FORMATS` (``int16``: codes and a float32 step per quantity, see
    :func:`normative_steps`)."""
    if table is None:
        return "#define AG_NORMATIVE 0\n"
    if fmt not in TABLE_FORMATS:
        raise ParameterError(f"normative table format must be one of {TABLE_FORMATS}: {fmt!r}")
    cells = np.stack([table.angle_deg, table.velocity_dps], axis=-1).ravel()
    if not (np.all(np.isfinite(cells)) and np.all(np.abs(cells) < 3.0e38)):
        raise ParameterError("normative table: a value is not a finite float32")
    if fmt == "int16":
        steps = normative_steps(table)
        codes = np.rint(cells / np.tile(np.asarray(steps), cells.size // 2)).astype(np.int64)
        text = [str(int(v)) for v in codes]
        ctype, scale = (
            "int16_t",
            f"""/* deg and deg/s per code: a cell is off by <= half a step */
static const float ag_nt_step[2] = {_list(list(steps))};
#define AG_NT_AT(i, k) ((float)ag_nt[(i)] * ag_nt_step[(k)])
""",
        )
    else:
        text = [c_float(float(v)) for v in cells]
        ctype, scale = "float", "#define AG_NT_AT(i, k) (ag_nt[(i)])\n"
    body = ",\n    ".join(", ".join(text[i : i + 8]) for i in range(0, len(text), 8))
    return f"""#define AG_NORMATIVE 1
#define AG_NT_BINS {table.n_bins}
#define AG_NT_LEVELS {table.n_levels}
static const float ag_nt_bins_per_pct = {c_float(table.n_bins / 100.0)};
static const float ag_nt_levels[AG_NT_LEVELS] = {_list(table.speed_levels_mps.tolist())};
/* [level][bin][angle deg, velocity deg/s]: the normative stage 2 (runtime.normative) */
static const {ctype} ag_nt[AG_NT_LEVELS * AG_NT_BINS * 2] = {{
    {body}
}};
{scale}"""


def _speed_defs(speed_tau_s: float) -> str:
    """The speed average's constants (``AG_SPEED_AVG`` 0 when ``speed_tau_s`` is 0)."""
    if not (math.isfinite(speed_tau_s) and speed_tau_s >= 0):
        raise ParameterError(f"speed_tau_s must be finite and >= 0, got {speed_tau_s}")
    if speed_tau_s == 0:
        return "#define AG_SPEED_AVG 0\n"
    warmup_us = round(SmootherConfig().warmup_s * 1e6)
    return f"""#define AG_SPEED_AVG 1
static const float ag_sp_inv_tau = {c_float(1.0 / speed_tau_s)};
static const int32_t ag_sp_warmup_us = {warmup_us};
"""


STEP_C = r"""
static float ag_sec(uint32_t later_us, uint32_t earlier_us)
{
    return (float)(int32_t)(later_us - earlier_us) * 1.0e-6f;
}

static int32_t ag_is_finite(float v)
{
    return v == v && v - v == 0.0f;
}

static void ag_push(ag_state_t *s, const float *sample)
{
    int32_t i, j;
    s->head = s->head + 1 >= AG_RING ? 0 : s->head + 1;
    if (s->n_seen == 0) {
        for (i = 0; i < AG_RING; ++i) {
            for (j = 0; j < AG_N_SIGNALS; ++j) { s->ring[i][j] = sample[j]; }
        }
    } else {
        for (j = 0; j < AG_N_SIGNALS; ++j) { s->ring[s->head][j] = sample[j]; }
    }
    if (s->n_seen < 2147483647) { s->n_seen += 1; }
}

/* n more filled-in samples in a row; a history's worth is a restart (health warming). */
static void ag_filled_in(ag_state_t *s, int32_t n)
{
    s->fill_run = s->fill_run > 2147483647 - n ? 2147483647 : s->fill_run + n;
    if (s->fill_run >= AG_RING) { s->warming = 1; }
}

static int32_t ag_clamp(float v[4])
{
    int32_t k, clamped = 0;
    for (k = 1; k < 4; ++k) {
        if (v[k] < ag_lo[k]) { v[k] = ag_lo[k]; clamped = 1; }
        else if (v[k] > ag_hi[k]) { v[k] = ag_hi[k]; clamped = 1; }
    }
    return clamped;
}

#if AG_HAS_FILTER
static float ag_wrap50(float d)
{
    return ag_wrap100(d + 50.0f) - 50.0f;
}

static float ag_f_predict(const ag_state_t *s, int32_t k, uint32_t t_us)
{
    float dt = ag_sec(t_us, s->ft_us[k]);
    if (k == 0) { return ag_wrap100(s->fx[0] + s->fv[0] * dt); }
    return s->fx[k] + s->fv[k] * (dt < ag_f_horizon_s ? dt : ag_f_horizon_s);
}

static int32_t ag_f_accept(ag_state_t *s, int32_t k, uint32_t t_us, float z)
{
    float age, d;
    if (!ag_is_finite(z)) { return 0; }
    if (!s->fref_ok[k]) { s->fx_ok[k] = 0; return 1; } /* no reference: restart here */
    if ((int32_t)(t_us - s->fref_t_us[k]) > ag_f_reacquire_us) { return 1; } /* re-acquire */
    age = ag_sec(t_us, s->fref_t_us[k]);
    d = z - s->fref[k];
    if (k == 0) { d = ag_wrap50(d); }
    d = d < 0.0f ? -d : d;
    return d - ag_f_lip[k] * age <= ag_f_thr[k];
}

static void ag_f_update(ag_state_t *s, int32_t k, uint32_t t_us, float z, float rate0)
{
    float dt, pred, r, x;
    int32_t net_rate;
    s->fref[k] = z;
    s->fref_t_us[k] = t_us;
    s->fref_ok[k] = 1;
    if (!s->fx_ok[k]) {
        s->fx[k] = z;
        s->ft_us[k] = t_us;
        s->fv[k] = (k == 0 && ag_is_finite(rate0)) ? rate0 : 0.0f;
        s->fx_ok[k] = 1;
        return;
    }
    dt = ag_sec(t_us, s->ft_us[k]);
    if (!(dt > 0.0f)) { return; }
    if (ag_f_reseed[k] && dt > ag_f_gap_s) { /* after a gap: re-seed the value, keep the rate */
        s->fx[k] = z;
        s->ft_us[k] = t_us;
        return;
    }
    net_rate = k == 0 && ag_is_finite(rate0);
    if (net_rate) { s->fv[0] = rate0; } /* the phase predicts with the network's rate */
    pred = s->fx[k] + s->fv[k] * dt;
    r = z - pred;
    if (k == 0) { r = ag_wrap50(r); }
    x = pred + ag_f_g[k] * r;
    s->fx[k] = k == 0 ? ag_wrap100(x) : x;
    if (ag_f_has_rate[k] && !net_rate) { s->fv[k] += ag_f_h[k] * r / dt; } /* else level only */
    s->ft_us[k] = t_us;
}

/* PostFilter._clipped: a rejected estimate of a clipped output (not the phase) clipped to the
   test's band around the reference, or (ag_f_clip_ref > 0) to that band times
   max(1, |level| / ref) around the tracker's level (NaN for an output that is not clipped, a
   non-finite estimate or a tracker not started). */
static float ag_f_clipped(const ag_state_t *s, int32_t k, uint32_t t_us, float z)
{
    float centre, band, lo, hi;
    if (!ag_f_clip[k] || !ag_is_finite(z) || !s->fx_ok[k]) { return 0.0f / 0.0f; }
    centre = s->fref[k];
    band = ag_f_lip[k] * ag_sec(t_us, s->fref_t_us[k]) + ag_f_thr[k];
    if (ag_f_clip_ref[k] > 0.0f) {
        float f;
        centre = s->fx[k];
        f = (centre < 0.0f ? -centre : centre) / ag_f_clip_ref[k];
        if (f > 1.0f) { band *= f; }
    }
    lo = centre - band;
    hi = centre + band;
    return z < lo ? lo : z > hi ? hi : z;
}

static int32_t ag_f_step(ag_state_t *s, uint32_t t_us, const float raw[4], float rate0,
                         int32_t warmup)
{
    int32_t k, any = 0;
    for (k = 0; k < 4; ++k) {
        s->fused[k] = raw[k];
        if (warmup && ag_is_finite(raw[k])) {
            s->fx_ok[k] = 0; /* history not full yet: pass untested, restart the smoother */
            ag_f_update(s, k, t_us, raw[k], rate0);
            s->fref_ok[k] = 0; /* a warm-up estimate is no reference for the test */
            s->rejected[k] = 0;
        } else if (ag_f_accept(s, k, t_us, raw[k])) {
            ag_f_update(s, k, t_us, raw[k], rate0);
            s->rejected[k] = 0;
        } else {
            s->rejected[k] = 1;
            any = 1;
            s->fused[k] = ag_f_clipped(s, k, t_us, raw[k]);
            if (ag_is_finite(s->fused[k])) { /* the tracker takes it; the reference stays */
                const float ref = s->fref[k];
                const uint32_t ref_t = s->fref_t_us[k];
                ag_f_update(s, k, t_us, s->fused[k], rate0);
                s->fref[k] = ref;
                s->fref_t_us[k] = ref_t;
            }
        }
        s->fvalue[k] = s->fx_ok[k] ? ag_f_predict(s, k, t_us) : s->fvalue[k];
    }
    return any;
}
#endif

#if AG_SPEED_AVG
/* 1 - e^-x for x >= 0: the series below 0.25, else halve x until it is, and square. */
static float ag_one_minus_exp_neg(float x)
{
    float e;
    int32_t m = 0;
    if (!(x < 40.0f)) { return 1.0f; }
    while (x > 0.25f) { x *= 0.5f; m += 1; }
    e = x * (1.0f - x * (0.5f - x * (1.0f / 6.0f - x * (1.0f / 24.0f
        - x * (1.0f / 120.0f - x * (1.0f / 720.0f))))));
    if (m == 0) { return e; }
    e = 1.0f - e;
    while (m-- > 0) { e *= e; }
    return 1.0f - e;
}

/* SpeedAverage.step: z NaN when the sample brought no accepted speed (held). */
static void ag_speed_step(ag_state_t *s, uint32_t t_us, float z)
{
    float a, inv, dt = 0.0f;
    int32_t had_t = s->sp_have_t;
    if (!s->sp_have_t0) { s->sp_t0_us = t_us; s->sp_have_t0 = 1; }
    if (had_t) { dt = ag_sec(t_us, s->sp_t_us); }
    s->sp_t_us = t_us;
    s->sp_have_t = 1;
    if ((int32_t)(t_us - s->sp_t0_us) < ag_sp_warmup_us) { /* warm-up: passes, not stored */
        if (ag_is_finite(z)) { s->sp_out = z; }
        return;
    }
    if (!ag_is_finite(z)) { return; }
    if (s->sp_n < 2147483647) { s->sp_n += 1; }
    if (!s->sp_have) { s->sp_value = z; s->sp_have = 1; s->sp_out = z; return; }
    a = dt > 0.0f ? ag_one_minus_exp_neg(dt * ag_sp_inv_tau) : 0.0f;
    inv = 1.0f / (float)s->sp_n;
    if (a < inv) { a = inv; }
    s->sp_value += a * (z - s->sp_value);
    s->sp_out = s->sp_value;
}
#endif

#if AG_NORMATIVE
/* NormativeTable.read_one: the ankle at phase p (%) and speed v (m/s), bilinear (the phase
   periodic between the bin centres, the speed clamped to the levels); clamped, no flag. */
static void ag_nt_read(float p, float v, float out[4])
{
    float u, f, w = 0.0f, at_lo, at_hi;
    int32_t i0, i1, lo = 0, hi = 0, k;
    if (!ag_is_finite(p) || !ag_is_finite(v)) {
        out[2] = out[3] = 0.0f / 0.0f;
        return;
    }
    u = ag_wrap100(p) * ag_nt_bins_per_pct - 0.5f; /* in [-0.5, AG_NT_BINS - 0.5] */
    i0 = (int32_t)(u + 1.0f) - 1;                /* floor: u + 1 > 0 */
    f = u - (float)i0;
    if (i0 < 0) { i0 += AG_NT_BINS; }
    if (i0 >= AG_NT_BINS) { i0 -= AG_NT_BINS; }
    i1 = i0 + 1 < AG_NT_BINS ? i0 + 1 : 0;
#if AG_NT_LEVELS > 1
    if (v < ag_nt_levels[0]) { v = ag_nt_levels[0]; }
    if (v > ag_nt_levels[AG_NT_LEVELS - 1]) { v = ag_nt_levels[AG_NT_LEVELS - 1]; }
    hi = 1;
    while (hi < AG_NT_LEVELS - 1 && ag_nt_levels[hi] <= v) { hi += 1; }
    lo = hi - 1;
    w = (v - ag_nt_levels[lo]) / (ag_nt_levels[hi] - ag_nt_levels[lo]);
#else
    (void)ag_nt_levels; /* one level: the speed does not matter */
#endif
    for (k = 0; k < 2; ++k) {
        const int32_t a = lo * AG_NT_BINS * 2 + k, b = hi * AG_NT_BINS * 2 + k;
        const float a0 = AG_NT_AT(a + 2 * i0, k), a1 = AG_NT_AT(a + 2 * i1, k);
        const float b0 = AG_NT_AT(b + 2 * i0, k), b1 = AG_NT_AT(b + 2 * i1, k);
        at_lo = a0 + f * (a1 - a0);
        at_hi = b0 + f * (b1 - b0);
        u = at_lo + w * (at_hi - at_lo);
        out[2 + k] = u < ag_lo[2 + k] ? ag_lo[2 + k] : u > ag_hi[2 + k] ? ag_hi[2 + k] : u;
    }
}
#endif

/* @EVENTS@ */

void ag_init(ag_state_t *s)
{
    int32_t i, j, k;
    (void)ag_wrap100; /* used by the paper network and the filter only */
    for (i = 0; i < AG_RING; ++i) {
        for (j = 0; j < AG_N_SIGNALS; ++j) { s->ring[i][j] = 0.0f; }
    }
    for (j = 0; j < AG_N_SIGNALS; ++j) { s->good[j] = 0.0f; }
    for (k = 0; k < 4; ++k) {
        s->held[k] = 0.0f;
        s->net[k] = 0.0f;
        s->raw[k] = 0.0f / 0.0f;
        s->fx[k] = s->fv[k] = s->fref[k] = s->fvalue[k] = 0.0f;
        s->fx_ok[k] = s->fref_ok[k] = s->rejected[k] = 0;
        s->ft_us[k] = s->fref_t_us[k] = 0u;
    }
    s->head = -1;
    s->n_seen = 0;
    s->filled = 0;
    s->fill_run = 0;
    s->warming = 1;
    s->have_last_t = s->have_good = s->have_last_good = 0;
    s->last_t_us = s->last_good_t_us = 0u;
    s->rate = 0.0f;
    s->n_rejected = 0;
    s->pinned = 0;
    s->flags = 0;
    s->sp_have_t0 = s->sp_have_t = s->sp_have = s->sp_n = 0;
    s->sp_t0_us = s->sp_t_us = 0u;
    s->sp_value = s->sp_out = 0.0f;
#if AG_HAS_EVENTS
    ag_ev_init(s);
#endif
}

/* Health, outputs and the post-filter after a sample (StreamingEstimator._finish). */
static int32_t ag_finish(ag_state_t *s, int32_t have_t, uint32_t t_us, int32_t flags,
                         int32_t ran, float out[AG_N_OUT])
{
    int32_t k, accepted = 0;
    for (k = 0; k < 4; ++k) { s->raw[k] = 0.0f / 0.0f; }
    if (ran) {
        if (ag_clamp(s->net)) { flags |= AG_FLAG_CLAMPED; }
        for (k = 0; k < 4; ++k) { s->raw[k] = s->net[k]; }
#if AG_HAS_FILTER
        if (ag_f_step(s, t_us, s->net, s->rate, s->n_seen < AG_RING)) {
            flags |= AG_FLAG_REJECTED;
            s->n_rejected += 1;
        }
        accepted = !(s->rejected[0] && s->rejected[1] && s->rejected[2] && s->rejected[3]);
        for (k = 0; k < 4; ++k) { s->held[k] = s->fvalue[k]; }
#else
        for (k = 0; k < 4; ++k) { s->held[k] = s->net[k]; }
        accepted = 1;
#endif
        if (accepted) { s->last_good_t_us = t_us; s->have_last_good = 1; }
    }
#if AG_HAS_FILTER
    else if (s->fx_ok[0] && have_t) {
        for (k = 0; k < 4; ++k) { s->held[k] = s->fx_ok[k] ? ag_f_predict(s, k, t_us) : 0.0f; }
    }
    out[4] = s->fv[0];
#else
    out[4] = s->rate;
#endif
#if AG_SPEED_AVG
    if (!(flags & AG_FLAG_TIME_BACKWARDS)) {
#if AG_HAS_FILTER
        const float speed_z = ran ? s->fused[1] : 0.0f / 0.0f; /* accepted or clipped */
#else
        const float speed_z = ran ? s->raw[1] : 0.0f / 0.0f;
#endif
        ag_speed_step(s, t_us, speed_z);
        s->held[1] = s->sp_out;
    }
#endif
    for (k = 0; k < 4; ++k) { out[k] = s->held[k]; }
#if AG_HAS_EVENTS
    if (s->have_last_good) { out[0] = ag_ev_blend(s->ev_timed, out[0]); }
#endif
    if (ag_clamp(out)) { flags |= AG_FLAG_CLAMPED; }
#if AG_NORMATIVE
    if (s->have_last_good) { ag_nt_read(out[0], out[1], out); } /* after the health's inputs */
#endif
    s->flags = flags;
    if (!s->have_last_good || !have_t || (int32_t)(t_us - s->last_good_t_us) > ag_stale_us) {
        return 2;
    }
    if (s->warming) { return 3; }
    return (flags & ~AG_FLAG_CLAMPED) ? 1 : 0;
}

/* StreamingEstimator._plausible: finite outputs, angle and velocity within a range's width
   of their range, the angle not pinned at a clamp bound for AG_PINNED_TICKS in a row. */
static int32_t ag_plausible(ag_state_t *s)
{
    int32_t k, pinned;
    int32_t finite = AG_RATE_GATED ? ag_is_finite(s->rate) : 1;
    for (k = 0; k < 4; ++k) { if (!ag_is_finite(s->net[k])) { finite = 0; } }
    if (!finite) { s->pinned += 1; return 0; }
    for (k = 2; k < 4; ++k) {
        const float w = ag_hi[k] - ag_lo[k];
        if (s->net[k] < ag_lo[k] - w || s->net[k] > ag_hi[k] + w) { s->pinned += 1; return 0; }
    }
    pinned = s->net[2] >= ag_hi[2] || s->net[2] <= ag_lo[2];
    s->pinned = pinned ? s->pinned + 1 : 0;
    return s->pinned < AG_PINNED_TICKS;
}

int32_t ag_step(ag_state_t *s, uint32_t time_us, const float imu[AG_N_IMU], float out[AG_N_OUT])
{
    float x[AG_N_INPUTS];
    int32_t i, j, bad = 0, finite = 1, flags = 0;
    if (s->have_last_t && (int32_t)(time_us - s->last_t_us) <= 0) {
        return ag_finish(s, s->have_last_t, s->last_t_us, AG_FLAG_TIME_BACKWARDS, 0, out);
    }
#if AG_HAS_EVENTS
    s->ev_timed = ag_ev_time(s, time_us, imu);
#endif
    for (j = 0; j < AG_N_SIGNALS; ++j) { /* only the signals the model uses are checked */
        const float v = imu[ag_sig_index[j]];
        const float a = v < 0.0f ? -v : v;
        if (!(a <= ag_bound[ag_sig_index[j]])) { bad = 1; }
        if (!ag_is_finite(v)) { finite = 0; }
    }
    if (bad) { flags |= finite ? AG_FLAG_OUT_OF_RANGE : AG_FLAG_NONFINITE; }
    if (s->have_last_t && s->have_good) {
        const float gap = ag_sec(time_us, s->last_t_us) * ag_rate_hz;
        const int32_t missing = (int32_t)(gap + 0.5f) - 1;
        if (missing >= 1) {
            flags |= AG_FLAG_GAP;
            for (i = 0; i < missing && i < AG_RING; ++i) { ag_push(s, s->good); }
            s->filled = 0;
            ag_filled_in(s, missing);
        }
    }
    s->last_t_us = time_us;
    s->have_last_t = 1;
    if (bad) {
        if (s->have_good) { ag_push(s, s->good); s->filled = 0; ag_filled_in(s, 1); }
        return ag_finish(s, 1, time_us, flags, 0, out);
    }
    for (j = 0; j < AG_N_SIGNALS; ++j) { s->good[j] = imu[ag_sig_index[j]]; }
    s->have_good = 1;
    ag_push(s, s->good);
    if (s->filled < 2147483647) { s->filled += 1; }
    s->fill_run = 0;
    if (s->filled < AG_RING) { flags |= AG_FLAG_FILLED_HISTORY; } else { s->warming = 0; }
    for (i = 0; i < AG_N_TAPS; ++i) {
        int32_t k = s->head - ag_lags[i];
        if (k < 0) { k += AG_RING; }
        for (j = 0; j < AG_N_SIGNALS; ++j) { x[i * AG_N_SIGNALS + j] = s->ring[k][j]; }
    }
    ag_run(x, s->net, &s->rate);
    if (!ag_plausible(s)) { return ag_finish(s, 1, time_us, flags | AG_FLAG_IMPLAUSIBLE, 0, out); }
    return ag_finish(s, 1, time_us, flags, 1, out);
}
"""

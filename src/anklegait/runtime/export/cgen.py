"""C99 code generation for a :class:`~anklegait.runtime.spec.RuntimeModel`.

:func:`generate_c` returns the header and the source of one model. The source holds the
weights (:class:`WeightOptions`: float32 or q15, see :mod:`.quant`) as ``static const``
arrays (flash on a microcontroller) or as initialised ``static`` arrays (``.data``: RAM, its
initial image in flash, copied by the firmware's start-up code), the ring buffer of
the causal history lives in a caller-owned ``ag_state_t`` (RAM), and every scratch buffer
is a fixed-size local array, so a step uses no heap and a fixed stack. The maths follows
the numbered steps of ``runtime/spec.py`` (window, input normalisation, the two stages,
de-normalisation, decoding) in float32 (the q15 network in integers between a float32
input and output); only hardware FPU operations are used.

The C interface (``anklegait_model.h``)::

    void    ag_init(ag_state_t *s);
    int32_t ag_step(ag_state_t *s, uint32_t time_us, const float imu[AG_N_IMU],
                    float out[AG_N_OUT]);            /* returns the health, 0/1/2 */
    void    ag_forward_window(const float x[AG_N_INPUTS], float out[AG_N_OUT]);
    void    ag_forward_targets(const float x[AG_N_INPUTS], float y[AG_N_TARGETS]);

``imu`` holds the six IMU signals in ``anklegait.data.schema.IMU_COLUMNS`` order (deg, deg/s),
one sample per call at the export's sample rate; ``out`` receives :data:`OUTPUTS`. The step
follows ``runtime.stream.StreamingEstimator`` (:mod:`.cstream`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from anklegait.data.schema import IMU_COLUMNS
from anklegait.errors import AnkleGaitError
from anklegait.runtime.export.cevents import event_header_defines
from anklegait.runtime.export.cstream import (
    normative_steps,
    normative_table_bytes,
    state_fields,
    step_source,
    table_format,
)
from anklegait.runtime.export.kernels import (
    COL_PAD,
    DENSE_C,
    PHASE_C,
    ROW_PAD,
    SELECT_C,
    c_float,
)
from anklegait.runtime.export.qkernels import (
    ARM_MV_FRAME,
    Q15_C,
    SELECT_Q15_C,
    arm_mv_source,
    arm_rows,
    arm_weight_order,
)
from anklegait.runtime.export.quant import PaddedShape, QLayer, QNetwork, quantize_model
from anklegait.runtime.health import MotionLimits, SensorLimits
from anklegait.runtime.normative import check_stage2
from anklegait.runtime.spec import RuntimeModel
from anklegait.runtime.stream import PINNED_TICKS, normative_table
from anklegait.streaming.smoothing import SmootherConfig

#: The values ``ag_step`` writes, in order.
OUTPUTS: tuple[str, ...] = (
    "phase_pct",
    "speed_mps",
    "ankle_angle_deg",
    "ankle_velocity_dps",
    "phase_rate_pct_s",
)
HEADER_NAME = "anklegait_model.h"
SOURCE_NAME = "anklegait_model.c"


def _pad(n: int, multiple: int) -> int:
    return -(-n // multiple) * multiple


@dataclass(frozen=True)
class PaddedLayer(PaddedShape):
    """A dense layer's weights zero-padded to the kernels' block sizes."""

    weight: NDArray[np.float32]  # (n_out_pad, n_in_pad), row-major
    bias: NDArray[np.float32]  # (n_out_pad,)
    n_in: int
    n_out: int
    relu: bool


def padded_layers(model: RuntimeModel) -> tuple[list[PaddedLayer], list[PaddedLayer]]:
    """Stage 1 and stage 2 layers with rows padded to ROW_PAD and inputs to COL_PAD."""
    stages = []
    for layers in (model.stage1, model.stage2):
        out = []
        for layer in layers:
            w = np.zeros((_pad(layer.n_out, ROW_PAD), _pad(layer.n_in, COL_PAD)), np.float32)
            w[: layer.n_out, : layer.n_in] = layer.weight
            b = np.zeros(w.shape[0], np.float32)
            b[: layer.n_out] = layer.bias
            out.append(PaddedLayer(w, b, layer.n_in, layer.n_out, layer.relu))
        stages.append(out)
    return stages[0], stages[1]


def _floats(values: NDArray[np.floating], per_line: int = 6) -> str:
    """C initialiser text; 9 significant digits round-trip a float32 exactly."""
    flat = np.asarray(values, dtype=np.float32).ravel()
    items = [c_float(float(v)) for v in flat]
    lines = [", ".join(items[i : i + per_line]) for i in range(0, len(items), per_line)]
    return "    " + ",\n    ".join(lines)


class CodegenError(AnkleGaitError, ValueError):
    """The model cannot be written as C (the message names the array)."""


def _array(name: str, values: NDArray[np.floating], storage: str = "static const") -> str:
    """A float array (``storage``: its qualifiers); a non-finite value is refused (C has no
    literal for it: ``nan.0f`` would not compile, and a model holding one outputs NaN)."""
    if not bool(np.all(np.isfinite(np.asarray(values, dtype=np.float32)))):
        raise CodegenError(f"C export: array '{name}' holds a non-finite value; refused")
    n = int(np.asarray(values).size)
    return f"{storage} float {name}[{n}] = {{\n{_floats(values)}\n}};\n"


def _int_array(name: str, values: NDArray[np.integer], ctype: str, storage: str) -> str:
    """An integer array, 4-byte aligned (the M4 kernel loads int16 pairs with ``ldm``)."""
    flat = [str(int(v)) for v in np.asarray(values).ravel()]
    lines = [", ".join(flat[i : i + 16]) for i in range(0, len(flat), 16)]
    body = "    " + ",\n    ".join(lines)
    attr = "__attribute__((aligned(4)))"
    return f"{storage} {ctype} {attr} {name}[{len(flat)}] = {{\n{body}\n}};\n"


#: Weight number formats ``generate_c`` writes.
WEIGHT_FORMATS: tuple[str, ...] = ("f32", "q15")
#: Where the weights live on the board: flash (``static const``), the main SRAM or the
#: 64 KB core-coupled memory (initialised arrays, copied from flash at start-up), or
#: ``auto``: flash, except ``sram_bytes`` of whole q15 row blocks in SRAM (float32: flash).
WEIGHT_PLACES: tuple[str, ...] = ("flash", "sram", "ccm", "auto")

#: ``AG_CCM``: the CCM section on the Arm target (``.ccmdata``, see m4f.LINKER_LD).
_CCM_C = """#if defined(__arm__)
#define AG_CCM __attribute__((section(".ccmdata")))
#else
#define AG_CCM
#endif
"""
_STORAGE = {"flash": "static const", "sram": "static", "ccm": "AG_CCM static"}


@dataclass(frozen=True)
class WeightOptions:
    """The weights' number format (:data:`WEIGHT_FORMATS`) and memory (:data:`WEIGHT_PLACES`)."""

    format: str = "f32"
    placed_in: str = "flash"
    #: ``auto``: bytes of q15 weight row blocks placed in SRAM (the rest stays in flash)
    sram_bytes: int = 0

    def __post_init__(self) -> None:
        if self.format not in WEIGHT_FORMATS:
            raise CodegenError(f"weight format must be one of {WEIGHT_FORMATS}: {self.format!r}")
        if self.placed_in not in WEIGHT_PLACES:
            raise CodegenError(f"weights_in must be one of {WEIGHT_PLACES}: {self.placed_in!r}")

    @property
    def storage(self) -> str:
        """C qualifiers of the network's arrays (``auto``: of those in flash)."""
        return _STORAGE["flash" if self.placed_in == "auto" else self.placed_in]


@dataclass(frozen=True)
class CSource:
    """The generated files and the sizes the report needs."""

    header: str
    source: str
    weight_bytes: int
    macs_per_step: int
    padded_macs_per_step: int
    state_floats: int
    weight_format: str = "f32"
    weights_in: str = "flash"
    #: stack bytes of the assembly kernels (GCC's call graph does not see their frames)
    asm_frames: dict[str, int] = field(default_factory=dict)
    #: weight bytes in RAM (SRAM or CCM; copied from flash at start-up)
    ram_weight_bytes: int = 0
    #: flash bytes of the normative stage 2's table (0: the network's stage 2)
    normative_table_bytes: int = 0
    #: the table's cells: ``f32`` or ``int16`` (None: the network's stage 2)
    normative_table_format: str | None = None
    #: the int16 table's steps (deg, deg/s per code; a read is off by at most half a step)
    normative_quant_step_deg: float | None = None
    normative_quant_step_dps: float | None = None


@dataclass(frozen=True)
class StepOptions:
    """What ``StreamingEstimator`` takes besides the model (its defaults)."""

    rate_hz: float = 100.0
    stale_after_s: float = 0.05
    limits: MotionLimits = field(default_factory=MotionLimits)
    sensor: SensorLimits = field(default_factory=SensorLimits)
    #: time constant (s) of the output speed's average (0: off), as in ``StreamingEstimator``
    speed_tau_s: float = SmootherConfig().speed_tau_s
    #: estimates in a row with the angle at a clamp bound that make it implausible
    pinned_ticks: int = PINNED_TICKS
    #: ``network`` (default) or ``normative``: the ankle from the model's normative table
    stage2: str = "network"

    def __post_init__(self) -> None:
        check_stage2(self.stage2)


def generate_c(
    model: RuntimeModel, options: StepOptions | None = None, weights: WeightOptions | None = None
) -> CSource:
    """Header and source of ``model`` streaming at ``options.rate_hz`` with ``weights``
    (default float32 in flash)."""
    options = options or StepOptions()
    weights = weights or WeightOptions()
    rate_hz = options.rate_hz
    lags = [int(v) for v in model.lag_samples(rate_hz)]
    ring = max(lags) + 1
    n_in = model.n_inputs
    arrays = [
        _array("ag_in_mean", model.input_mean),
        _array("ag_in_scale", model.input_scale),
        _array("ag_t_mean", model.target_mean.astype(np.float32)),
        _array("ag_t_scale", model.target_scale.astype(np.float32)),
    ]
    norm_bytes = 4 * (2 * n_in + 2 * len(model.target_names))
    net = _q15_network(model, weights) if weights.format == "q15" else _f32_network(model, weights)
    header = _header(model.n_signals, n_in, ring, len(lags), model, rate_hz)
    source = "\n".join(
        [
            _preamble(model, rate_hz, lags, weights),
            *arrays,
            net.text,
            PHASE_C,
            _decode(model),
            _step(model, lags, options, table_format(weights.format)),
        ]
    )
    macs = sum(la.n_in * la.n_out for la in model.layers)
    table = normative_table(model) if options.stage2 == "normative" else None
    fmt = table_format(weights.format) if table is not None else None
    steps = normative_steps(table) if table is not None and fmt == "int16" else (None, None)
    return CSource(
        header,
        source,
        norm_bytes + net.weight_bytes,
        macs,
        net.padded_macs,
        ring * model.n_signals,
        weights.format,
        weights.placed_in,
        net.asm_frames,
        net.ram_weight_bytes,
        normative_table_bytes(table, fmt or "f32"),
        fmt,
        *steps,
    )


@dataclass(frozen=True)
class _Network:
    """The C of ``ag_network`` with its arrays and kernels, and what it costs."""

    text: str
    weight_bytes: int
    padded_macs: int
    asm_frames: dict[str, int] = field(default_factory=dict)
    ram_weight_bytes: int = 0


def _f32_network(model: RuntimeModel, weights: WeightOptions) -> _Network:
    s1, s2 = padded_layers(model)
    n_in_pad = s1[0].n_in_pad
    s2_in_pad = s2[0].n_in_pad
    max_width = max([n_in_pad, s2_in_pad] + [la.n_out_pad for la in s1 + s2])
    st = weights.storage
    arrays = [_CCM_C] if weights.placed_in == "ccm" else []
    nbytes = 0
    for stage, layers in (("s1", s1), ("s2", s2)):
        for i, la in enumerate(layers):
            arrays.append("#if AG_ARM_KERNEL\n" + _array(f"ag_{stage}w{i}", la.weight, st))
            arrays.append("#else\n" + _array(f"ag_{stage}w{i}", la.weight.T, st) + "#endif\n")
            arrays.append(_array(f"ag_{stage}b{i}", la.bias, st))
            nbytes += 4 * (la.weight.size + la.bias.size)
    forward = _forward(s1, s2, model, s1[-1].n_out, n_in_pad, s2_in_pad, max_width)
    text = "\n".join([SELECT_C, *arrays, DENSE_C, forward])
    padded = sum(la.n_in_pad * la.n_out_pad for la in s1 + s2)
    in_ram = nbytes if weights.placed_in in ("sram", "ccm") else 0
    return _Network(text, nbytes, padded, {}, in_ram)


def _q15_network(model: RuntimeModel, weights: WeightOptions) -> _Network:
    qn = quantize_model(model, ROW_PAD)
    parts = [SELECT_Q15_C, _CCM_C if weights.placed_in == "ccm" else "", Q15_C]
    frames: dict[str, int] = {}
    ram_rows = _sram_rows(qn, weights.sram_bytes if weights.placed_in == "auto" else 0)
    for stage, layers in (("s1", qn.stage1), ("s2", qn.stage2)):
        for i, la in enumerate(layers):
            k = ram_rows.get((stage, i), 0)
            parts += _q15_layer_arrays(stage, i, la, k, weights.storage)
            frames[f"ag_mv_{stage}_{i}"] = ARM_MV_FRAME
    parts.append(_q15_forward(qn, model))
    padded = sum(la.n_in_pad * la.n_out_pad for la in qn.layers)
    in_ram = qn.nbytes if weights.placed_in in ("sram", "ccm") else 0
    if ram_rows:
        named = {("s1", i): la for i, la in enumerate(qn.stage1)}
        named.update({("s2", i): la for i, la in enumerate(qn.stage2)})
        in_ram = sum(2 * k * named[key].n_in_pad for key, k in ram_rows.items())
    return _Network("\n".join(parts), qn.nbytes, padded, frames, in_ram)


def _sram_rows(qn: QNetwork, budget: int) -> dict[tuple[str, int], int]:
    """Rows (whole kernel blocks, first rows first) of each layer placed in SRAM: the
    largest layers first, as many blocks as ``budget`` bytes hold (every flash byte costs
    the same 5/16 wait cycles, so which block moves does not matter, only how many)."""
    layers = [(("s1", i), la) for i, la in enumerate(qn.stage1)]
    layers += [(("s2", i), la) for i, la in enumerate(qn.stage2)]
    out: dict[tuple[str, int], int] = {}
    for key, la in sorted(layers, key=lambda kv: -kv[1].weight.nbytes):
        rows = arm_rows(la.n_out_pad)
        block = rows * la.n_in_pad * 2
        n = min(la.n_out_pad // rows, max(budget, 0) // block)
        if n:
            out[key] = n * rows
            budget -= n * block
    return out


def _q15_layer_arrays(stage: str, i: int, la: QLayer, k: int, storage: str) -> list[str]:
    """Weight and bias arrays of one q15 layer and its ``AG_MV_`` call: rows ``[0, k)`` in
    SRAM (``..._ram``, initialised ``.data``), the others with ``storage``."""
    name, kernel = f"ag_{stage}w{i}", f"ag_mv_{stage}_{i}"
    rows = arm_rows(la.n_out_pad)
    parts: dict[str, tuple[str, NDArray[np.int16], int]] = {}
    if k:
        parts["ram"] = (f"{name}_ram", la.weight[:k], 0)
    if k < la.n_out_pad:
        parts["rom"] = (name, la.weight[k:], k)
    arm, host, calls_arm, calls_host = [], [], [], []
    for where, (arr, w, first) in parts.items():
        st = "static" if where == "ram" else storage
        arm.append(_int_array(arr, arm_weight_order(w, rows), "int16_t", st))
        host.append(_int_array(arr, w, "int16_t", st))
        n = int(w.shape[0])
        calls_arm.append(f"{kernel}({arr}, (x), (acc) + {first}, {n // rows}, (post));")
        calls_host.append(f"ag_mv({arr}, (x), (acc) + {first}, {n}, {la.n_in_pad});")
    return [
        "#if AG_ARM_KERNEL",
        *arm,
        arm_mv_source(kernel, la.n_out_pad, la.n_in_pad),
        f"#define AG_MV_{stage}_{i}(x, acc, post) do {{ {' '.join(calls_arm)} }} while (0)",
        "#else",
        *host,
        f"#define AG_MV_{stage}_{i}(x, acc, post) do {{ (void)(post); {' '.join(calls_host)} }}"
        " while (0)",
        "#endif",
        _int_array(f"ag_{stage}b{i}", la.bias, "int32_t", storage),
    ]


def _q15_layers(stage: str, layers: tuple[QLayer, ...], out: str) -> list[str]:
    """Calls of one q15 stage from the q15 input in ``q`` to float outputs at ``out``. One
    q15 buffer is enough: a layer reads ``q`` into ``acc``, the requantisation then
    overwrites ``q`` with the next layer's input."""
    lines = []
    for i, la in enumerate(layers):
        relu = int(la.relu)
        # zero biases are zero at any shift: 0 keeps them on the fused fast path
        shift = f"{la.b_exp - la.w_exp} - e" if la.bias.any() else "0"
        lines += [
            f"    used = ag_post_init(&post, ag_{stage}b{i}, {shift}, {relu});",
            f"    AG_MV_{stage}_{i}(q, acc, used);",
            f"    post.bq = ag_{stage}b{i};",
            f"    m = ag_post_done(used, &post, acc, {la.n_out}, {relu});",
            f"    e += {la.w_exp};",
        ]
        if i + 1 < len(layers):
            nxt = layers[i + 1]
            lines.append(f"    ag_requant(acc, m, q, {la.n_out}, {nxt.n_in_pad}, &e, {nxt.e_cap});")
        else:
            lines.append(f"    ag_qout(acc, {out}, {la.n_out}, e);")
    return lines


def _q15_forward(qn: QNetwork, model: RuntimeModel) -> str:
    """``ag_network`` in q15 (quant.forward_targets, step for step)."""
    s1, s2 = qn.stage1, qn.stage2
    n_mid = s1[-1].n_out
    n_x = model.n_inputs if model.stage2_takes_input else 0
    s2_pad = s2[0].n_in_pad
    width = max(la.n_in_pad for la in qn.layers)
    rows = max(la.n_out_pad for la in qn.layers)
    n1_pad = _pad(model.n_inputs, COL_PAD)
    aligned = "__attribute__((aligned(4)))"
    lines = [
        "/* Stages 1 and 2 in q15 on the normalised, zero-padded input xn (see quant.py). */",
        f"static void ag_network(const float xn[{n1_pad}], float y[{len(model.target_names)}])",
        "{",
        f"    int16_t q[{width}] {aligned};",
        f"    int32_t acc[{rows}];",
        f"    float s2in[{s2_pad}];",
        "    int32_t e, i;",
        "    uint32_t m;",
        "    ag_post_t post, *used;",
        f"    ag_qin(xn, q, {s1[0].n_in_pad}, &e, {s1[0].e_cap});",
        *_q15_layers("s1", s1, "y"),
    ]
    if n_x:
        lines.append(f"    for (i = 0; i < {n_x}; ++i) {{ s2in[i] = xn[i]; }}")
    lines.append(f"    for (i = 0; i < {n_mid}; ++i) {{ s2in[{n_x} + i] = y[i]; }}")
    lines.append(f"    for (i = {n_x + n_mid}; i < {s2_pad}; ++i) {{ s2in[i] = 0.0f; }}")
    lines.append(f"    ag_qin(s2in, q, {s2_pad}, &e, {s2[0].e_cap});")
    lines += _q15_layers("s2", s2, f"y + {n_mid}")
    lines.append("}")
    return "\n".join(lines) + "\n"


def _header(
    n_sig: int, n_in: int, ring: int, n_taps: int, model: RuntimeModel, rate_hz: float
) -> str:
    outs = "\n".join(f" *   out[{i}] {name}" for i, name in enumerate(OUTPUTS))
    return f"""/* Generated by `anklegait export --format c`: gait phase, speed and ankle from one
 * shank IMU, one sample per step (see docs/runtime.md). */
#ifndef ANKLEGAIT_MODEL_H
#define ANKLEGAIT_MODEL_H

#include <stdint.h>

#define AG_N_IMU 6        /* IMU signals per sample (IMU_COLUMNS order, deg and deg/s) */
#define AG_N_SIGNALS {n_sig}    /* signals the network uses */
#define AG_N_TAPS {n_taps}       /* history taps */
#define AG_N_INPUTS {n_in}    /* network inputs: taps x signals, newest tap first */
#define AG_RING {ring}        /* history ring buffer length (samples) */
#define AG_N_OUT {len(OUTPUTS)}
#define AG_N_TARGETS {len(model.target_names)} /* normalised network outputs */
#define AG_HEALTH_OK 0
#define AG_HEALTH_DEGRADED 1
#define AG_HEALTH_STALE 2
{event_header_defines(model.event_phase, rate_hz)}
typedef struct {{
    float ring[AG_RING][AG_N_SIGNALS];
    int32_t head;            /* index of the newest sample (-1: none yet) */
{state_fields(model)}
}} ag_state_t;

/* Reset the state (a new trial or a restart). */
void ag_init(ag_state_t *s);
/* One IMU sample at time_us (microseconds, any origin, wraps safely); writes the estimates
 * and returns the health (AG_HEALTH_*); s->flags holds the SampleFlag bits. Never fails.
{outs}
 */
int32_t ag_step(ag_state_t *s, uint32_t time_us, const float imu[AG_N_IMU], float out[AG_N_OUT]);
/* The network alone on one raw window (tap-major, newest first): out as ag_step, unclamped,
 * unfiltered; out[4] is the network's phase rate. */
void ag_forward_window(const float x[AG_N_INPUTS], float out[AG_N_OUT]);
/* The network's normalised targets (before de-normalisation) on one raw window. */
void ag_forward_targets(const float x[AG_N_INPUTS], float y[AG_N_TARGETS]);

#endif
"""


def _preamble(model: RuntimeModel, rate_hz: float, lags: list[int], weights: WeightOptions) -> str:
    where = {
        "flash": "static const (flash)",
        "sram": "initialised static arrays (.data: SRAM, copied from flash by the start-up code)",
        "ccm": "initialised static arrays in .ccmdata (CCM RAM, copied from flash at start-up)",
        "auto": f"static const (flash) except {weights.sram_bytes} bytes of row blocks "
        "(*_ram: .data, SRAM, copied from flash by the start-up code)",
    }[weights.placed_in]
    return f"""/* Generated by `anklegait export --format c`
 * arch {model.arch}, {model.macs} MACs/step, signals {", ".join(model.signals)},
 * history lags {lags} samples at {rate_hz:g} Hz.
 * No heap, no libm: only FPU and integer arithmetic.
 * Weights: {weights.format}, {where}. */
#include <stddef.h>
#include <stdint.h>
#include "{HEADER_NAME}"
"""


def _forward(
    s1: list[PaddedLayer],
    s2: list[PaddedLayer],
    model: RuntimeModel,
    n_mid: int,
    n_in_pad: int,
    s2_in_pad: int,
    max_width: int,
) -> str:
    lines = [
        "/* Stages 1 and 2 on the normalised, zero-padded input xn; writes y (targets). */",
        f"static void ag_network(const float xn[{n_in_pad}], float y[{len(model.target_names)}])",
        "{",
        f"    float bufa[{max_width}];",
        f"    float bufb[{max_width}];",
        f"    float s2in[{s2_in_pad}];",
        "    int32_t i;",
    ]
    src = "xn"
    for i, la in enumerate(s1):
        dst = "bufa" if i % 2 == 0 else "bufb"
        lines.append(
            f"    ag_dense(ag_s1w{i}, ag_s1b{i}, {src}, {dst}, {la.n_out_pad}, {la.n_in_pad},"
            f" {int(la.relu)});"
        )
        lines += _zero_tail(dst, la.n_out, s1[i + 1].n_in_pad if i + 1 < len(s1) else 0)
        src = dst
    mid = src
    n_x = model.n_inputs if model.stage2_takes_input else 0
    if n_x:
        lines.append(f"    for (i = 0; i < {n_x}; ++i) {{ s2in[i] = xn[i]; }}")
    lines.append(
        f"    for (i = 0; i < {n_mid}; ++i) {{ s2in[{n_x} + i] = {mid}[i]; y[i] = {mid}[i]; }}"
    )
    lines.append(f"    for (i = {n_x + n_mid}; i < {s2_in_pad}; ++i) {{ s2in[i] = 0.0f; }}")
    src = "s2in"
    for i, la in enumerate(s2):
        dst = "bufb" if src == "bufa" else "bufa"
        lines.append(
            f"    ag_dense(ag_s2w{i}, ag_s2b{i}, {src}, {dst}, {la.n_out_pad}, {la.n_in_pad},"
            f" {int(la.relu)});"
        )
        lines += _zero_tail(dst, la.n_out, s2[i + 1].n_in_pad if i + 1 < len(s2) else 0)
        src = dst
    n_fin = s2[-1].n_out
    lines.append(f"    for (i = 0; i < {n_fin}; ++i) {{ y[{n_mid} + i] = {src}[i]; }}")
    lines.append("}")
    return "\n".join(lines) + "\n"


def _zero_tail(buf: str, n_valid: int, n_next: int) -> list[str]:
    if n_next <= n_valid:
        return []
    return [f"    for (i = {n_valid}; i < {n_next}; ++i) {{ {buf}[i] = 0.0f; }}"]


def _decode(model: RuntimeModel) -> str:
    n_t = len(model.target_names)
    head = [
        "/* De-normalise the targets and decode the outputs (runtime/spec.py steps 5-6). */",
        f"static void ag_decode(const float yn[{n_t}], float out[4], float *rate)",
        "{",
        f"    float y[{n_t}];",
        "    int32_t i;",
        f"    for (i = 0; i < {n_t}; ++i) {{ y[i] = yn[i] * ag_t_scale[i] + ag_t_mean[i]; }}",
    ]
    if model.arch == "paper":
        body = [
            "    out[0] = ag_wrap100(y[0]);",
            "    out[1] = y[1];",
            "    out[2] = y[2];",
            "    out[3] = y[3];",
            "    *rate = 0.0f / 0.0f;",
        ]
    else:
        vel = {
            "direct": "y[5]",
            "chain": "y[6] * y[3]",
            "mean": "0.5f * (y[5] + y[6] * y[3])",
        }[model.velocity_mode]
        body = [
            "    out[0] = ag_phase_pct(y[1], y[0]);",
            "    out[1] = y[2];",
            "    out[2] = y[4];",
            f"    out[3] = {vel};",
            "    *rate = y[3];",
        ]
    unused = ["    (void)ag_phase_pct;"] if model.arch == "paper" else []
    return "\n".join([*head, *body, *unused, "}"]) + "\n"


def _step(model: RuntimeModel, lags: list[int], options: StepOptions, table_fmt: str) -> str:
    n_in = model.n_inputs
    n_in_pad = _pad(n_in, COL_PAD)
    sig = ", ".join(str(IMU_COLUMNS.index(s)) for s in model.signals)
    lag_list = ", ".join(str(v) for v in lags)
    run = f"""static const int32_t ag_sig_index[AG_N_SIGNALS] = {{{sig}}};
static const int32_t ag_lags[AG_N_TAPS] = {{{lag_list}}};

void ag_forward_targets(const float x[AG_N_INPUTS], float y[AG_N_TARGETS])
{{
    float xn[{n_in_pad}];
    int32_t i;
    for (i = 0; i < AG_N_INPUTS; ++i) {{ xn[i] = (x[i] - ag_in_mean[i]) / ag_in_scale[i]; }}
    for (i = AG_N_INPUTS; i < {n_in_pad}; ++i) {{ xn[i] = 0.0f; }}
    ag_network(xn, y);
}}

static void ag_run(const float x[AG_N_INPUTS], float net[4], float *rate)
{{
    float y[AG_N_TARGETS];
    ag_forward_targets(x, y);
    ag_decode(y, net, rate);
}}

void ag_forward_window(const float x[AG_N_INPUTS], float out[AG_N_OUT])
{{
    ag_run(x, out, &out[4]);
}}
"""
    stream = step_source(
        model,
        options.rate_hz,
        options.stale_after_s,
        options.limits,
        options.sensor,
        options.speed_tau_s,
        options.pinned_ticks,
        options.stage2,
        table_fmt,
    )
    return run + stream

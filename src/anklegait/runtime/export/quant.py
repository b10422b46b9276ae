"""q15 weights and activations for the exported C: the quantiser and its numpy reference.

Why q15 (not int8, not float32): at 84k MACs a 1 ms step leaves 2.1 cycles per MAC, which
float32 cannot reach (one ``vfma`` is 3 cycles). The Cortex-M4's ``smlad`` does two 16 x 16
bit multiplies and a 32-bit accumulate in one cycle on operands loaded as 32-bit pairs; int8
weights would halve the flash traffic but need a ``sxtb16`` per weight pair to widen them,
which costs what it saves, and lose 8 bits. The arithmetic (:class:`Q15Format`):

- **weights**: ``w_q = round(w * 2**e)`` in int16 with one power-of-two scale per layer
  (``e`` the largest exponent with ``max |w_q| <= 32767`` *and* ``sum |w_q| <= 65535`` on
  every row); the second bound makes a row's dot product with any q15 vector ``|acc| <=
  65535 * 32768 < 2**31``, so the 32-bit accumulator of ``smlad`` never wraps and never
  sets the Q flag, and the integer sum is exact in any order (the host's plain C loop
  equals the M4's ``smlad``). One scale per layer, not per row: a per-row scale needs a
  shift per output to align the rows (about 7 of the 24 cycles an output costs between
  layers) and is not needed for accuracy: on held-out recordings the q15 RMSEs are within
  0.06 % (per row) and 0.2 % (per layer) of float32's (docs/runtime.md).
- **activations**: block floating point, one exponent per vector computed at run time: the
  network input is scaled by the power of two that puts ``max |x|`` in [2**14, 2**15) and
  rounded half away from zero; a hidden layer's int32 outputs are shifted right (rounding)
  until ``max |y| < 2**15``. No float operation between the layers.
- **biases**: int32 at their own exponent (``|b_q| < 2**30``), shifted at run time to the
  accumulator's exponent and added with saturation. A layer's input exponent is capped at
  :attr:`QLayer.e_cap` (the accumulator's exponent then never exceeds the bias's), so the
  bias is only ever shifted right: an input that is small against the bias (all zeros, dead
  ReLUs) is scaled to the bias, not the bias saturated to the input.
- a stage's last layer is converted back to float32: ``float(y) * 2**-e``.

Every step is integer (or exactly rounded float32 with the same operations in C), so this
module's :func:`forward_targets` equals the host C and the Cortex-M4F build bit for bit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from anklegait.errors import ParameterError
from anklegait.runtime.spec import Dense, RuntimeModel

I64 = NDArray[np.int64]
F32 = NDArray[np.float32]


@dataclass(frozen=True)
class Q15Format:
    """Constants of the q15 arithmetic (see the module docstring for why each is what it is)."""

    #: largest |weight| and |activation| code (int16, symmetric)
    q_max: int = 32767
    #: largest sum of a row's |weight| codes: 65535 * 32768 < 2**31 (no accumulator wrap)
    row_l1_max: int = 65535
    #: activations are scaled so that max |x| is below 2**act_bits
    act_bits: int = 15
    #: biases are stored with |b_q| < 2**bias_bits
    bias_bits: int = 30
    #: inputs per row are padded to a multiple of this (two smlad pairs)
    col_pad: int = 4
    #: the float input's block exponent is clamped to [exp_min, exp_max] (2**e stays normal)
    exp_min: int = -126
    exp_max: int = 100


Q15 = Q15Format()


def _pad(n: int, multiple: int) -> int:
    return -(-n // multiple) * multiple


class PaddedShape:
    """``n_in_pad`` / ``n_out_pad`` of a layer whose ``weight`` is zero padded to the kernels'
    block sizes (row-major ``(n_out_pad, n_in_pad)``)."""

    weight: NDArray[np.generic]

    @property
    def n_in_pad(self) -> int:
        """Padded input width."""
        return int(self.weight.shape[1])

    @property
    def n_out_pad(self) -> int:
        """Padded output width."""
        return int(self.weight.shape[0])


@dataclass(frozen=True)
class QLayer(PaddedShape):
    """One dense layer in q15: ``y = sat(W_q x_q + b_q)`` at a run-time exponent."""

    weight: NDArray[np.int16]  # (n_out_pad, n_in_pad), row-major, zero padded
    w_exp: int  # the weights are w_q * 2**-w_exp
    bias: NDArray[np.int32]  # (n_out_pad,) round(b * 2**b_exp)
    b_exp: int
    n_in: int
    n_out: int
    relu: bool

    @property
    def e_cap(self) -> int:
        """Largest input exponent: the accumulator's (``e_x + w_exp``) stays <= ``b_exp``,
        so the bias is shifted right only (no cap for zero biases)."""
        return self.b_exp - self.w_exp if self.bias.any() else BIG_EXP

    @property
    def nbytes(self) -> int:
        """Bytes of its constants (int16 weights, int32 biases)."""
        return int(self.weight.nbytes + self.bias.nbytes)


def _row_exponent(w: NDArray[np.float64], fmt: Q15Format) -> int | None:
    """Largest ``e`` with ``max |round(w 2**e)| <= q_max`` and ``sum |...| <= row_l1_max``."""
    a = float(np.max(np.abs(w), initial=0.0))
    if a == 0.0:
        return None
    e = int(np.floor(np.log2(fmt.q_max / a)))
    while np.abs(np.rint(w * 2.0**e)).max() > fmt.q_max or (
        np.abs(np.rint(w * 2.0**e)).sum() > fmt.row_l1_max
    ):
        e -= 1
    return e


def quantize_layer(layer: Dense, n_in_pad: int, n_out_pad: int, fmt: Q15Format = Q15) -> QLayer:
    """``layer`` (float32) as a :class:`QLayer` padded to ``(n_out_pad, n_in_pad)``."""
    w = np.asarray(layer.weight, np.float64)
    exps = [_row_exponent(row, fmt) for row in w]
    known = [e for e in exps if e is not None]
    w_exp = min(known) if known else 0
    wq = np.zeros((n_out_pad, n_in_pad), np.int16)
    wq[: layer.n_out, : layer.n_in] = np.rint(w * 2.0**w_exp).astype(np.int16)
    b = np.asarray(layer.bias, np.float64)
    bmax = float(np.max(np.abs(b), initial=0.0))
    b_exp = int(np.floor(np.log2((2.0**fmt.bias_bits - 1) / bmax))) if bmax > 0 else 0
    bq = np.zeros(n_out_pad, np.int32)
    bq[: layer.n_out] = np.rint(b * 2.0**b_exp).astype(np.int32)
    return QLayer(wq, w_exp, bq, b_exp, layer.n_in, layer.n_out, bool(layer.relu))


@dataclass(frozen=True)
class QNetwork:
    """The two stages of a :class:`RuntimeModel` in q15 (``stage2_takes_input`` as there)."""

    stage1: tuple[QLayer, ...]
    stage2: tuple[QLayer, ...]
    n_inputs: int
    stage2_takes_input: bool
    fmt: Q15Format = Q15

    @property
    def layers(self) -> tuple[QLayer, ...]:
        """Stage 1 then stage 2."""
        return self.stage1 + self.stage2

    @property
    def nbytes(self) -> int:
        """Bytes of all layers' constants."""
        return sum(la.nbytes for la in self.layers)


def quantize_model(model: RuntimeModel, row_pad: int = 4, fmt: Q15Format = Q15) -> QNetwork:
    """Quantise ``model``'s layers; rows are padded to ``row_pad``, inputs to ``fmt.col_pad``."""
    stages = []
    for layers in (model.stage1, model.stage2):
        stages.append(
            tuple(
                quantize_layer(la, _pad(la.n_in, fmt.col_pad), _pad(la.n_out, row_pad), fmt)
                for la in layers
            )
        )
    return QNetwork(stages[0], stages[1], model.n_inputs, model.stage2_takes_input, fmt)


# --------------------------------------------------------------------------- arithmetic
# Each function is the C function of the same name in kernels.Q15_C, on int64 arrays that
# hold int32 values.

I32_MIN, I32_MAX = -(2**31), 2**31 - 1
#: "No cap" of an exponent (a layer without biases), as a C int32 constant.
BIG_EXP = 1 << 20


def pow2f(e: int) -> np.float32:
    """2**e as float32 built from its exponent bits (e clamped to the normal range)."""
    e = min(max(int(e), -126), 127)
    return np.array([(e + 127) << 23], np.uint32).view(np.float32)[0]


def rshr(v: I64, d: int | I64) -> I64:
    """Rounding arithmetic right shift, half up, without overflow: ``((v >> (d-1)) + 1) >> 1``
    (``v`` for ``d <= 0``)."""
    d = np.asarray(d, np.int64)
    dm = np.maximum(d - 1, 0)
    shifted = ((v >> dm) + 1) >> 1
    return np.where(d > 0, shifted, v)


def sat32(v: I64) -> I64:
    """Clamp to the int32 range (``qadd``'s saturation)."""
    return np.clip(v, I32_MIN, I32_MAX)


def bias_at(bq: I64, s: int) -> I64:
    """Biases ``bq`` (at ``2**b_exp``) at ``2**(b_exp - s)``: rounded right shift for
    ``s >= 0`` (0 from 31 on, as ``|bq| < 2**30``), saturating left shift for ``s < 0``."""
    if s >= 31:
        return np.zeros_like(bq)
    if s >= 0:
        return rshr(bq, s)
    n = -s
    if n >= 31:
        return np.where(bq > 0, I32_MAX, np.where(bq < 0, I32_MIN, 0))
    hi, lo = I32_MAX >> n, I32_MIN >> n
    return np.where(bq > hi, I32_MAX, np.where(bq < lo, I32_MIN, bq * (1 << n)))


def block_exp(x: F32, fmt: Q15Format = Q15) -> int:
    """The exponent ``e`` that puts ``max |x|`` in [2**14, 2**15) after ``x * 2**e``: from
    the float32 exponent bits of the maximum (NaN ignored), clamped to [exp_min, exp_max]."""
    a = np.abs(np.asarray(x, np.float32))
    a = a[~np.isnan(a)]
    m = np.float32(a.max()) if a.size else np.float32(0.0)
    bits = int(np.array([m], np.float32).view(np.uint32)[0]) >> 23
    return min(max(127 + fmt.act_bits - 1 - bits, fmt.exp_min), fmt.exp_max)


def quantize_input(x: F32, e: int, fmt: Q15Format = Q15) -> I64:
    """``round(x * 2**e)`` half away from zero in float32, saturated to +-q_max; NaN -> 0."""
    v = np.asarray(x, np.float32) * pow2f(e)
    half = np.where(v < 0, np.float32(-0.5), np.float32(0.5)).astype(np.float32)
    with np.errstate(invalid="ignore"):
        r = np.trunc((v + half).astype(np.float32))
        q = np.where(np.isnan(v), 0.0, np.clip(np.nan_to_num(r), -fmt.q_max, fmt.q_max))
    return q.astype(np.int64)


def dense(layer: QLayer, xq: I64, e_x: int) -> tuple[I64, int]:
    """int32 outputs (all padded rows) and their exponent: ``sat(W x + bias)``, then ReLU."""
    acc = layer.weight.astype(np.int64) @ xq  # exact: |acc| < 2**31 by the row bound
    e = e_x + layer.w_exp
    y = sat32(acc + bias_at(layer.bias.astype(np.int64), layer.b_exp - e))
    if layer.relu:
        y = np.maximum(y, 0)
    return y, e


def requantize(
    y: I64, n_valid: int, n_pad: int, e: int, cap: int, fmt: Q15Format = Q15
) -> tuple[I64, int]:
    """The first ``n_valid`` int32 values as the next layer's q15 input (``n_pad`` long,
    zero tail) and its exponent: shift right by ``s`` until ``max |y| < 2**15`` and the
    exponent is at most ``cap``, rounding half up as ``sat(y + 2**(s-1)) >> s`` (``qadd``;
    the saturation only touches values the int16 saturation clamps anyway); from ``s`` = 32
    on every int32 rounds to 0."""
    m = int(np.abs(y[:n_valid]).max(initial=0))
    s = max(0, m.bit_length() - fmt.act_bits, e - cap)
    out = np.zeros(n_pad, np.int64)
    if s >= 32:
        return out, e - s
    rounded = sat32(y[:n_valid] + (1 << (s - 1))) >> s if s > 0 else y[:n_valid]
    out[:n_valid] = np.clip(rounded, -(fmt.q_max + 1), fmt.q_max)
    return out, e - s


def to_float(y: I64, e: int) -> F32:
    """``float(y) * 2**-e`` in float32 (int32 -> float32 rounds to nearest even)."""
    return (y.astype(np.int32).astype(np.float32) * pow2f(-e)).astype(np.float32)


def _stage(layers: tuple[QLayer, ...], x: F32, fmt: Q15Format) -> F32:
    """A stage on a float32 vector (padded to its first layer's input): float32 outputs."""
    e = max(min(block_exp(x, fmt), layers[0].e_cap), fmt.exp_min)
    xq = quantize_input(x, e, fmt)
    for i, la in enumerate(layers):
        y, e_y = dense(la, xq, e)
        if i == len(layers) - 1:
            return to_float(y[: la.n_out], e_y)
        nxt = layers[i + 1]
        xq, e = requantize(y, la.n_out, nxt.n_in_pad, e_y, nxt.e_cap, fmt)
    raise ParameterError("empty stage")


def forward_targets(net: QNetwork, xn: F32) -> F32:
    """The network's normalised targets (stage 1's then stage 2's outputs) of one normalised
    window ``xn`` (``n_inputs``), exactly as the generated C computes them."""
    xn = np.asarray(xn, np.float32)
    x1 = np.zeros(net.stage1[0].n_in_pad, np.float32)
    x1[: net.n_inputs] = xn
    mid = _stage(net.stage1, x1, net.fmt)
    x2 = np.zeros(net.stage2[0].n_in_pad, np.float32)
    head = xn if net.stage2_takes_input else np.zeros(0, np.float32)
    x2[: len(head) + len(mid)] = np.concatenate([head, mid])
    fin = _stage(net.stage2, x2, net.fmt)
    return np.concatenate([mid, fin]).astype(np.float32)


def normalize(model: RuntimeModel, x: NDArray[np.floating]) -> F32:
    """``(x - mean) / scale`` in float32, as ``ag_run`` (one subtraction, one division)."""
    x32 = np.asarray(x, np.float32)
    return ((x32 - model.input_mean).astype(np.float32) / model.input_scale).astype(np.float32)

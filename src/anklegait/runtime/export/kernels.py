"""The fixed C text of the export: dense-layer kernels and the libm-free phase decoding.

Two kernels compute ``y = W x + b`` (then ReLU) on row-major weights whose rows are padded
to a multiple of :data:`COL_PAD` inputs and whose row count is padded to a multiple of
:data:`ROW_PAD` (zeros, so the padding changes no result):

- **Cortex-M4F** (``__ARM_ARCH_7EM__`` with the FPU): inline assembly, two output rows per
  pass, eight inputs per iteration: three ``vldmia`` (8 inputs, 8 + 8 weights) and sixteen
  ``vfma.f32`` into four accumulators, then ``subs``/``bne``: 21 instructions per 16 MACs.
- **Anything else** (the host): portable C99 over the *transposed* weights (emitted beside
  the row-major ones, only one set is compiled in): ``y += x[k] * W^T[k, :]`` along
  contiguous outputs with ``restrict`` pointers, which GCC vectorises at ``-O2`` without
  re-associating any sum.

``ag_phase_pct`` is atan2 without libm: octant reduction to ``t`` in [0, 1], a second
reduction ``(t - 1) / (t + 1)`` above tan(pi/8), then the odd Taylor series of atan to
``t**15`` (truncation error < 2e-8 rad on |t| <= 0.4143), so the float32 result is within
a few float32 ulps (< 1e-6 rad) of the exact angle.
"""

from __future__ import annotations


def c_float(v: float) -> str:
    """``v`` as a C float literal; 9 significant digits round-trip a float32 exactly."""
    text = f"{float(v):.9g}"
    return text + ("f" if any(c in text for c in ".e") else ".0f")


#: Inputs per row are padded to a multiple of this (the M4F kernel takes 8 per iteration).
COL_PAD = 8
#: Rows are padded to a multiple of this (the host kernel does 4 rows per pass).
ROW_PAD = 4

#: Outputs per register block of the portable kernel.
HOST_BLOCK = 32


def _host_block(n: int = HOST_BLOCK) -> tuple[str, str, str]:
    decl = "\n".join(f"    float a{i} = b[{i}];" for i in range(n))
    fma = "\n".join(f"        a{i} += w[{i}] * xk;" for i in range(n))
    store = "\n".join(f"    y[{i}] = (relu && !(a{i} > 0.0f)) ? 0.0f : a{i};" for i in range(n))
    return decl, fma, store


#: Selects the kernel (and with it the weight layout) at compile time.
SELECT_C = """#if defined(__ARM_ARCH_7EM__) && defined(__ARM_FP) && !defined(AG_PORTABLE_KERNEL)
#define AG_ARM_KERNEL 1 /* Cortex-M4F: row-major weights, vldmia/vfma kernel */
#else
#define AG_ARM_KERNEL 0 /* elsewhere: transposed weights, portable vectorisable kernel */
#endif
"""

_DENSE_TEMPLATE = r"""
#if AG_ARM_KERNEL
/* Cortex-M4F: 2 rows x 8 inputs per iteration, vldmia + vfma (see kernels.py). */
static void ag_dense(const float *w, const float *b, const float *x, float *y,
                     int32_t n_out, int32_t n_in, int32_t relu)
{
    int32_t o;
    for (o = 0; o < n_out; o += 2) {
        const float *xp = x;
        const float *wa = w + (size_t)o * (size_t)n_in;
        const float *wb = wa + n_in;
        int32_t n = n_in / 8;
        float ra, rb;
        __asm__ volatile(
            "vmov s0, %[z]\n\t"
            "vmov s1, %[z]\n\t"
            "vmov s2, %[z]\n\t"
            "vmov s3, %[z]\n\t"
            "1:\n\t"
            "vldmia %[xp]!, {s4-s11}\n\t"
            "vldmia %[wa]!, {s12-s19}\n\t"
            "vldmia %[wb]!, {s20-s27}\n\t"
            "vfma.f32 s0, s4, s12\n\t"
            "vfma.f32 s2, s4, s20\n\t"
            "vfma.f32 s1, s5, s13\n\t"
            "vfma.f32 s3, s5, s21\n\t"
            "vfma.f32 s0, s6, s14\n\t"
            "vfma.f32 s2, s6, s22\n\t"
            "vfma.f32 s1, s7, s15\n\t"
            "vfma.f32 s3, s7, s23\n\t"
            "vfma.f32 s0, s8, s16\n\t"
            "vfma.f32 s2, s8, s24\n\t"
            "vfma.f32 s1, s9, s17\n\t"
            "vfma.f32 s3, s9, s25\n\t"
            "vfma.f32 s0, s10, s18\n\t"
            "vfma.f32 s2, s10, s26\n\t"
            "vfma.f32 s1, s11, s19\n\t"
            "vfma.f32 s3, s11, s27\n\t"
            "subs %[n], %[n], #1\n\t"
            "bne 1b\n\t"
            "vadd.f32 %[ra], s0, s1\n\t"
            "vadd.f32 %[rb], s2, s3\n\t"
            : [xp] "+r"(xp), [wa] "+r"(wa), [wb] "+r"(wb), [n] "+r"(n),
              [ra] "=&t"(ra), [rb] "=&t"(rb)
            : [z] "r"(0)
            : "s0", "s1", "s2", "s3", "s4", "s5", "s6", "s7", "s8", "s9", "s10", "s11",
              "s12", "s13", "s14", "s15", "s16", "s17", "s18", "s19", "s20", "s21",
              "s22", "s23", "s24", "s25", "s26", "s27", "cc", "memory");
        ra += b[o];
        rb += b[o + 1];
        y[o] = (relu && !(ra > 0.0f)) ? 0.0f : ra;
        y[o + 1] = (relu && !(rb > 0.0f)) ? 0.0f : rb;
    }
}
#else
/* Portable: y = b + sum_k x[k] * W^T[k, :] over the transposed weights, in blocks of
 * AG_BLOCK contiguous outputs held in AG_BLOCK named accumulators (registers) across k;
 * GCC's SLP vectoriser packs them into SIMD registers without re-associating any sum. */
static void ag_block(const float *restrict wt, const float *restrict b,
                     const float *restrict x, float *restrict y,
                     int32_t n_out, int32_t n_in, int32_t relu)
{
    int32_t k;
@DECL@
    for (k = 0; k < n_in; ++k) {
        const float xk = x[k];
        const float *restrict w = wt + (size_t)k * (size_t)n_out;
@FMA@
    }
@STORE@
}

static void ag_dense(const float *restrict wt, const float *restrict b,
                     const float *restrict x, float *restrict y,
                     int32_t n_out, int32_t n_in, int32_t relu)
{
    int32_t j = 0, k, l;
    for (; j + AG_BLOCK <= n_out; j += AG_BLOCK) {
        ag_block(wt + j, b + j, x, y + j, n_out, n_in, relu);
    }
    for (; j < n_out; j += 4) {
        float acc[4];
        for (l = 0; l < 4; ++l) { acc[l] = b[j + l]; }
        for (k = 0; k < n_in; ++k) {
            const float xk = x[k];
            const float *restrict w = wt + (size_t)k * (size_t)n_out + j;
            for (l = 0; l < 4; ++l) { acc[l] += w[l] * xk; }
        }
        for (l = 0; l < 4; ++l) { y[j + l] = (relu && !(acc[l] > 0.0f)) ? 0.0f : acc[l]; }
    }
}
#endif
"""

PHASE_C = r"""
/* The angle of (c, s) as a gait phase in [0, 100) %, without libm (see kernels.py). */
static float ag_phase_pct(float s, float c)
{
    const float as = s < 0.0f ? -s : s;
    const float ac = c < 0.0f ? -c : c;
    const int32_t swap = as > ac;
    float t, t2, p, r;
    if (!(as > 0.0f) && !(ac > 0.0f)) {
        return 0.0f;
    }
    t = swap ? ac / as : as / ac;
    r = 0.0f;
    if (t > 0.41421356f) {
        t = (t - 1.0f) / (t + 1.0f);
        r = 0.78539816f;
    }
    t2 = t * t;
    p = -1.0f / 15.0f;
    p = p * t2 + 1.0f / 13.0f;
    p = p * t2 - 1.0f / 11.0f;
    p = p * t2 + 1.0f / 9.0f;
    p = p * t2 - 1.0f / 7.0f;
    p = p * t2 + 1.0f / 5.0f;
    p = p * t2 - 1.0f / 3.0f;
    p = p * t2 + 1.0f;
    r += t * p;
    if (swap) {
        r = 1.57079633f - r;
    }
    if (c < 0.0f) {
        r = 3.14159265f - r;
    }
    if (s < 0.0f) {
        r = -r;
    }
    r *= 15.9154943f; /* 100 / (2 pi) */
    if (r < 0.0f) {
        r += 100.0f;
    }
    return r >= 100.0f ? r - 100.0f : r;
}

/* p mod 100 in [0, 100), without libm (the paper network's phase output). */
static float ag_wrap100(float p)
{
    float q = p / 100.0f;
    int32_t k;
    float r;
    if (!(q > -1.0e7f && q < 1.0e7f)) {
        return 0.0f;
    }
    k = (int32_t)q;
    if ((float)k > q) {
        k -= 1;
    }
    r = p - (float)k * 100.0f;
    if (r < 0.0f) {
        r += 100.0f;
    }
    return r >= 100.0f ? r - 100.0f : r;
}
"""


_decl, _fma, _store = _host_block()
DENSE_C = f"#define AG_BLOCK {HOST_BLOCK}\n" + _DENSE_TEMPLATE.replace("@DECL@", _decl).replace(
    "@FMA@", _fma
).replace("@STORE@", _store)

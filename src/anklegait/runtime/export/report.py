"""``export_c``: generate, compile, check and measure; write ``DIR/report.json``.

The check streams recorded samples (one trial) through the Python runtime
(``runtime.stream.StreamingEstimator``), the host build (ctypes) and the Cortex-M4F build
(Unicorn) and reports the largest differences; the M4F run also gives the executed
instructions and modelled cycles per step. With q15 weights the C network is also checked
bit for bit against :func:`.quant.forward_targets` (host) and the host against the M4F; its
difference from the float32 Python runtime is the quantisation's. The board budget
(:data:`BUDGET`) is issue 24's (part 1): a step of at most 1.0 ms at 180 MHz (10 % of the
10 ms period), at most 256 KB of flash for the weights, at most 32 KB of RAM (static data,
weights placed in RAM and the stack bound), leaving the rest of the STM32F427 to the
firmware.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from anklegait._json import write_json
from anklegait.runtime.export.cgen import (
    OUTPUTS,
    CodegenError,
    CSource,
    StepOptions,
    WeightOptions,
    generate_c,
)
from anklegait.runtime.export.host import HostModel, build_host, write_sources
from anklegait.runtime.export.quant import forward_targets, normalize, quantize_model
from anklegait.runtime.health import HEALTH_CODES
from anklegait.runtime.spec import RuntimeModel
from anklegait.runtime.stream import StreamingEstimator

F64 = NDArray[np.float64]
N_VALUES = 4  # phase, speed, angle, velocity: the outputs the check compares


@dataclass(frozen=True)
class Budget:
    """What the board leaves the estimator (STM32F427, 180 MHz, 100 Hz loop); the limits of
    issue 24 (part 1): one step <= 1.0 ms at 180 MHz with the post-filter and the event
    timer inside, the weights (and a normative stage 2's table) <= 256 KB of flash, RAM
    <= 32 KB (``ram_bytes``: ``.bss``, initialised ``.data``/``.ccmdata`` such as weights
    placed in RAM, and the stack bound)."""

    weight_bytes: int = 256 * 1024
    ram_bytes: int = 32 * 1024
    step_ms: float = 1.0

    def fits(self, report: dict[str, Any]) -> dict[str, bool]:
        """Per-item verdicts for a report (missing M4F numbers do not fit)."""
        step = report.get("m4f_step_ms")
        flash = report["weight_bytes"] + report.get("normative_table_bytes", 0)
        return {
            "weight_bytes": flash <= self.weight_bytes,
            "ram_bytes": report["ram_bytes"] <= self.ram_bytes,
            "step_ms": step is not None and step <= self.step_ms,
        }


BUDGET = Budget()
BOARD = (
    "STM32F427 (RoboMaster A board, per the board's public data): Cortex-M4F 180 MHz, "
    "2 MB flash at 0x08000000, 256 KB RAM at 0x20000000"
)


def python_reference(
    model: RuntimeModel, time_s: F64, imu: F64, options: StepOptions
) -> tuple[F64, NDArray[np.int32]]:
    """The Python runtime's ``(n, 5)`` outputs (values + phase rate) and health codes."""
    est = StreamingEstimator(
        model,
        rate_hz=options.rate_hz,
        stale_after_s=options.stale_after_s,
        limits=options.limits,
        sensor=options.sensor,
        speed_tau_s=options.speed_tau_s,
        pinned_ticks=options.pinned_ticks,
        stage2=options.stage2,
    )
    codes = HEALTH_CODES
    out = np.empty((len(time_s), len(OUTPUTS)))
    health = np.empty(len(time_s), np.int32)
    for i in range(len(time_s)):
        e = est.step(float(time_s[i]), imu[i])
        out[i, :N_VALUES] = e.values
        out[i, N_VALUES] = e.phase_rate_pct_s
        health[i] = codes[e.health.value]
    return out, health


def _abs_diff(a: NDArray[np.floating], b: NDArray[np.floating]) -> NDArray[np.float64]:
    """|a - b| per sample and output (phase on the circle; 0 where both are NaN, infinite
    where one is)."""
    d = np.asarray(a, float) - np.asarray(b, float)
    d[:, 0] = np.mod(d[:, 0] + 50.0, 100.0) - 50.0
    both_nan = np.isnan(a) & np.isnan(b)
    d = np.where(both_nan, 0.0, d)
    return np.where(np.isnan(d), np.inf, np.abs(d))


def max_abs_error(a: NDArray[np.floating], b: NDArray[np.floating]) -> dict[str, float]:
    """Per output, the largest |a - b| (phase on the circle; NaN where both are NaN = 0)."""
    d = _abs_diff(a, b)
    return {name: float(d[:, k].max(initial=0.0)) for k, name in enumerate(OUTPUTS)}


def max_scaled_error(a: NDArray[np.floating], b: NDArray[np.floating]) -> float:
    """The largest ``|a - b| / max(1, |b|)`` over the four values (phase on the circle):
    absolute below 1, relative above, so that float32 rounding of a 500 deg/s velocity
    (ulp 3e-5) counts as what it is. ``b`` is the reference."""
    d = _abs_diff(a, b)[:, :N_VALUES]
    scale = np.maximum(1.0, np.abs(np.nan_to_num(np.asarray(b, float)[:, :N_VALUES])))
    scale[:, 0] = 1.0  # the phase: absolute (%)
    return float((d / scale).max(initial=0.0))


def _samples_ready(time_s: F64, imu: F64) -> tuple[F64, F64]:
    """The check's inputs as the C sees them: float32 IMU values, microsecond times."""
    t = np.rint(np.asarray(time_s, float) * 1e6) * 1e-6
    return t, np.asarray(imu, np.float32).astype(float)


def export_c(
    model: RuntimeModel,
    out_dir: str | Path,
    time_s: F64,
    imu: F64,
    *,
    options: StepOptions | None = None,
    m4f_samples: int = 300,
    m4f: bool = True,
    check_source: str = "",
    weights: WeightOptions | None = None,
) -> dict[str, Any]:
    """Write the C for ``model`` into ``out_dir``, check it on the samples, measure it on the
    emulated Cortex-M4F (first ``m4f_samples`` samples) and write ``report.json``.
    ``weights``: format and memory of the weights (default q15, ``auto``: flash with as
    many row blocks in SRAM as the RAM budget leaves room for, :func:`auto_placement`)."""
    options = options or StepOptions()
    weights = weights or WeightOptions("q15", "auto")
    out = Path(out_dir)
    t0 = time.perf_counter()
    if weights.placed_in == "auto" and weights.format == "q15" and not weights.sram_bytes:
        weights = auto_placement(model, options, weights, m4f)
    src = generate_c(model, options, weights)
    _check_placement(src)
    write_sources(src, out)
    t, x = _samples_ready(time_s, imu)
    ref, ref_health = python_reference(model, t, x, options)
    host = HostModel(build_host(out))
    host_out, host_health = host.run(t, x)
    host_err = max_abs_error(host_out, ref)
    report: dict[str, Any] = {
        "board": BOARD,
        "arch": model.arch,
        "n_inputs": model.n_inputs,
        "widths": [layer.n_out for layer in model.layers],
        "rate_hz": options.rate_hz,
        "speed_tau_s": options.speed_tau_s,
        "post_filter": model.post_filter is not None,
        "event_phase": model.event_phase is not None,
        "weight_format": src.weight_format,
        "weights_in": src.weights_in,
        "weight_bytes": src.weight_bytes,
        "ram_weight_bytes": src.ram_weight_bytes,
        "stage2": options.stage2,
        "normative_table_bytes": src.normative_table_bytes,
        "normative_table_format": src.normative_table_format,
        "normative_quant_step_deg": src.normative_quant_step_deg,
        "normative_quant_step_dps": src.normative_quant_step_dps,
        "normative_quant_bound": (
            "a read is off by at most half a step (plus float32 rounding)"
            if src.normative_table_format == "int16"
            else None
        ),
        "macs_per_step": src.macs_per_step,
        "padded_macs_per_step": src.padded_macs_per_step,
        "check_source": check_source,
        "check_samples": len(t),
        "host_max_abs_error": max(host_err[k] for k in OUTPUTS[:N_VALUES]),
        "host_max_abs_error_by_output": host_err,
        "host_max_scaled_error": max_scaled_error(host_out, ref),
        "host_health_equal": bool(np.array_equal(host_health, ref_health)),
    }
    windows = check_windows(model, x, options.rate_hz)
    host_y = host.forward_targets(windows, len(model.target_names))
    if src.weight_format == "q15":
        report["quant_reference_bit_exact"] = _quant_reference_equal(model, windows, host_y)
    if m4f:
        report.update(_m4f_part(out, src, t, x, ref, host_out, m4f_samples, windows, host_y))
    else:
        report.update({k: None for k in _M4F_KEYS})
        report["ram_bytes"] = None
    report["budget"] = {
        "weight_bytes": BUDGET.weight_bytes,
        "ram_bytes": BUDGET.ram_bytes,
        "step_ms": BUDGET.step_ms,
    }
    if report["ram_bytes"] is not None:
        verdict = BUDGET.fits(report)
        report["fits_budget"] = verdict
        report["fits_board"] = all(verdict.values())
    report["export_s"] = round(time.perf_counter() - t0, 2)
    write_json(out / "report.json", report)
    return report


@dataclass(frozen=True)
class AutoPlacement:
    """How ``--weights-in auto`` sizes the SRAM share of the weights: the RAM budget less
    what the flash-only build needs (``.bss`` + ``.data`` + the stack bound), less a
    reserve; without the Arm toolchain (no build to measure) ``no_build_ram`` stands in."""

    reserve_bytes: int = 256
    no_build_ram: int = 8 * 1024


AUTO = AutoPlacement()


def auto_placement(
    model: RuntimeModel, options: StepOptions, weights: WeightOptions, m4f: bool
) -> WeightOptions:
    """``weights`` with ``sram_bytes`` set: as many q15 row blocks in SRAM as the RAM budget
    leaves room for (they skip the 5 flash wait states per 16 bytes), measured on a
    flash-only build."""
    from anklegait.runtime.export.toolchain import arm_toolchain

    ram = AUTO.no_build_ram
    if m4f and arm_toolchain() is not None:
        import tempfile

        from anklegait.runtime.export.m4f import build_m4f

        with tempfile.TemporaryDirectory() as tmp:
            write_sources(generate_c(model, options, WeightOptions("q15", "flash")), tmp)
            b = build_m4f(tmp)
            ram = b.bss_bytes + b.data_bytes + b.ccm_bytes + b.stack_bound_bytes
    room = max(0, BUDGET.ram_bytes - ram - AUTO.reserve_bytes)
    return WeightOptions(weights.format, "auto", room)


def _check_placement(src: CSource) -> None:
    """Refuse weights that cannot fit the memory they were placed in (one clear message
    instead of the linker's region overflow)."""
    from anklegait.runtime.export.m4f import CCM_SIZE

    if src.weights_in == "ccm" and src.weight_bytes > CCM_SIZE:
        raise CodegenError(
            f"--weights-in ccm: the {src.weight_format} weights need "
            f"{src.weight_bytes / 1024:.1f} KiB, the CCM holds {CCM_SIZE // 1024} KiB"
        )


def check_windows(model: RuntimeModel, imu: F64, rate_hz: float, n: int = 64) -> F64:
    """Up to ``n`` raw network windows ``(n, n_inputs)`` (taps newest first, signals in the
    model's order) spread over the check samples ``imu`` (``IMU_COLUMNS`` order)."""
    from anklegait.data.schema import IMU_COLUMNS

    lags = [int(v) for v in model.lag_samples(rate_hz)]
    cols = [IMU_COLUMNS.index(s) for s in model.signals]
    start = max(lags)
    if len(imu) <= start:
        return np.zeros((0, model.n_inputs))
    ends = np.unique(np.linspace(start, len(imu) - 1, num=n).astype(int))
    return np.array([np.concatenate([imu[i - lag, cols] for lag in lags]) for i in ends])


def _quant_reference_equal(model: RuntimeModel, windows: F64, host_y: NDArray[np.float32]) -> bool:
    """Whether quant.forward_targets equals the host C's targets bit for bit on ``windows``."""
    net = quantize_model(model)
    ref = np.array([forward_targets(net, normalize(model, w)) for w in windows], np.float32)
    return bool(np.array_equal(ref.view(np.uint32), np.asarray(host_y, np.float32).view(np.uint32)))


_M4F_KEYS = (
    "m4f_instructions_per_step",
    "m4f_cycles_per_step",
    "m4f_step_ms",
    "cycles_per_mac",
    "m4f_max_abs_error",
    "m4f_max_scaled_error",
)


def _m4f_part(
    out: Path,
    src: CSource,
    t: F64,
    x: F64,
    ref: F64,
    host_out: NDArray[np.float32],
    n: int,
    windows: F64,
    host_y: NDArray[np.float32],
) -> dict[str, Any]:
    from anklegait.runtime.export.m4f import M4FEmulator, build_m4f

    macs = src.macs_per_step
    build = build_m4f(out)
    emu = M4FEmulator(build)
    m4f_y = emu.forward_targets(windows[:16], host_y.shape[1])
    targets_equal = bool(np.array_equal(m4f_y.view(np.uint32), host_y[:16].view(np.uint32)))
    n = min(n, len(t))
    t1 = time.perf_counter()
    m_out, _health, stats = emu.run(t[:n], x[:n])
    emu_s = time.perf_counter() - t1
    worst = max(stats, key=lambda s: s.cycles)
    instr = np.array([s.instructions for s in stats], float)
    cycles = np.array([s.cycles for s in stats], float)
    cost = emu.cost
    ram = build.bss_bytes + build.data_bytes + build.ccm_bytes + build.stack_bound_bytes
    err = max_abs_error(m_out, ref[:n])
    return {
        "m4f_instructions_per_step": int(instr.max()),
        "m4f_instructions_per_step_mean": float(instr.mean()),
        "m4f_instructions_per_mac": float(instr.max() / macs),
        "m4f_cycles_per_step": float(cycles.max()),
        "m4f_cycles_per_step_mean": float(cycles.mean()),
        "m4f_step_ms": float(cycles.max() / cost.clock_hz * 1e3),
        "cycles_per_mac": float(cycles.max() / macs),
        "m4f_targets_equal_host": targets_equal,
        "m4f_best_case_ms": float(macs / cost.clock_hz * 1e3),
        "m4f_max_abs_error": max(err[k] for k in OUTPUTS[:N_VALUES]),
        "m4f_max_abs_error_by_output": err,
        "m4f_max_scaled_error": max_scaled_error(m_out, ref[:n]),
        "m4f_vs_host_max_abs_error": max(
            max_abs_error(m_out, host_out[:n])[k] for k in OUTPUTS[:N_VALUES]
        ),
        "m4f_samples": n,
        "m4f_worst_step_by_class": worst.by_class,
        "m4f_flash_data_line_misses": worst.flash_data_misses,
        "m4f_fetch_line_misses": worst.fetch_misses,
        "m4f_taken_branches": worst.taken_branches,
        "m4f_emulation_s": round(emu_s, 2),
        "flash_bytes": build.text_bytes + build.rodata_bytes + build.data_bytes + build.ccm_bytes,
        "ram_bytes": ram,
        "ram_breakdown": {
            "state_bytes": build.state_bytes,
            "static_bytes": build.bss_bytes,
            "data_bytes": build.data_bytes,
            "ccm_bytes": build.ccm_bytes,
            "stack_bound_bytes": build.stack_bound_bytes,
            "stack_measured_bytes": emu.max_stack_bytes,
        },
        "stack_by_function": build.stack_by_function,
        "cycle_model": cost.to_dict(),
    }

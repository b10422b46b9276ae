"""The generated C with ``--stage2 normative``: the table's read on the host and the
emulated Cortex-M4F against the Python runtime, and what it costs on the board."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from anklegait.data.dataset import Dataset
from anklegait.runtime.export.cgen import OUTPUTS, StepOptions, WeightOptions, generate_c
from anklegait.runtime.export.host import HostModel, build_host, write_sources
from anklegait.runtime.export.report import python_reference
from anklegait.runtime.normative import NormativeTable, NormativeTableError
from anklegait.runtime.spec import RuntimeModel
from tests._float import C_ULPS, STREAM_ULPS, assert_ulps, by_name
from tests.runtime.export.export_models import inject_faults, jittered_times, random_model, sine_imu

NORMATIVE = StepOptions(stage2="normative")
#: |C - Python| / max(1, |value|) of the table's read at the same phase and speed: float32
#: arithmetic on float32 table values (measured 1e-7; the C's phase in float32 moves the
#: read point by ~1e-5 % at most, times the curves' steepest slope).
READ_SCALED = 1e-5


@pytest.fixture(scope="module")
def table(toy: Dataset) -> NormativeTable:
    return NormativeTable.from_dataset(toy)


def _host(model: RuntimeModel, options: StepOptions, tmp: Path) -> HostModel:
    src = generate_c(model, options)
    write_sources(src, tmp)
    return HostModel(build_host(tmp))


def _scaled(a: np.ndarray, b: np.ndarray) -> float:
    return float((np.abs(a - b) / np.maximum(1.0, np.abs(b))).max())


def _one_level(t: NormativeTable) -> NormativeTable:
    return NormativeTable(
        t.phase_centres_pct, t.speed_levels_mps[:1], t.angle_deg[:1], t.velocity_dps[:1]
    )


@pytest.mark.float_compare
@pytest.mark.parametrize("levels", ["all", "one"])
def test_host_c_reads_the_table_as_python(
    table: NormativeTable, levels: str, tmp_path: Path
) -> None:
    """With faults: the C's health, phase, speed and rate are bit-equal to the network
    build's; its ankle is the Python table's read at the C's phase and speed; and the
    whole step agrees with the Python normative stream."""
    tab = table if levels == "all" else _one_level(table)
    model = random_model(24, seed=3).with_normative(tab)
    t, imu = inject_faults(jittered_times(400, seed=2), sine_imu(400, seed=2))
    net_out, net_health = _host(model, StepOptions(), tmp_path / "net").run(t, imu)
    out, health = _host(model, NORMATIVE, tmp_path / "norm").run(t, imu)
    np.testing.assert_array_equal(health, net_health)
    np.testing.assert_array_equal(out[:, [0, 1, 4]], net_out[:, [0, 1, 4]])
    started = np.cumsum(health != 2) > 0
    angle, velocity = tab.read(out[:, 0].astype(float), out[:, 1].astype(float))
    assert _scaled(out[started, 2], angle[started]) <= READ_SCALED
    assert _scaled(out[started, 3], velocity[started]) <= READ_SCALED
    assert (out[~started, 2:4] == 0).all()  # 0 before the first accepted estimate
    t_us = np.rint(t * 1e6) * 1e-6
    ref, ref_health = python_reference(model, t_us, imu.astype(np.float32).astype(float), NORMATIVE)
    np.testing.assert_array_equal(health, ref_health)
    c, py = by_name(out, OUTPUTS), by_name(ref, OUTPUTS)
    assert_ulps({k: c[k] for k in OUTPUTS[:2]}, {k: py[k] for k in OUTPUTS[:2]}, STREAM_ULPS)
    a_py, v_py = tab.read(ref[:, 0], ref[:, 1])  # the Python stream's own read
    np.testing.assert_allclose(ref[started, 2], a_py[started], atol=1e-9)
    np.testing.assert_allclose(ref[started, 3], v_py[started], atol=1e-9)


def test_the_c_export_needs_the_table(tmp_path: Path) -> None:
    with pytest.raises(NormativeTableError, match=r"normative\.json"):
        generate_c(random_model(8), NORMATIVE)
    with pytest.raises(NormativeTableError, match="stage2 must be one of"):
        StepOptions(stage2="oracle")


def test_m4f_runs_the_table_as_the_host_and_its_cost(
    arm_gcc: Path, table: NormativeTable, tmp_path: Path
) -> None:
    """The emulated M4F gives the host's outputs (C_ULPS) and health; the table costs its
    bytes of flash (const, not RAM) and a few hundred cycles per step."""
    from anklegait.runtime.export.m4f import M4FEmulator, build_m4f

    model = random_model(32, seed=1).with_normative(table)
    t, imu = jittered_times(40), sine_imu(40)
    runs: dict[str, Any] = {}
    for stage2 in ("network", "normative"):
        d = tmp_path / stage2
        src = generate_c(model, StepOptions(stage2=stage2), WeightOptions("q15", "flash"))
        write_sources(src, d)
        emu = M4FEmulator(build_m4f(d))
        out, health, stats = emu.run(t, imu)
        runs[stage2] = (src, emu.build, out, health, max(s.cycles for s in stats))
    src, build, out, health, cycles = runs["normative"]
    h_out, h_health = HostModel(build_host(tmp_path / "normative")).run(t, imu)
    assert_ulps(by_name(out, OUTPUTS), by_name(h_out, OUTPUTS), C_ULPS)
    np.testing.assert_array_equal(health, h_health)
    # q15 weights: the table's cells are int16 (and two float32 steps)
    assert src.normative_table_format == "int16"
    assert src.normative_table_bytes == 2 * table.n_values + 4 * table.n_levels + 8
    net_src, net_build, _o, _h, net_cycles = runs["network"]
    assert net_src.normative_table_bytes == 0 and net_src.normative_table_format is None
    grown = build.rodata_bytes - net_build.rodata_bytes
    assert 2 * table.n_values <= grown <= src.normative_table_bytes + 64  # in flash
    assert build.bss_bytes + build.data_bytes == net_build.bss_bytes + net_build.data_bytes
    print(f"normative stage 2: {cycles - net_cycles:.0f} more cycles per step (worst)")
    assert 0 < cycles - net_cycles < 600, (cycles, net_cycles)


@pytest.mark.float_compare
def test_the_int16_table_reads_within_half_a_step(table: NormativeTable, tmp_path: Path) -> None:
    """q15 weights: the table is int16 codes and a step per quantity; the C's ankle is the
    exact (float) Python table's read at the C's phase and speed to half a step plus the
    float32 read's rounding, and the bytes are half the float32 table's."""
    from anklegait.runtime.export.cstream import normative_steps

    model = random_model(24, seed=3).with_normative(table)
    src = generate_c(model, NORMATIVE, WeightOptions("q15", "flash"))
    f32 = generate_c(model, NORMATIVE)
    assert (src.normative_table_format, f32.normative_table_format) == ("int16", "f32")
    assert src.normative_table_bytes < 0.55 * f32.normative_table_bytes
    step_deg, step_dps = normative_steps(table)
    assert (src.normative_quant_step_deg, src.normative_quant_step_dps) == (step_deg, step_dps)
    assert np.abs(table.angle_deg).max() / step_deg <= 30000.5
    write_sources(src, tmp_path)
    t, imu = inject_faults(jittered_times(400, seed=2), sine_imu(400, seed=2))
    out, health = HostModel(build_host(tmp_path)).run(t, imu)
    started = np.cumsum(health != 2) > 0
    angle, velocity = table.read(out[:, 0].astype(float), out[:, 1].astype(float))
    for got, want, step in ((out[:, 2], angle, step_deg), (out[:, 3], velocity, step_dps)):
        err = np.abs(got[started] - want[started])
        bound = 0.5 * step + READ_SCALED * np.maximum(1.0, np.abs(want[started]))
        assert np.all(err <= bound), float((err - bound).max())
        assert err.max() > 1e-6  # the codes are used, not the float table

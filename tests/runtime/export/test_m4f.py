"""The generated C cross-compiled for the Cortex-M4F and executed in Unicorn."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from anklegait.runtime.export.cgen import OUTPUTS, StepOptions, generate_c
from anklegait.runtime.export.host import HostModel, build_host, write_sources
from anklegait.runtime.export.report import BUDGET, python_reference
from anklegait.runtime.filter import PostFilterFit
from anklegait.runtime.spec import RuntimeModel
from tests._float import C_ULPS, STREAM_ULPS, assert_ulps, by_name
from tests.runtime.export.export_models import jittered_times, random_model, sine_imu


def _build(model: RuntimeModel, tmp: Path, host: bool = True) -> Any:
    from anklegait.runtime.export.m4f import M4FEmulator, build_m4f

    src = generate_c(model)
    write_sources(src, tmp)
    return src, M4FEmulator(build_m4f(tmp)), HostModel(build_host(tmp)) if host else None


@pytest.mark.float_compare
def test_m4f_matches_host_and_python_on_recorded_samples(
    arm_gcc: Path,
    ours_est: Any,
    toy: Any,
    recorded: tuple[np.ndarray, np.ndarray],
    tmp_path: Path,
) -> None:
    fit = PostFilterFit().fit(toy.frame, ours_est.predict(toy))
    model = RuntimeModel.from_estimator(ours_est).with_post_filter(fit.params_.to_dict())
    _src, emu, host = _build(model, tmp_path)
    n = 120
    t, imu = jittered_times(n), recorded[1][:n]
    m_out, m_health, stats = emu.run(t, imu)
    h_out, h_health = host.run(t, imu)
    t_us = np.rint(t * 1e6) * 1e-6
    ref, ref_health = python_reference(
        model, t_us, imu.astype(np.float32).astype(float), StepOptions()
    )
    assert_ulps(by_name(m_out, OUTPUTS), by_name(h_out, OUTPUTS), C_ULPS)  # same C, two FPUs
    assert_ulps(by_name(m_out, OUTPUTS), by_name(ref, OUTPUTS), STREAM_ULPS)
    np.testing.assert_array_equal(m_health, h_health)
    np.testing.assert_array_equal(m_health, ref_health)
    assert all(s.instructions > 0 and s.cycles > s.instructions for s in stats)


def test_stack_and_ram_are_measured(arm_gcc: Path, tmp_path: Path) -> None:
    _src, emu, _host = _build(random_model(32), tmp_path)
    emu.run(jittered_times(5), sine_imu(5), traced_steps=1)
    b = emu.build
    assert 0 < emu.max_stack_bytes <= b.stack_bound_bytes  # the static bound holds
    assert b.state_bytes >= 4 * 41 * 2  # the ring buffer (41 samples x 2 signals)
    assert b.rodata_bytes >= generate_c(random_model(32)).weight_bytes


@pytest.mark.parametrize(("width", "fits"), [(128, True), (192, False)])
def test_board_budget_and_instructions_per_mac(
    width: int, fits: bool, arm_gcc: Path, tmp_path: Path
) -> None:
    """Width 128 fits the STM32F427 budget; width 192 (the accuracy default) is too slow.
    Both run the unrolled vldmia/vfma kernel at <= 2 executed instructions per MAC."""
    src, emu, _host = _build(random_model(width), tmp_path, host=False)
    _out, _h, stats = emu.run(jittered_times(2), sine_imu(2), traced_steps=1)
    step_ms = max(s.cycles for s in stats) / emu.cost.clock_hz * 1e3
    ram = emu.build.bss_bytes + emu.build.stack_bound_bytes
    assert src.weight_bytes <= BUDGET.weight_bytes and ram <= BUDGET.ram_bytes
    assert (step_ms < BUDGET.step_ms) is fits, step_ms
    assert stats[-1].instructions / src.macs_per_step <= 2.0
    assert stats[-1].by_class["fp_mac"] >= src.macs_per_step  # one vfma per MAC (+ padding)


@pytest.mark.float_compare
def test_m4f_runs_the_event_timed_phase_as_the_host(arm_gcc: Path, tmp_path: Path) -> None:
    """The event timer and the blend on the Cortex-M4F equal the host build; the timer's
    two 250-float rings are in the state."""
    from anklegait.models.baselines.time_based import TimeBasedEstimator
    from anklegait.streaming.event_phase import event_phase_params
    from tests.models.baselines.gaitdata import SPEEDS, gait_cohort
    from tests.runtime.export.test_cevents import _gait

    timer = TimeBasedEstimator().fit(gait_cohort(["a", "b"], SPEEDS, seed=1))
    model = random_model(32, post_filter=False).with_event_phase(event_phase_params(timer))
    _src, emu, host = _build(model, tmp_path)
    t, imu = _gait(n=260)
    m_out, m_health, _stats = emu.run(t, imu)
    h_out, h_health = host.run(t, imu)
    # the phase is the timer's business; the rest differ by kernel rounding of random weights
    assert_ulps(by_name(m_out, OUTPUTS[:1]), by_name(h_out, OUTPUTS[:1]), C_ULPS)
    np.testing.assert_array_equal(m_health, h_health)
    plain = host_run_without_events(model, t, imu, tmp_path / "plain")
    assert np.abs(m_out[-60:, 0] - plain[-60:, 0]).max() > 0.01  # a stride has been timed
    assert emu.build.state_bytes >= 2 * 250 * 4


def host_run_without_events(
    model: RuntimeModel, t: np.ndarray, imu: np.ndarray, tmp: Path
) -> np.ndarray:
    write_sources(generate_c(model.with_event_phase(None)), tmp)
    out, _h = HostModel(build_host(tmp)).run(t, imu)
    return np.asarray(out)

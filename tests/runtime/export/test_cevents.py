"""The event-timed phase in the generated C against the Python stream, sample by sample."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from anklegait.data.schema import IMU_COLUMNS
from anklegait.models.baselines.time_based import TimeBasedEstimator
from anklegait.runtime.export.cgen import OUTPUTS, StepOptions, generate_c
from anklegait.runtime.export.host import HostModel, build_host, write_sources
from anklegait.runtime.export.report import python_reference
from anklegait.runtime.spec import RuntimeModel, RuntimeModelError
from anklegait.streaming.event_phase import PhaseFusionConfig, event_phase_params
from tests._float import STREAM_ULPS, assert_ulps, by_name
from tests.models.baselines.gaitdata import SPEEDS, gait_cohort
from tests.runtime.export.export_models import inject_faults, jittered_times, random_model


@pytest.fixture(scope="module")
def timer() -> TimeBasedEstimator:
    return TimeBasedEstimator().fit(gait_cohort(["a", "b"], SPEEDS, seed=1))


def _gait(seed: int = 2, n: int = 1500) -> tuple[np.ndarray, np.ndarray]:
    """One synthetic walking trial's IMU (deg, deg/s) on a jittered 100 Hz clock."""
    frame = gait_cohort(["x"], SPEEDS[3:4], seed=seed).frame
    imu = frame[list(IMU_COLUMNS)].to_numpy(float)[:n]
    return jittered_times(len(imu), seed=seed), imu


def _run(model: RuntimeModel, t: np.ndarray, imu: np.ndarray, tmp: Path) -> dict[str, Any]:
    write_sources(generate_c(model), tmp)
    out, health = HostModel(build_host(tmp)).run(t, imu)
    t_us = np.rint(t * 1e6) * 1e-6  # what the C sees
    ref, ref_health = python_reference(
        model, t_us, imu.astype(np.float32).astype(float), StepOptions()
    )
    return {"out": out, "ref": ref, "health": health, "ref_health": ref_health}


@pytest.mark.float_compare
@pytest.mark.parametrize(("kind", "faults"), [("max", False), ("max", True), ("min", True)])
def test_c_event_phase_matches_python(
    timer: TimeBasedEstimator, kind: str, faults: bool, tmp_path: Path
) -> None:
    """Events, stride times and the blend as Python's: clean, and with NaN, infinity, an
    out-of-range rate, a spike, a gap and a repeated time stamp; both event kinds."""
    params = event_phase_params(timer, PhaseFusionConfig(weight=0.7))
    params["event_kind"] = kind
    model = random_model(24, post_filter=False).with_event_phase(params)
    t, imu = _gait()
    if faults:
        t, imu = inject_faults(t, imu)
    res = _run(model, t, imu, tmp_path)
    assert_ulps(by_name(res["out"], OUTPUTS[:1]), by_name(res["ref"], OUTPUTS[:1]), STREAM_ULPS)
    np.testing.assert_array_equal(res["health"], res["ref_health"])
    plain = _run(model.with_event_phase(None), t, imu, tmp_path / "plain")
    moved = np.abs(np.mod(res["out"][:, 0] - plain["out"][:, 0] + 50.0, 100.0) - 50.0)
    assert np.mean(moved > 0.01) > 0.5  # the timer is in use on most samples


@pytest.mark.float_compare
def test_c_event_phase_with_the_post_filter(timer: TimeBasedEstimator, tmp_path: Path) -> None:
    from anklegait.runtime.filter import FilterParams

    params = FilterParams(
        lipschitz=(400.0, 5.0, 800.0, 8000.0),
        jump_sd=(2.0, 0.1, 2.0, 50.0),
        noise_sd=(1.0, 0.1, 1.0, 20.0),
        process_sd=(100.0, 1.0, 100.0, 1000.0),
    )
    model = (
        random_model(24, post_filter=False)
        .with_post_filter(params.to_dict())
        .with_event_phase(event_phase_params(timer))
    )
    t, imu = inject_faults(*_gait(seed=3))
    res = _run(model, t, imu, tmp_path)
    assert_ulps(by_name(res["out"], OUTPUTS[:1]), by_name(res["ref"], OUTPUTS[:1]), STREAM_ULPS)
    np.testing.assert_array_equal(res["health"], res["ref_health"])


def test_c_refuses_too_many_strides(timer: TimeBasedEstimator) -> None:
    params = {**event_phase_params(timer), "n_strides": 65}
    with pytest.raises(RuntimeModelError, match="n_strides 65"):
        generate_c(random_model(16).with_event_phase(params))


def test_state_holds_the_timer_rings(timer: TimeBasedEstimator) -> None:
    src = generate_c(random_model(16).with_event_phase(event_phase_params(timer)))
    assert "#define AG_EV_WINDOW 250" in src.header  # 2.5 s at 100 Hz
    assert "#define AG_HAS_EVENTS 1" in src.source
    assert "AG_EV_WINDOW" not in generate_c(random_model(16)).header

"""The field test: regression at a fixed seed, determinism, physical sanity.

Regenerate the pinned numbers after an intended change with
``PYTHONPATH=src python -m tests.control.test_fieldtest`` (and say why in the commit).
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from anklegait.control.fieldtest import (
    FieldTestConfig,
    FieldTestError,
    run_field_test,
    winding_temp_after,
)
from anklegait.sim.ankle_load import AnkleLoad, load_ankle_load
from anklegait.sim.components import default_prosthesis

DATA = Path(__file__).parent / "data"
PINNED = DATA / "fieldtest_regression.json"
KEYS = ("delay_pct_cycle", "peak_angle_error_pct", "angle_rms_error_deg", "torque_rms_error_pct",
        "power_rms_error_pct", "peak_current_a", "energy_per_stride_j", "battery_time_h",
        "winding_temp_10min_c")  # fmt: skip


def _load() -> AnkleLoad:
    return load_ankle_load(DATA / "ankle_load_fixture.json")  # frozen copy: independent of H5


def _run(actuator: str) -> dict[str, float]:
    cfg = FieldTestConfig(speed_mps=1.2, actuator=actuator, cycles=6, seed=3)  # type: ignore[arg-type]
    m = run_field_test(cfg, load=_load()).metrics
    return {k: m[k] for k in KEYS}


@pytest.mark.parametrize("actuator", ["rigid", "sea"])
def test_regression_fixed_seed(actuator: str) -> None:
    pinned = json.loads(PINNED.read_text())[actuator]
    got = _run(actuator)
    for k in KEYS:
        assert got[k] == pytest.approx(pinned[k], rel=1e-6, abs=1e-9), k


def test_deterministic_and_seed_matters() -> None:
    load = _load()
    a = run_field_test(FieldTestConfig(cycles=4, seed=1), load=load).metrics
    b = run_field_test(FieldTestConfig(cycles=4, seed=1), load=load).metrics
    c = run_field_test(FieldTestConfig(cycles=4, seed=2), load=load).metrics
    assert a["angle_rms_error_deg"] == b["angle_rms_error_deg"]
    assert a["angle_rms_error_deg"] != c["angle_rms_error_deg"]


def test_physical_sanity_and_contract_keys() -> None:
    r = run_field_test(FieldTestConfig(speed_mps=3.2, cycles=5, controller="pid-ff"), load=_load())
    m = r.metrics
    p = default_prosthesis()
    for k in ("delay_pct_cycle", "peak_angle_error_pct", "torque_rms_error_pct",
              "power_rms_error_pct", "peak_current_a", "energy_per_stride_j", "battery_time_h",
              "realtime_factor"):  # fmt: skip
        assert k in m
    assert 0.0 < m["delay_pct_cycle"] < 15.0
    assert m["peak_current_a"] <= p.peak_current_a + 1e-9
    assert m["energy_per_stride_j"] > 0 and m["battery_time_h"] > 0
    assert m["winding_temp_10min_c"] > p.ambient_temp_c
    assert m["strides"] == 5
    assert r.used["torque_constant_nm_per_a"] == p.motor.torque_constant_nm_per_a


def test_sea_closing_on_the_deflection_tracks_better() -> None:
    load = _load()
    out = run_field_test(FieldTestConfig(actuator="sea", cycles=5), load=load)
    mot = run_field_test(FieldTestConfig(actuator="sea", cycles=5, sea_feedback="motor"), load=load)
    assert "deflection" in out.used["feedback"] and "encoder" in mot.used["feedback"]
    assert out.metrics["angle_rms_error_deg"] < mot.metrics["angle_rms_error_deg"]


def test_thermal_extrapolation_matches_rc_solution() -> None:
    p = default_prosthesis()
    m = p.motor
    t = winding_temp_after(p, 10.0, 600.0)
    # with R(T) rising the result is a little above the constant-resistance RC answer
    import math

    rc = p.ambient_temp_c + 10.0 * m.thermal_resistance_k_per_w * (
        1 - math.exp(-600.0 / (m.thermal_resistance_k_per_w * m.thermal_capacitance_j_per_k))
    )
    assert rc < t < rc * 1.05


@pytest.mark.parametrize("kw", [{"speed_mps": 9.0}, {"cycles": 0}, {"actuator": "pneumatic"},
                                {"body_mass_kg": 5.0}, {"sea_feedback": "load cell"},
                                {"controller": "lqr"}, {"estimator": "network"},
                                {"estimator": "oracle"}, {"seed": 2_000_000_001},
                                {"fit_on": "labels"}, {"fit_on": "network"},
                                {"fit_on": "network", "model_path": "default",
                                 "stage2": "normative"}])  # fmt: skip
def test_bad_config(kw: dict[str, object]) -> None:
    with pytest.raises(FieldTestError):
        FieldTestConfig(**kw)  # type: ignore[arg-type]


if __name__ == "__main__":
    PINNED.write_text(json.dumps({a: _run(a) for a in ("rigid", "sea")}, indent=1) + "\n")

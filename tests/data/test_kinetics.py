"""The ankle-load fit recovers known curves, and the sim evaluator reads what it writes."""

from __future__ import annotations

import numpy as np
import pytest

from anklegait.data.kinetics import KineticsFitError, fit_ankle_load, peak_table
from anklegait.data.opensim.ankle_strides import KineticStrides, bin_centres
from anklegait.sim.ankle_load import AnkleLoad

S_ST, S_SW, GRID = bin_centres(60), bin_centres(40), np.arange(100) / 100


def _truth(v: float) -> tuple[float, float]:
    """Amplitude (Nm/kg) and toe-off fraction of the synthetic strides at speed v."""
    if v < 2:
        return 0.9 + 0.4 * v, 0.66 - 0.04 * v
    return 1.8 + 0.3 * v, 0.45 - 0.03 * v


def _strides() -> KineticStrides:
    rows: dict[str, list[object]] = {k: [] for k in KineticStrides.__dataclass_fields__}
    for task, speeds in (("walk", (0.6, 0.9, 1.2, 1.5, 1.8)), ("run", (2.0, 3.0, 4.0, 5.0))):
        for i, v in enumerate(speeds):
            amp, to = _truth(v)
            stance = amp * np.sin(np.pi * S_ST) - 0.15 * np.sin(2 * np.pi * S_ST)
            for side in ("right", "left"):
                rows["trial_id"].append(f"d/s{i}/{task}{v}")
                rows["subject"].append(f"s{i}")
                rows["side"].append(side)
                rows["task"].append(task)
                rows["speed_mps"].append(v)
                rows["duration_s"].append(60.0 / (50.0 + 4.0 * v))
                rows["toe_off_frac"].append(to)
                rows["peak_moment_nm_per_kg"].append(float(stance.max()))
                rows["stance_moment"].append(stance)
                rows["swing_moment"].append(0.02 * np.sin(np.pi * S_SW))
                rows["moment"].append(np.zeros(100))
                rows["angle_deg"].append(3.0 + 10.0 * np.cos(2 * np.pi * GRID) + 0.5 * v)
                rows["body_mass_kg"].append(70.0)
    return KineticStrides(**{k: np.asarray(v) for k, v in rows.items()})


def test_fit_recovers_the_curves_through_the_sim_evaluator() -> None:
    data, report = fit_ankle_load(_strides(), {"command": "test"})
    assert len(report) == 2 and "walk: 10 strides" in report[0]
    load = AnkleLoad.from_dict(data)
    assert not load.provisional
    for v in (0.9, 1.5, 3.0, 4.5):
        amp, to = _truth(v)
        assert load.toe_off_pct(v) == pytest.approx(100 * to, abs=0.05)
        s = np.linspace(0.02, 0.98, 25)
        m = load.moment_nm_per_kg(100 * to * s, v)
        want = amp * np.sin(np.pi * s) - 0.15 * np.sin(2 * np.pi * s)
        np.testing.assert_allclose(m, want, atol=0.01)
        swing = load.moment_nm_per_kg(100 * (to + (1 - to) * 0.5), v)
        assert swing == pytest.approx(0.02, abs=0.002)
        np.testing.assert_allclose(load.angle_deg([0.0, 50.0], v), [13 + 0.5 * v, -7 + 0.5 * v],
                                   atol=0.05)  # fmt: skip
        assert load.cadence_spm(v) == pytest.approx(50 + 4 * v, abs=0.05)


def test_too_few_strides_is_an_error() -> None:
    st = _strides()
    with pytest.raises(KineticsFitError, match="regime 'run'"):
        fit_ankle_load(st.select((st.task == "walk") | (st.speed_mps == 2.0)), {})


def test_peak_table_bins() -> None:
    rows = peak_table(_strides())
    labels = [r["bin"] for r in rows]
    assert labels[0].startswith("walk") and labels[-1] == "run 5"
    r12 = next(r for r in rows if r["bin"] == "walk 1.2-1.4")
    assert r12["strides"] == 2 and r12["speed_mps"] == pytest.approx(1.2)

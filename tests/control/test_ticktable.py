"""The tick-rate table of the load model agrees with the model (to its grid's
interpolation error), and its preview with the array preview the field test uses."""

from __future__ import annotations

import numpy as np

from anklegait.control.reference import acceleration_deg_s2, expected_load_nm, preview, template
from anklegait.control.ticktable import TickTable
from anklegait.sim.ankle_load import load_ankle_load

LOAD = load_ankle_load()
TABLE = TickTable(LOAD)
RNG = np.random.default_rng(7)
PH = RNG.uniform(0.0, 100.0, 3000)
V = RNG.uniform(0.3, 6.0, 3000)


def test_table_matches_the_model() -> None:
    ang, vel = template(LOAD, PH, V)
    acc = acceleration_deg_s2(LOAD, PH, V)
    mom = expected_load_nm(LOAD, PH, V, 1.0)
    pts = [TABLE.at(a, b) for a, b in zip(PH, V, strict=True)]
    got = {k: np.array([getattr(p, k) for p in pts]) for k in
           ("angle_deg", "velocity_dps", "acceleration_dps2", "moment_nm_per_kg")}  # fmt: skip
    assert np.max(np.abs(got["angle_deg"] - ang)) < 0.5  # deg, in the walk-run band
    away = np.abs(V - LOAD.transition_speed_mps) > LOAD.transition_width_mps
    assert np.max(np.abs(got["angle_deg"] - ang)[away]) < 0.05
    assert np.max(np.abs(got["velocity_dps"] - vel)[away]) < 0.01 * np.abs(vel).max()
    assert np.max(np.abs(got["acceleration_dps2"] - acc)[away]) < 0.02 * np.abs(acc).max()
    # the stance moment: equal except near toe-off, where the table's toe-off (interpolated
    # in speed) may fall on the other side, and in the walk-run band
    err = np.abs(got["moment_nm_per_kg"] - mom)
    assert np.percentile(err, 99) < 0.01
    assert np.all((err < 0.02) | (np.abs(PH - LOAD.toe_off_pct(V)) < 1.0) | ~away)


def test_preview_matches_the_array_preview() -> None:
    est = np.column_stack([PH[:200], V[:200], RNG.normal(0, 5, 200), RNG.normal(0, 50, 200)])
    ref = preview(est, LOAD, 0.035)
    got = np.array([TABLE.preview(tuple(r), 0.035) for r in est])  # type: ignore[arg-type]
    away = np.abs(est[:, 1] - LOAD.transition_speed_mps) > LOAD.transition_width_mps
    dphase = np.abs((got[:, 0] - ref[:, 0] + 50.0) % 100.0 - 50.0)
    assert np.max(dphase) < 0.01  # % of the cycle: the cadence interpolated in speed
    assert np.max(np.abs(got[away, 2] - ref[away, 2])) < 0.1
    assert TABLE.preview((10.0, 1.2, 3.0, 4.0), 0.0) == (10.0, 1.2, 3.0, 4.0)

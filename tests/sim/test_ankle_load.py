"""The shipped ankle-load template: continuity, stance/swing, speed trends, errors."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from anklegait.sim.ankle_load import AnkleLoad, AnkleLoadError, load_ankle_load


@pytest.fixture(scope="module")
def load() -> AnkleLoad:
    return load_ankle_load()


def test_shipped_coefficients_come_from_recordings(load: AnkleLoad) -> None:
    assert not load.provisional
    src = load.source
    assert "inverse dynamics" in src["kind"]
    assert src["command"].startswith("anklegait data ankle-moment")
    assert src["date"] and len(src["recordings"]) >= 20


def test_walking_peak_at_1p3_mps_within_the_norm(load: AnkleLoad) -> None:
    assert 1.2 <= load.cycle(1.3).peak_plantarflexion_moment_nm_per_kg <= 1.8


@pytest.mark.parametrize("speed", [0.5, 1.0, 1.3, 1.8, 2.5, 3.2, 3.9, 5.0])
def test_continuous_across_the_wrap_and_toe_off(load: AnkleLoad, speed: float) -> None:
    eps = 1e-6
    for f in (load.moment_nm_per_kg, load.angle_deg):
        a, b = f(np.array([100.0 - eps, 0.0]), speed)
        assert abs(a - b) < 1e-3
    to = float(load.toe_off_pct(speed))
    before, after = load.moment_nm_per_kg(np.array([to - eps, to + eps]), speed)
    assert abs(before - after) < 1e-3
    assert float(load.angle_deg(100.0, speed)) == pytest.approx(float(load.angle_deg(0.0, speed)))


@pytest.mark.parametrize("speed", [0.8, 1.3, 1.8, 3.2, 3.9])
def test_stance_carries_the_moment_swing_only_the_foot(load: AnkleLoad, speed: float) -> None:
    c = load.cycle(speed, 400)
    stance = load.in_stance(c.phase_pct, speed)
    assert stance[0] and not stance[-1]
    assert np.max(np.abs(c.moment_nm_per_kg[~stance])) < 0.1
    assert c.moment_nm_per_kg[stance].max() > 1.0
    peak_at = c.phase_pct[np.argmax(c.moment_nm_per_kg)]
    assert 0.3 * c.toe_off_pct < peak_at < c.toe_off_pct
    # push-off generates energy: positive power peak in late stance
    assert c.peak_power_w_per_kg > 1.0
    assert 0.5 * c.toe_off_pct < c.phase_pct[np.argmax(c.power_w_per_kg)] < c.toe_off_pct + 5


def test_speed_trends(load: AnkleLoad) -> None:
    walk = [load.cycle(v) for v in (0.6, 1.0, 1.4, 1.8)]
    run = [load.cycle(v) for v in (2.2, 3.0, 4.0, 5.0)]
    for regime in (walk, run):
        cad = [c.cadence_spm for c in regime]
        assert np.all(np.diff(cad) > 0), cad
    # stance shortens with speed (in walking it levels off above ~1.4 m/s)
    assert np.all(np.diff([c.toe_off_pct for c in run]) < 0)
    assert walk[-1].toe_off_pct < walk[0].toe_off_pct - 1.5
    peaks = [c.peak_plantarflexion_moment_nm_per_kg for c in walk]
    assert np.all(np.diff(peaks) > 0), peaks
    assert min(c.peak_plantarflexion_moment_nm_per_kg for c in run) > max(peaks)
    assert walk[-1].toe_off_pct > 55 > 45 > run[0].toe_off_pct


def test_broadcasting_units_and_bad_input(load: AnkleLoad) -> None:
    m = load.moment_nm_per_kg(np.linspace(0, 100, 7)[:, None], np.array([1.0, 3.0]))
    assert m.shape == (7, 2)
    np.testing.assert_allclose(
        load.moment_nm(40.0, 1.2, 80.0), 80.0 * load.moment_nm_per_kg(40, 1.2)
    )
    assert load.moment_nm_per_kg(140.0, 1.2) == pytest.approx(load.moment_nm_per_kg(40.0, 1.2))
    with pytest.raises(AnkleLoadError, match="speed_mps"):
        load.moment_nm_per_kg(10.0, -1.0)
    with pytest.raises(AnkleLoadError, match="body_mass_kg"):
        load.moment_nm(10.0, 1.0, 0.0)
    with pytest.raises(AnkleLoadError, match="phase_pct"):
        load.angle_deg(np.nan, 1.0)


def test_round_trip_and_file_errors(load: AnkleLoad, tmp_path: Path) -> None:
    path = load.save(tmp_path / "a.json")
    again = load_ankle_load(path)
    np.testing.assert_allclose(again.moment_nm_per_kg([10, 40, 80], 1.4),
                               load.moment_nm_per_kg([10, 40, 80], 1.4), atol=1e-5)  # fmt: skip
    data = json.loads(path.read_text())
    del data["walk"]["toe_off_poly"]
    path.write_text(json.dumps(data))
    with pytest.raises(AnkleLoadError, match=r"a\.json: walk: missing field 'toe_off_poly'"):
        load_ankle_load(path)
    data["walk"]["toe_off_poly"] = [0.95]
    path.write_text(json.dumps(data))
    with pytest.raises(AnkleLoadError, match=r"a\.json: walk: .*toe_off_poly"):
        load_ankle_load(path)
    path.write_text("{")
    with pytest.raises(AnkleLoadError, match=r"a\.json: invalid JSON"):
        load_ankle_load(path)
    with pytest.raises(AnkleLoadError, match="cannot read"):
        load_ankle_load(tmp_path / "missing.json")

"""The normative stage 2 on the device: the table, its read, its file, the stream's opt-in."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from anklegait.data.dataset import Dataset
from anklegait.models.oracle import OracleEstimator
from anklegait.runtime.normative import (
    NORMATIVE_FILE,
    NormativeTable,
    NormativeTableError,
)
from anklegait.runtime.spec import RuntimeModel, load_runtime_model
from anklegait.runtime.stream import StreamingEstimator
from tests.runtime.export.export_models import inject_faults, jittered_times, random_model, sine_imu


@pytest.fixture(scope="module")
def oracle(toy: Dataset) -> OracleEstimator:
    return OracleEstimator().fit(toy)


@pytest.fixture(scope="module")
def table(toy: Dataset) -> NormativeTable:
    return NormativeTable.from_dataset(toy, provenance={"data": ["toy"]})


def _grid() -> NormativeTable:
    """3 bins x 2 levels with known values (angle = 10 * bin + level, velocity = -angle)."""
    angle = np.array([[0.0, 10.0, 20.0], [1.0, 11.0, 21.0]])
    return NormativeTable(np.array([50, 150, 250]) / 3.0, np.array([1.0, 2.0]), angle, -angle)


def test_equals_the_oracle_read_everywhere_and_its_curves_at_bin_centres(
    table: NormativeTable, oracle: OracleEstimator
) -> None:
    assert table.n_bins == 50 and table.provenance["n_phase_bins"] == 50
    assert table.provenance["speed_step_mps"] == 0.1 and table.provenance["data"] == ["toy"]
    np.testing.assert_array_equal(table.speed_levels_mps, oracle.speed_levels_mps_)
    centres = np.tile(table.phase_centres_pct, table.n_levels)
    speeds = np.repeat(table.speed_levels_mps, table.n_bins)
    angle, velocity = table.read(centres, speeds)
    np.testing.assert_allclose(angle, oracle.curves_["ankle_angle_deg"].ravel(), atol=1e-12)
    np.testing.assert_allclose(velocity, oracle.curves_["ankle_velocity_dps"].ravel(), atol=1e-9)
    rng = np.random.default_rng(0)
    p, v = rng.uniform(-150.0, 250.0, 500), rng.uniform(-1.0, 5.0, 500)
    ref = oracle.read(p, v)
    angle, velocity = table.read(p, v)
    np.testing.assert_array_equal(angle, ref["ankle_angle_deg"].to_numpy())
    np.testing.assert_array_equal(velocity, ref["ankle_velocity_dps"].to_numpy())
    one = np.array([table.read_one(float(a), float(b)) for a, b in zip(p, v, strict=True)])
    np.testing.assert_allclose(one[:, 0], angle, rtol=0, atol=1e-9)
    np.testing.assert_allclose(one[:, 1], velocity, rtol=0, atol=1e-9)


def test_the_phase_wraps_at_0_and_100() -> None:
    t = _grid()
    # halfway between the last centre (83.3 %) and the first (16.7 % + 100): the mean of both
    for p in (0.0, 100.0, -100.0, 200.0):
        assert t.read(p, 1.0)[0][0] == pytest.approx(10.0)
        assert t.read_one(p, 1.0)[0] == pytest.approx(10.0)
    a, _ = t.read([99.0, 1.0, -1.0], 1.0)
    assert a[0] == pytest.approx(20.0 - 20.0 * (99.0 - 250 / 3) / (100 / 3))
    assert a[1] == pytest.approx(20.0 * (50 / 3 - 1.0) / (100 / 3))
    assert a[2] == pytest.approx(a[0])
    assert t.read_one(-1.0, 1.0)[0] == pytest.approx(a[0])


def test_the_speed_is_clamped_to_the_levels() -> None:
    t = _grid()
    centre = 50 / 3
    assert t.read(centre, 0.2)[0][0] == pytest.approx(0.0)
    assert t.read(centre, 9.0)[0][0] == pytest.approx(1.0)
    assert t.read(centre, 1.25)[0][0] == pytest.approx(0.25)
    assert t.read_one(centre, 9.0) == pytest.approx((1.0, -1.0))
    assert all(math.isnan(x) for x in t.read_one(math.nan, 1.0))
    assert np.isnan(t.read([np.nan, 10.0], [1.0, np.inf])[0]).all()


def test_is_validated_and_frozen() -> None:
    t = _grid()
    with pytest.raises(ValueError):
        t.angle_deg[0, 0] = 5.0  # read-only arrays
    bad: list[dict[str, Any]] = [
        {"speed_levels_mps": np.array([2.0, 1.0])},
        {"phase_centres_pct": np.array([10.0, 50.0, 90.0])},
        {"angle_deg": np.zeros((2, 2))},
        {"velocity_dps": np.full((2, 3), np.nan)},
    ]
    base = {
        "phase_centres_pct": t.phase_centres_pct,
        "speed_levels_mps": t.speed_levels_mps,
        "angle_deg": t.angle_deg,
        "velocity_dps": t.velocity_dps,
    }
    for change in bad:
        with pytest.raises(NormativeTableError, match=next(iter(change))):
            NormativeTable(**{**base, **change})


def test_round_trips_through_a_sealed_model_folder_and_the_npz(
    table: NormativeTable, ours_dir: Path, tmp_path: Path
) -> None:
    import shutil

    from anklegait.models.checksums import ModelIntegrityError, verify

    folder = Path(shutil.copytree(ours_dir, tmp_path / "m"))
    assert load_runtime_model(folder).normative is None
    path = table.save(folder)
    assert path == folder / NORMATIVE_FILE
    verify(folder)  # re-sealed
    rm = load_runtime_model(folder)
    assert rm.normative is not None
    np.testing.assert_array_equal(rm.normative.velocity_dps, table.velocity_dps)
    assert rm.normative.provenance == json.loads(path.read_text())["provenance"]
    npz = RuntimeModel.load(rm.save(tmp_path / "m.npz"))
    assert npz.normative is not None
    np.testing.assert_array_equal(npz.normative.angle_deg, table.angle_deg)
    path.write_text(path.read_text().replace('"format_version": 1', '"format_version": 2'))
    with pytest.raises(ModelIntegrityError):
        load_runtime_model(folder)  # a changed table is refused like any device file
    with pytest.raises(NormativeTableError, match="format_version"):
        NormativeTable.load(folder)


def _stream(model: RuntimeModel, t: np.ndarray, imu: np.ndarray, stage2: str) -> Any:
    est = StreamingEstimator(model, stage2=stage2)
    out, raw, health, flags = [], [], [], []
    for i in range(len(t)):
        e = est.step(float(t[i]), imu[i])
        out.append(e.values.copy())
        raw.append(e.raw.copy())
        health.append(e.health)
        flags.append(int(e.flags))
    return np.array(out), np.array(raw), health, flags, est


def test_the_stream_reads_the_table_at_the_networks_phase_and_speed(
    table: NormativeTable,
) -> None:
    """Health, flags, phase, speed and the network's raw estimate are the network stream's
    (faults included); the ankle is the table's at the output phase and speed."""
    model = random_model(24, seed=3).with_normative(table)
    t, imu = inject_faults(jittered_times(400, seed=2), sine_imu(400, seed=2))
    net = _stream(model, t, imu, "network")
    norm = _stream(model, t, imu, "normative")
    np.testing.assert_array_equal(norm[0][:, :2], net[0][:, :2])
    np.testing.assert_array_equal(norm[1], net[1])
    assert norm[2] == net[2] and norm[3] == net[3]
    assert len(set(norm[2])) > 1  # the faults moved the health
    angle, velocity = table.read(norm[0][:, 0], norm[0][:, 1])
    started = np.cumsum([h.value != "stale" for h in net[2]]) > 0
    np.testing.assert_allclose(norm[0][started, 2], angle[started], rtol=0, atol=1e-9)
    np.testing.assert_allclose(norm[0][started, 3], velocity[started], rtol=0, atol=1e-9)
    assert not np.allclose(norm[0][:, 2], net[0][:, 2])
    values, health = norm[4].peek(float(t[-1]) + 0.02)
    net_values, net_health = net[4].peek(float(t[-1]) + 0.02)
    assert health == net_health and values[:2].tolist() == net_values[:2].tolist()
    assert tuple(values[2:]) == pytest.approx(norm[4]._table.read_one(values[0], values[1]))


def test_the_stream_without_a_table_names_the_file_and_the_command(ours_dir: Path) -> None:
    rm = load_runtime_model(ours_dir)
    with pytest.raises(NormativeTableError) as err:
        StreamingEstimator(rm, stage2="normative")
    assert str(ours_dir / NORMATIVE_FILE) in str(err.value)
    assert "anklegait normative --model" in str(err.value)
    with pytest.raises(NormativeTableError, match="stage2 must be one of"):
        StreamingEstimator(rm, stage2="oracle")
    StreamingEstimator(rm)  # the network's stage 2 needs no table

"""Foot Newton–Euler against analytic cases, plate assignment, body inertias, and (with the
shared recordings) the derived ankle moment against the published norm and OpenSim."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from anklegait.data.opensim.foot_loads import FootLoad, assign_plates
from anklegait.data.opensim.inertia import body_inertias, model_mass_kg
from anklegait.data.opensim.inverse_dynamics import Segment, newton_euler_moment
from anklegait.data.opensim.kinematics import opensim_available
from anklegait.data.opensim.storage import Storage
from anklegait.data.rotations import rot
from anklegait.data.schema import DataFormatError
from tests.conftest import SHARED_OPENSIM

T = np.linspace(0.0, 1.0, 201)
N = T.size
Z = np.tile([0.0, 0.0, 1.0], (N, 1))


def _still_segment(mass: float, com: tuple[float, float, float]) -> Segment:
    return Segment(mass, np.diag([0.001, 0.004, 0.004]), np.tile(np.eye(3), (N, 1, 1)),
                   np.tile(com, (N, 1)))  # fmt: skip


def test_static_load_is_force_times_lever_arm() -> None:
    """A massless foot, body weight under the forefoot 0.12 m ahead of a moving ankle: the
    ankle needs a plantarflexor moment W * 0.12 (negative about the dorsiflexion axis)."""
    w = 700.0
    ankle = np.column_stack([0.3 * T, np.full(N, 0.08), np.zeros(N)])
    force = np.tile([0.0, w, 0.0], (N, 1))
    cop = ankle + np.array([0.12, -0.08, 0.0])
    tau = newton_euler_moment(T, [], ankle, Z, force, np.cross(cop, force))
    np.testing.assert_allclose(tau, -w * 0.12, rtol=1e-12)


def test_free_torque_about_the_axis_adds() -> None:
    force = np.zeros((N, 3))
    torque = np.tile([0.0, 0.0, 3.5], (N, 1))
    tau = newton_euler_moment(T, [], np.zeros((N, 3)), Z, force, torque)
    np.testing.assert_allclose(tau, -3.5, atol=1e-12)


def test_foot_weight_needs_a_dorsiflexor_moment() -> None:
    """A resting 1.2 kg foot with its mass centre 0.1 m ahead of the ankle, off the ground."""
    seg = _still_segment(1.2, (0.1, 0.0, 0.0))
    tau = newton_euler_moment(T, [seg], np.zeros((N, 3)), Z, np.zeros((N, 3)), np.zeros((N, 3)))
    np.testing.assert_allclose(tau, 1.2 * 9.80665 * 0.1, rtol=1e-9)


def test_pure_inertia_rotation_about_the_ankle() -> None:
    """Foot swung about the ankle axis with constant angular acceleration α (no gravity
    lever: mass centre on the axis, then off it): τ = (I_zz + m r²) α."""
    alpha, izz, m, r = 12.0, 0.004, 1.1, 0.08
    theta = 0.5 * alpha * T**2
    R = rot("z", theta)
    for offset in (0.0, r):
        com = np.einsum("nij,j->ni", R, [offset, 0.0, 0.0])
        seg = Segment(m, np.diag([0.001, 0.003, izz]), R, com)
        grav = np.cross(com, m * np.array([0.0, 9.80665, 0.0]))[:, 2]
        tau = newton_euler_moment(T, [seg], np.zeros((N, 3)), Z, np.zeros((N, 3)),
                                  np.zeros((N, 3)))  # fmt: skip
        want = (izz + m * offset**2) * alpha + grav
        np.testing.assert_allclose(tau[5:-5], want[5:-5], rtol=2e-3, atol=1e-3)


def _plate_storage(path: Path) -> Storage:
    """One plate ('ground_force_1', nominally right) stepped on by the left foot."""
    t = np.arange(0.0, 1.0, 0.001)
    fy = np.where((t > 0.2) & (t < 0.8), 600.0 * np.sin(np.pi * (t - 0.2) / 0.6), 0.0)
    cols = {"ground_force_1_vx": 0.1 * fy, "ground_force_1_vy": fy, "ground_force_1_vz": 0 * fy,
            "ground_force_1_px": 0.5 + 0.2 * t, "ground_force_1_py": 0 * t,
            "ground_force_1_pz": np.full_like(t, -0.1), "ground_force_1_mx": 0 * t,
            "ground_force_1_my": np.full_like(t, 2.0), "ground_force_1_mz": 0 * t}  # fmt: skip
    return Storage(path, tuple(cols), t, np.column_stack(list(cols.values())), "storage", False)


def test_plate_contact_goes_to_the_nearest_foot(tmp_path: Path) -> None:
    grf = _plate_storage(tmp_path / "grf.mot")
    t = np.linspace(0, 1, 101)
    heels = {"right": np.tile([1.2, 0.05, 0.1], (101, 1)),
             "left": np.tile([0.55, 0.05, -0.1], (101, 1))}  # fmt: skip
    out = assign_plates(grf, {"right": "ground_force_1_vy"}, t, heels)
    assert len(out.notes) == 1 and "left foot" in out.notes[0] and "ground_force_1" in out.notes[0]
    assert not out.loads["right"].contact.any()
    left = out.loads["left"]
    assert left.contact.sum() > 500
    cop, torque = left.cop_and_torque(0.0)
    inside = left.contact
    np.testing.assert_allclose(cop[inside, 0], 0.5 + 0.2 * grf.time_s[inside], atol=1e-9)
    np.testing.assert_allclose(cop[inside, 2], -0.1, atol=1e-9)
    np.testing.assert_allclose(torque[inside, 1], 2.0, atol=1e-9)


def test_foot_load_interpolates_and_is_zero_outside() -> None:
    t = np.array([0.0, 1.0])
    load = FootLoad(t, np.array([[0, 0, 0], [0, 10.0, 0]]), np.zeros((2, 3)), np.ones(2, bool))
    f, _ = load.at(np.array([0.5, 2.0]))
    np.testing.assert_allclose(f[:, 1], [5.0, 0.0])


OSIM = """<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000"><Model name="m"><BodySet><objects>
<Body name="a"><mass>2.5</mass><mass_center>0 0.1 0</mass_center>
<inertia>1 2 3 0.1 0.2 0.3</inertia></Body>
<Body name="b"><mass>{mass}</mass><mass_center>0 0 0</mass_center>
<inertia>1 1 1 0 0 0</inertia></Body>
</objects></BodySet></Model></OpenSimDocument>"""


def test_body_inertias_read_the_model(tmp_path: Path) -> None:
    path = tmp_path / "m.osim"
    path.write_text(OSIM.format(mass="1.5"))
    bodies = body_inertias(path)
    assert model_mass_kg(path) == pytest.approx(4.0)
    np.testing.assert_allclose(bodies["a"].inertia_kgm2[0], [1, 0.1, 0.2])
    np.testing.assert_allclose(bodies["a"].inertia_kgm2[:, 2], [0.2, 0.3, 3])
    path.write_text(OSIM.format(mass="x"))
    with pytest.raises(DataFormatError, match=r"m\.osim: body 'b' <mass>"):
        body_inertias(path)


# --- the shared recordings --------------------------------------------------------------

WALK_1P3 = ("SchreiberMoissenet2019/2014007/C5_04", "SchreiberMoissenet2019/2015032/C5_01")
needs_data = pytest.mark.skipif(
    not (SHARED_OPENSIM / "MANIFEST.tsv").is_file(),
    reason=f"shared recordings not found at {SHARED_OPENSIM} (a fresh clone has no ../shared)",
)


@pytest.fixture(scope="module")
def specs() -> dict[str, object]:
    from anklegait.data.opensim import read_manifest

    return {s.trial_id: s for s in read_manifest(SHARED_OPENSIM)}


@needs_data
def test_peak_walking_moment_at_1p3_mps_matches_the_norm(specs: dict[str, object]) -> None:
    """Built-in inverse dynamics of two ~1.3 m/s walking trials: peak plantarflexion moment
    within 1.2-1.8 Nm/kg (norm ≈ 1.4-1.6 Nm/kg), swing moment near zero."""
    from anklegait.data.opensim.ankle_strides import trial_strides

    peaks, swing = [], []
    for tid in WALK_1P3:
        strides, report = trial_strides(specs[tid], engine="builtin")  # type: ignore[arg-type]
        assert strides is not None, report
        assert np.all(np.abs(strides.speed_mps - 1.3) < 0.1)
        peaks += strides.peak_moment_nm_per_kg.tolist()
        swing += np.abs(strides.swing_moment).max(axis=1).tolist()
    assert len(peaks) >= 3
    assert 1.2 <= float(np.mean(peaks)) <= 1.8, peaks
    assert max(swing) < 0.1


@needs_data
@pytest.mark.skipif(not opensim_available(), reason="the opensim extra is not installed")
def test_opensim_and_builtin_agree(specs: dict[str, object]) -> None:
    from anklegait.data.opensim.inverse_dynamics import compare_engines

    c = compare_engines(specs[WALK_1P3[0]])  # type: ignore[arg-type]
    for side in ("right", "left"):
        assert c[side]["rms_difference_nm_per_kg"] < 0.02, c
        assert abs(c[side]["peak_opensim_nm_per_kg"] - c[side]["peak_builtin_nm_per_kg"]) < 0.05

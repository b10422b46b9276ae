"""Tests of the built-in .osim parser and forward kinematics."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from anklegait.data.opensim.functions import simm_spline
from anklegait.data.opensim.legs import leg_of
from anklegait.data.opensim.model import load_model
from anklegait.data.rotations import axis_angle, rot
from anklegait.data.schema import DataFormatError
from tests.data.opensim._opensim_synth import SHARED, model_xml


def _model(tmp_path: Path, **kw: object) -> Path:
    path = tmp_path / "m.osim"
    path.write_text(model_xml(**kw))  # type: ignore[arg-type]
    return path


def test_chain_and_rotation_match_hand_composition(tmp_path: Path) -> None:
    m = load_model(_model(tmp_path, knee_orientation="0.1 0.2 0.3"))
    assert [j.name for j in m.chain("calcn_r")] == ["ground_pelvis", "hip_r", "knee_r", "ankle_r"]
    n = 3
    rng = np.random.default_rng(0)
    q = {name: rng.uniform(-0.5, 0.5, n) for name in m.coordinates}
    R, _ = m.transform_in_ground("tibia_r", q, n)
    Ro = rot("x", 0.1) @ rot("y", 0.2) @ rot("z", 0.3)
    spline = simm_spline(np.array([-2, -1, 0, 1, 2.0]), np.array([0.01, 0.02, 0, -0.01, 0]))
    k = q["knee_angle_r"]
    expected = (
        rot("z", q["pelvis_tilt"])
        @ rot("x", q["pelvis_list"])
        @ rot("y", q["pelvis_rotation"])
        @ rot("z", q["hip_flexion_r"])
        @ rot("x", q["hip_adduction_r"])
        @ rot("y", q["hip_rotation_r"])
        @ Ro
        @ rot("z", k)
        @ axis_angle(np.array([1.0, 0, 0]), spline(k))
    )
    np.testing.assert_allclose(R, expected, atol=1e-12)


def test_left_axes_are_read_mirrored(tmp_path: Path) -> None:
    m = load_model(_model(tmp_path))
    hip = m.joint_of("hip_adduction_l")
    np.testing.assert_allclose(hip.rotations[1].axis, [-1, 0, 0])


def test_simm_spline_interpolates_and_extrapolates_linearly() -> None:
    x = np.linspace(0, 2, 7)
    y = np.sin(x)
    f = simm_spline(x, y)
    np.testing.assert_allclose(f(x), y, atol=1e-12)
    assert abs(f(np.array([1.05]))[0] - np.sin(1.05)) < 1e-3
    out = f(np.array([2.5, 3.0]))
    assert out[1] - out[0] == pytest.approx(out[0] - f(np.array([2.0]))[0], rel=1e-9)


def test_knee_sign_detected_from_model(tmp_path: Path) -> None:
    neg = load_model(_model(tmp_path, knee_sign=-1.0))
    assert leg_of(neg, "right").knee_flexion_sign == -1.0
    other = tmp_path / "b"
    other.mkdir()
    pos = load_model(_model(other, knee_sign=1.0))
    assert leg_of(pos, "left").knee_flexion_sign == 1.0


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("<OpenSimDocument><Model", "not a valid .osim XML"),
        ("<Other/>", "not an OpenSim model"),
        ("<OpenSimDocument><Model name='x'/></OpenSimDocument>", "no supported joints"),
    ],
)
def test_bad_models(tmp_path: Path, text: str, message: str) -> None:
    path = tmp_path / "bad.osim"
    path.write_text(text)
    with pytest.raises(DataFormatError, match=message):
        load_model(path)


def test_unsupported_function_named(tmp_path: Path) -> None:
    path = tmp_path / "m.osim"
    path.write_text(
        model_xml()
        .replace("<SimmSpline>", "<GCVSpline>", 1)
        .replace("</SimmSpline>", "</GCVSpline>", 1)
    )
    with pytest.raises(DataFormatError, match=r"knee_r.*unsupported function type <GCVSpline>"):
        load_model(path)


def test_shared_models_knee_sign() -> None:
    if not SHARED.is_dir():
        pytest.skip(f"shared data not found at {SHARED}")
    gait2392 = load_model(SHARED / "HamnerDelp2013/subject01/model/subject01_adjusted_scaled.osim")
    rajagopal = load_model(
        SHARED / "SchreiberMoissenet2019/2014001/model/2014001_scaledModelAdjusted.osim"
    )
    for side in ("right", "left"):
        assert leg_of(gait2392, side).knee_flexion_sign == -1.0
        assert leg_of(rajagopal, side).knee_flexion_sign == 1.0


OSIM3 = """<?xml version="1.0" encoding="UTF-8" ?><OpenSimDocument Version="30000">
<Model name="old"><BodySet><objects>
<Body name="ground"/>
<Body name="pelvis"><Joint><CustomJoint name="ground_pelvis"><parent_body>ground</parent_body>
<location_in_parent>0 0 0</location_in_parent><orientation_in_parent>0 0 0</orientation_in_parent>
<location>0 0 0</location><orientation>0 0 0</orientation>
<CoordinateSet><objects><Coordinate name="pelvis_tilt"><default_value>0.1</default_value>
</Coordinate></objects></CoordinateSet><SpatialTransform>
<TransformAxis name="rotation1"><coordinates>pelvis_tilt</coordinates><axis>0 0 1</axis>
<function><LinearFunction><coefficients>1 0</coefficients></LinearFunction></function>
</TransformAxis></SpatialTransform></CustomJoint></Joint></Body>
<Body name="femur_r"><Joint><PinJoint name="hip_r"><parent_body>pelvis</parent_body>
<location_in_parent>0 -0.1 0.08</location_in_parent>
<orientation_in_parent>0.1 0 0</orientation_in_parent><location>0 0 0</location>
<orientation>0 0.2 0</orientation><CoordinateSet><objects><Coordinate name="hip_flexion_r">
</Coordinate></objects></CoordinateSet></PinJoint></Joint></Body>
</objects></BodySet></Model></OpenSimDocument>"""


def test_opensim3_layout(tmp_path: Path) -> None:
    """OpenSim 3.x models keep the joint inside its child body (e.g. older Lai-Arnold files)."""
    path = tmp_path / "old.osim"
    path.write_text(OSIM3)
    m = load_model(path)
    assert [j.name for j in m.chain("femur_r")] == ["ground_pelvis", "hip_r"]
    q = {"hip_flexion_r": np.array([0.3])}  # pelvis_tilt takes its default 0.1
    R, p = m.transform_in_ground("femur_r", q, 1)
    expected = rot("z", 0.1) @ rot("x", 0.1) @ rot("z", 0.3) @ rot("y", 0.2).T
    np.testing.assert_allclose(R[0], expected, atol=1e-12)
    np.testing.assert_allclose(p[0], rot("z", 0.1) @ np.array([0, -0.1, 0.08]), atol=1e-12)

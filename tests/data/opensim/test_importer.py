"""End-to-end tests of the importer (synthetic files in tmp folders, and the shared data)."""

from __future__ import annotations

import re
import warnings
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from anklegait.cli import app
from anklegait.data.dataset import read_dataset
from anklegait.data.opensim import import_manifest, import_trial
from anklegait.data.opensim.manifest import MANIFEST_COLUMNS
from anklegait.data.schema import REQUIRED_COLUMNS, DataFormatError, validate_frame
from tests.data.opensim._opensim_synth import gait, model_xml, write_storage


def _grf(path: Path, t_ik: np.ndarray, q: dict[str, np.ndarray]) -> Path:
    """Vertical GRF pulses starting at the heel-forward peaks of the synthetic gait."""
    t = np.arange(t_ik[0], t_ik[-1], 0.001)
    cols = {}
    for s, name in (("r", "F1_vy"), ("l", "F2_vy")):
        hip = np.interp(t, t_ik, q[f"hip_flexion_{s}"])
        peaks = t[1:-1][(hip[1:-1] > hip[:-2]) & (hip[1:-1] >= hip[2:])]
        f = np.zeros_like(t)
        for p in peaks:
            inside = (t >= p) & (t < p + 0.6)
            f[inside] = 700 * np.sin(np.pi * (t[inside] - p) / 0.6)
        cols[name] = f
    return write_storage(path, t, cols, in_degrees="no")


def _root(tmp_path: Path) -> Path:
    (tmp_path / "m.osim").write_text(model_xml())
    t, q = gait(seconds=5.0)
    write_storage(tmp_path / "walk.mot", t, q)
    _grf(tmp_path / "walk_grf.mot", t, q)
    t2, q2 = gait(seconds=3.0, rate_hz=120.0)
    del q2["knee_angle_l"]
    write_storage(tmp_path / "bad.mot", t2, q2, dialect="simm")
    rows = [
        [
            "lab",
            "s1",
            "T1",
            "overground walking",
            "1.2",
            "walk.mot",
            "walk_grf.mot",
            "m.osim",
            "F1_vy",
            "F2_vy",
        ],
        ["lab", "s1", "T2", "treadmill walking", "1.0", "bad.mot", "", "m.osim", "", ""],
        ["lab", "s2", "T3", "overground walking", "", "missing.mot", "", "m.osim", "", ""],
    ]
    text = "\t".join(MANIFEST_COLUMNS) + "\n" + "\n".join("\t".join(r) for r in rows) + "\n"
    (tmp_path / "MANIFEST.tsv").write_text(text)
    return tmp_path


def test_manifest_import_skips_bad_trials_and_keeps_good(tmp_path: Path) -> None:
    result = import_manifest(_root(tmp_path), engine="builtin")
    assert [t for t, _ in result.skipped] == ["lab/s1/T2", "lab/s2/T3"]
    assert "knee_angle_l" in result.skipped[0][1] and "not found" in result.skipped[1][1]
    frame = result.dataset.frame
    validate_frame(frame)
    assert set(frame.side) == {"right", "left"} and set(frame.task) == {"walk"}
    assert all(c in frame.columns for c in REQUIRED_COLUMNS)
    assert frame.speed_mps.iloc[0] == pytest.approx(1.2, abs=0.05)
    rep = result.reports[0]
    assert rep["right"]["plate_strikes"] >= 4 and rep["right"]["valid_strides"] >= 3
    # knee flexion positive although the model's coordinate is negative in flexion
    assert frame.knee_angle_deg.min() > 0


def test_left_signals_mirror_right(tmp_path: Path) -> None:
    frame = import_manifest(_root(tmp_path), engine="builtin").dataset.frame
    right = frame[frame.side == "right"].shank_angle_coronal_deg.to_numpy()
    left = frame[frame.side == "left"].shank_angle_coronal_deg.to_numpy()
    # the synthetic left leg is the right leg half a stride later, mirrored by the model
    shift = 50
    assert np.corrcoef(right[shift:], left[:-shift])[0, 1] > 0.9


def test_import_trial_explicit_files_and_errors(tmp_path: Path) -> None:
    root = _root(tmp_path)
    res = import_trial(
        root / "walk.mot",
        root / "m.osim",
        speed_mps=1.3,
        sides=("left",),
        engine="builtin",
        rate_hz=50.0,
    )
    frame = res.dataset.frame
    assert set(frame.side) == {"left"} and frame.speed_mps.iloc[0] == 1.3
    assert frame.sample_rate_hz.iloc[0] == 50.0
    assert np.diff(frame.time_s.to_numpy()) == pytest.approx(0.02)
    with pytest.raises(DataFormatError, match="knee_angle_l"):
        import_trial(root / "bad.mot", root / "m.osim", engine="builtin")


def test_cli_import_writes_dataset_and_lists_skipped(tmp_path: Path) -> None:
    (tmp_path / "in").mkdir()
    root = _root(tmp_path / "in")
    out = tmp_path / "out"
    res = CliRunner().invoke(
        app,
        [
            "data",
            "import-opensim",
            str(root),
            "--out",
            str(out),
            "--engine",
            "builtin",
            "--noise",
            "typical",
            "--seed",
            "3",
        ],
    )
    assert res.exit_code == 0, res.output
    assert "skipped 2" in res.output
    ds = read_dataset(out)
    assert set(ds.frame.trial) == {"T1"} and ds.provenance["seed"] == 3


def test_shared_import(shared_import: object) -> None:
    result = shared_import
    assert result.skipped == []  # type: ignore[attr-defined]
    frame = result.dataset.frame  # type: ignore[attr-defined]
    validate_frame(frame)
    assert frame.groupby(["subject", "trial", "side"]).ngroups == 56
    for rep in result.reports:  # type: ignore[attr-defined]
        # treadmill plates see every stride; overground plates need kinematic strikes
        expected = "plates" if rep["task"] == "run" else "plates + kinematics"
        assert rep["right"]["event_source"] == rep["left"]["event_source"] == expected
        if rep["speed_from"] == "pelvis translation":
            assert abs(rep["pelvis_speed_mps"] - rep["manifest_speed_mps"]) < 0.15
    run = frame[frame.task == "run"]
    assert (run.groupby("trial").speed_mps.first().sort_index() == [2.0, 3.0, 4.0, 5.0]).all()
    # Knee flexion positive in both model families
    assert frame.groupby("source").knee_angle_deg.median().min() > 10


def test_swapped_plate_columns_are_put_on_the_right_foot(tmp_path: Path) -> None:
    root = _root(tmp_path)
    good = import_trial(
        root / "walk.mot",
        root / "m.osim",
        grf=root / "walk_grf.mot",
        grf_right_vy="F1_vy",
        grf_left_vy="F2_vy",
        engine="builtin",
    )
    swapped = import_trial(
        root / "walk.mot",
        root / "m.osim",
        grf=root / "walk_grf.mot",
        grf_right_vy="F2_vy",
        grf_left_vy="F1_vy",
        engine="builtin",
    )
    assert good.reports[0]["plate_side_fixes"] == []
    assert len(swapped.reports[0]["plate_side_fixes"]) >= 8
    a, b = good.dataset.frame, swapped.dataset.frame
    assert (a.heel_strike.to_numpy() == b.heel_strike.to_numpy()).all()


def test_pelvis_speed_disagreeing_with_manifest_warns(tmp_path: Path) -> None:
    root = _root(tmp_path)
    manifest = root / "MANIFEST.tsv"
    manifest.write_text(
        manifest.read_text().replace("overground walking\t1.2", "overground walking\t2.0")
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # collected in the result, not raised
        result = import_manifest(root, engine="builtin")
    assert result.dataset.frame.speed_mps.iloc[0] == pytest.approx(1.2, abs=0.05)
    assert result.reports[0]["warnings"]
    pattern = r"pelvis speed 1\.[12]\d m/s differs from the given 2\.00"
    assert [t for t, m in result.warnings if re.search(pattern, m)] == ["lab/s1/T1"]
    assert result.dataset.provenance["warnings"][0]["trial"] == "lab/s1/T1"
    out = tmp_path / "out"
    res = CliRunner().invoke(
        app, ["data", "import-opensim", str(root), "--out", str(out), "--engine", "builtin"]
    )
    assert res.exit_code == 0, res.output
    assert re.search(r"warning: lab/s1/T1: " + pattern, res.output)


def test_bad_engine_and_options(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="engine must be one of"):
        import_manifest(_root(tmp_path), engine="simbody")
    with pytest.raises(ValueError, match="sides"):
        import_manifest(tmp_path, sides=("middle",))


def test_opensim_engine_gives_the_same_dataset() -> None:
    pytest.importorskip("opensim")
    from tests.data.opensim._opensim_synth import SHARED

    if not SHARED.is_dir():
        pytest.skip(f"shared data not found at {SHARED}")
    base = SHARED / "SchreiberMoissenet2019/2014004"
    kw = {
        "grf": base / "grf/2014004_C4_02_grf.mot",
        "grf_right_vy": "ground_force_1_vy",
        "grf_left_vy": "ground_force_2_vy",
        "subject": "2014004",
    }
    ik, model = (
        base / "ik/2014004_C4_02_ik_fulltrial.mot",
        base / "model/2014004_scaledModelAdjusted.osim",
    )
    a = import_trial(ik, model, engine="builtin", **kw).dataset.frame  # type: ignore[arg-type]
    b = import_trial(ik, model, engine="opensim", **kw).dataset.frame  # type: ignore[arg-type]
    cols = ["shank_angle_sagittal_deg", "shank_angle_coronal_deg", "shank_angle_transverse_deg"]
    np.testing.assert_allclose(a[cols].to_numpy(), b[cols].to_numpy(), atol=1e-6)


def test_each_bad_file_is_skipped_with_its_reason(tmp_path: Path) -> None:
    root = _root(tmp_path)
    text = (root / "walk.mot").read_text().splitlines()
    (root / "trunc.mot").write_text("\n".join(text[:-40]) + "\n" + text[-40][:20] + "\n")
    (root / "broken.osim").write_text("<OpenSimDocument><Model name='x'>")
    rows = [
        ["lab", "s3", "trunc", "overground walking", "", "trunc.mot", "", "m.osim", "", ""],
        ["lab", "s3", "model", "overground walking", "", "walk.mot", "", "broken.osim", "", ""],
        [
            "lab",
            "s3",
            "grfcol",
            "overground walking",
            "",
            "walk.mot",
            "walk_grf.mot",
            "m.osim",
            "Fz_right",
            "F2_vy",
        ],
        ["lab", "s3", "task", "overground hopping", "", "walk.mot", "", "m.osim", "", ""],
        ["lab", "s3", "nospeed", "treadmill walking", "", "walk.mot", "", "m.osim", "", ""],
    ]
    with (root / "MANIFEST.tsv").open("a") as handle:
        handle.write("\n".join("\t".join(r) for r in rows) + "\n")
    result = import_manifest(root, engine="builtin")
    reasons = dict(result.skipped)
    assert "trunc.mot" in reasons["lab/s3/trunc"] and "truncated" in reasons["lab/s3/trunc"]
    assert "broken.osim" in reasons["lab/s3/model"] and "XML" in reasons["lab/s3/model"]
    assert "walk_grf.mot" in reasons["lab/s3/grfcol"] and "Fz_right" in reasons["lab/s3/grfcol"]
    assert "neither walking nor running" in reasons["lab/s3/task"]
    assert "without a speed" in reasons["lab/s3/nospeed"]
    assert set(result.dataset.frame.trial) == {"T1"}

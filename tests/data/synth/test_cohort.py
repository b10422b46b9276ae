"""Synthesis: schema, labels, determinism, regression, ramps, the virtual IMU."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from anklegait.data.dataset import Dataset, read_dataset, write_dataset
from anklegait.data.schema import IMU_COLUMNS, validate_frame
from anklegait.data.synth import DEFAULT_RAMPS, SpeedProfile, load_template, synthesize_cohort
from anklegait.data.synth.cohort import _TRIAL_GAP_S
from anklegait.data.synth.kinematics import CHAIN_COLUMNS, tibia_orientation
from anklegait.data.synth.variation import VariationModel
from anklegait.data.virtual_imu import TYPICAL_NOISE, VirtualImu


def _trial(ds: Dataset, subject: str, trial: str) -> pd.DataFrame:
    f = ds.frame
    return f[(f.subject == subject) & (f.trial == trial)].sort_values("time_s")


def test_default_cohort_layout():
    ds = synthesize_cohort(n_subjects=2, seed=0)
    f = ds.frame
    validate_frame(f)
    assert sorted(f.subject.unique()) == ["synth-01", "synth-02"]
    assert f.groupby("subject", observed=True).trial.nunique().tolist() == [18, 18]
    assert set(f.source.unique()) == {"synthetic"} and set(f.side.unique()) == {"right"}
    assert (f.sample_rate_hz == 100.0).all()
    strides = f[f.stride_valid].groupby(["subject", "trial"], observed=True).stride_index.nunique()
    constant = strides[[not t.startswith(("ramp", "steps")) for _, t in strides.index]]
    assert constant.min() >= 12 and constant.max() <= 18
    assert ds.provenance["source"] == "synthetic" and ds.provenance["seed"] == 0


def test_same_seed_same_cohort_other_seed_other_cohort(small_cohort: Dataset):
    again = synthesize_cohort(n_subjects=3, speeds_mps=(0.8, 1.5, 3.0), seed=7)
    pd.testing.assert_frame_equal(again.frame, small_cohort.frame)
    other = synthesize_cohort(n_subjects=3, speeds_mps=(0.8, 1.5, 3.0), seed=8)
    assert not np.allclose(other.frame.ankle_angle_deg, small_cohort.frame.ankle_angle_deg)


def test_regression_on_a_fixed_seed():
    """Pinned values of seed 3: a change here means the synthesis changed (re-pin only on
    purpose, e.g. after recalibrating the template)."""
    f = synthesize_cohort(n_subjects=1, speeds_mps=(1.25,), ramps=False, seed=3).frame
    got = [
        len(f),
        round(float(f.ankle_angle_deg.mean()), 3),
        round(float(f.shank_angle_sagittal_deg.std()), 3),
        int(f.heel_strike.sum()),
    ]
    assert got == pytest.approx(REGRESSION_SEED_3, abs=2e-3)


REGRESSION_SEED_3 = [1620, 1.097, 23.254, 15]  # template re-fitted on 13 subjects


def test_phase_speed_and_stride_labels(small_cohort: Dataset):
    t = _trial(small_cohort, "synth-02", "v1.50")
    valid = t.stride_valid.to_numpy()
    phase = t.phase_pct.to_numpy()
    assert (t.speed_mps == 1.5).all() and (t.task == "walk").all()
    wraps = np.flatnonzero(np.diff(phase) < -50) + 1
    np.testing.assert_array_equal(wraps, np.flatnonzero(t.heel_strike.to_numpy()))
    assert not valid[: wraps[0]].any() and not valid[wraps[-1] :].any()
    assert valid[wraps[0] : wraps[-1]].all()
    idx = t.stride_index.to_numpy()
    assert np.all(idx[~valid] == -1) and idx[valid].min() == 0
    assert np.all(np.diff(idx[valid]) >= 0)
    dphase = np.diff(phase)[np.diff(phase) > 0]
    cadence = np.median(dphase) / 100 * 100.0 * 60.0  # strides/min at 100 Hz
    expected = float(load_template().cadence_spm(np.array([1.5]))[0])
    assert 0.8 * expected < cadence < 1.2 * expected


def test_ankle_velocity_is_the_derivative_of_the_angle(small_cohort: Dataset):
    for trial in ("v0.80", "v3.00", DEFAULT_RAMPS[2].name, DEFAULT_RAMPS[3].name):
        t = _trial(small_cohort, "synth-01", trial)
        numeric = np.gradient(t.ankle_angle_deg.to_numpy(), t.time_s.to_numpy())
        err = numeric - t.ankle_velocity_dps.to_numpy()
        scale = np.sqrt(np.mean(t.ankle_velocity_dps.to_numpy() ** 2))
        assert np.sqrt(np.mean(err**2)) < 0.05 * scale, trial


def test_speed_label_follows_the_ramp(small_cohort: Dataset):
    prof = DEFAULT_RAMPS[0]
    t = _trial(small_cohort, "synth-03", prof.name)
    expected, _ = prof.evaluate(t.time_s.to_numpy())
    np.testing.assert_allclose(t.speed_mps.to_numpy(), expected)
    assert t.speed_mps.iloc[0] == prof.speeds_mps[0] and t.speed_mps.iloc[-1] == prof.speeds_mps[-1]
    # cadence follows: strides are shorter at the fast end
    hs = t.time_s.to_numpy()[t.heel_strike.to_numpy()]
    assert np.diff(hs)[-3:].mean() < 0.85 * np.diff(hs)[:3].mean()


def test_walk_run_ramp_switches_regime_within_a_stride(small_cohort: Dataset):
    t = _trial(small_cohort, "synth-01", DEFAULT_RAMPS[2].name)
    w = t.run_weight.to_numpy()
    assert w.min() == 0.0 and w.max() == 1.0
    rising = np.flatnonzero((w > 0) & (w < 1))
    assert 0 < rising.size < 2 * 100  # at most ~two late-swing blends at 100 Hz


def test_joint_columns_drive_the_imu_signals(small_cohort: Dataset):
    tpl = load_template()
    t = _trial(small_cohort, "synth-01", "v0.80")
    R = tibia_orientation(t[list(CHAIN_COLUMNS)].to_numpy(), tpl.walk.tibia_offset_zxy_deg)
    sig = VirtualImu().measure(R, t.time_s.to_numpy())
    for c in IMU_COLUMNS:
        np.testing.assert_allclose(t[c].to_numpy(), sig[c], atol=1e-3, err_msg=c)


def test_one_call_imu_equals_per_trial_measurement(small_cohort: Dataset):
    """The concatenated measurement (with a gap of _TRIAL_GAP_S between trials) gives the
    same rates at a trial's first and last samples as measuring the trial on its own."""
    assert _TRIAL_GAP_S >= 1e5
    tpl = load_template()
    for trial, regime in (("v3.00", tpl.run), ("v0.80", tpl.walk)):
        t = _trial(small_cohort, "synth-02", trial)
        R = tibia_orientation(t[list(CHAIN_COLUMNS)].to_numpy(), regime.tibia_offset_zxy_deg)
        sig = VirtualImu().measure(R, t.time_s.to_numpy())
        for c in IMU_COLUMNS:
            np.testing.assert_allclose(t[c].to_numpy()[[0, -1]], sig[c][[0, -1]], atol=1e-3)


def test_noise_model_is_seeded():
    imu = VirtualImu(noise=TYPICAL_NOISE)
    a = synthesize_cohort(n_subjects=1, speeds_mps=(1.0,), ramps=False, seed=1, imu=imu)
    b = synthesize_cohort(n_subjects=1, speeds_mps=(1.0,), ramps=False, seed=1, imu=imu)
    ideal = synthesize_cohort(n_subjects=1, speeds_mps=(1.0,), ramps=False, seed=1)
    pd.testing.assert_frame_equal(a.frame, b.frame)
    diff = a.frame.shank_rate_sagittal_dps - ideal.frame.shank_rate_sagittal_dps
    assert 0.2 < diff.std() < 2.0
    np.testing.assert_allclose(a.frame.ankle_angle_deg, ideal.frame.ankle_angle_deg)


def test_no_variation_gives_identical_subjects():
    tpl = load_template()
    zero = VariationModel.from_dict({k: v * 0 if not isinstance(v, list) else [0.0] * 8
                                     for k, v in VariationModel().to_dict().items()
                                     if k not in ("leg_length_mean_m", "stride_slow_speed_mps",
                                                  "stride_fast_speed_mps")})  # fmt: skip
    from dataclasses import replace

    flat = replace(
        tpl, walk=replace(tpl.walk, variation=zero), run=replace(tpl.run, variation=zero)
    )
    ds = synthesize_cohort(n_subjects=2, speeds_mps=(1.2,), ramps=False, seed=0, template=flat)
    a, b = _trial(ds, "synth-01", "v1.20"), _trial(ds, "synth-02", "v1.20")
    pa = a.phase_pct.to_numpy()
    order = np.argsort(pa[a.stride_valid.to_numpy()])
    ka = a.ankle_angle_deg.to_numpy()[a.stride_valid.to_numpy()][order]
    pb = b.phase_pct.to_numpy()[b.stride_valid.to_numpy()]
    kb = b.ankle_angle_deg.to_numpy()[b.stride_valid.to_numpy()]
    np.testing.assert_allclose(
        np.interp(pb, pa[a.stride_valid.to_numpy()][order], ka), kb, atol=0.5
    )


def test_custom_profiles_durations_and_bad_input():
    step = SpeedProfile("hold-then-step", (0.0, 3.0, 4.0, 10.0), (1.0, 1.0, 3.0, 3.0),
                        (False, True, False))  # fmt: skip
    ds = synthesize_cohort(n_subjects=1, speeds_mps=(2.5,), ramps=(step,), duration_s=9.0,
                           rate_hz=200.0, seed=0)  # fmt: skip
    f = ds.frame
    assert f[f.trial == "v2.50"].time_s.max() == pytest.approx(9.0 - 1 / 200)
    assert f[f.trial == "hold-then-step"].task.iloc[0] == "run"
    with pytest.raises(ValueError, match="n_subjects"):
        synthesize_cohort(n_subjects=0)
    with pytest.raises(ValueError, match="outside"):
        synthesize_cohort(n_subjects=1, speeds_mps=(12.0,))
    with pytest.raises(ValueError, match="times must start at 0"):
        SpeedProfile("bad", (1.0, 2.0), (1.0, 1.0))


def test_written_dataset_reads_back(tmp_path, small_cohort: Dataset):
    write_dataset(small_cohort, tmp_path / "ds")
    back = read_dataset(tmp_path / "ds")
    assert len(back.frame) == len(small_cohort.frame)
    assert back.provenance["generator"] == "anklegait.data.synth.synthesize_cohort"

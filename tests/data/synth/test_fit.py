"""Template fitting: recovery of a known template from synthetic recordings, errors."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from anklegait.data.dataset import Dataset
from anklegait.data.synth import load_template, synthesize_cohort
from anklegait.data.synth.fit import FitError, fit_template_to
from anklegait.data.synth.template import GaitTemplate, basis_rows
from anklegait.data.synth.variation import VariationModel

SPEEDS = (0.6, 1.0, 1.4, 1.8, 2.2, 3.0, 4.0, 5.0)


def _quiet(tpl: GaitTemplate, offset: tuple[float, float, float]) -> GaitTemplate:
    """The default template without variation and with a known tibia offset."""
    zero = {
        k: ([0.0] * 8 if isinstance(v, list) else 0.0)
        for k, v in VariationModel().to_dict().items()
    }
    for keep in ("leg_length_mean_m", "stride_slow_speed_mps", "stride_fast_speed_mps"):
        zero[keep] = VariationModel().to_dict()[keep]
    var = VariationModel.from_dict(zero)
    return replace(
        tpl,
        walk=replace(tpl.walk, variation=var, tibia_offset_zxy_deg=offset),
        run=replace(tpl.run, variation=var, tibia_offset_zxy_deg=offset),
    )


@pytest.fixture(scope="module")
def quiet_data() -> tuple[GaitTemplate, Dataset]:
    truth = _quiet(load_template(), (2.0, -1.0, 3.0))
    ds = synthesize_cohort(n_subjects=2, speeds_mps=SPEEDS, ramps=False, seed=0, template=truth)
    return truth, ds


def test_fit_recovers_a_known_template(quiet_data):
    truth, ds = quiet_data
    fitted, report = fit_template_to(ds, calibrate_iterations=0)
    assert any("walk:" in line for line in report)
    p = np.arange(100) / 100
    for v in SPEEDS:
        reg_t = truth.walk if v < 2 else truth.run
        reg_f = fitted.walk if v < 2 else fitted.run
        a = reg_t.evaluate(basis_rows(p, reg_t.n_harmonics), np.full(100, v))[0]
        b = reg_f.evaluate(basis_rows(p, reg_f.n_harmonics), np.full(100, v))[0]
        rms = np.sqrt(np.mean((a - b) ** 2, axis=1))
        assert rms.max() < 1.0, f"{v} m/s: joint RMS {np.round(rms, 2)}"
        cad_t, cad_f = truth.cadence_spm(np.array([v])), fitted.cadence_spm(np.array([v]))
        assert abs(cad_f[0] / cad_t[0] - 1) < 0.03
    for reg in (fitted.walk, fitted.run):
        np.testing.assert_allclose(reg.tibia_offset_zxy_deg, (2.0, -1.0, 3.0), atol=0.1)
    assert fitted.source["kind"] == "fitted to recordings"
    assert "synth-01/v1.00" in fitted.source["recordings"]


def test_fit_measures_subject_offsets():
    truth = load_template()
    ds = synthesize_cohort(n_subjects=8, speeds_mps=(1.0, 1.4, 3.0, 4.0), ramps=False, seed=2)
    fitted, _ = fit_template_to(ds, calibrate_iterations=0)
    for name in ("walk", "run"):
        want = getattr(truth, name).variation.subject_offset_sd_deg[3]  # ankle channel
        got = getattr(fitted, name).variation.subject_offset_sd_deg[3]
        assert 0.6 * want < got < 1.5 * want, f"{name}: ankle offset sd {got:.2f} vs {want:.2f}"


def test_missing_columns_are_named(quiet_data):
    _, ds = quiet_data
    frame = ds.frame.drop(columns=["knee_angle_deg", "hip_rotation_deg"])
    with pytest.raises(FitError, match=r"lack column\(s\) hip_rotation_deg, knee_angle_deg"):
        fit_template_to(Dataset(frame))


def test_too_few_strides_is_an_error(quiet_data):
    _, ds = quiet_data
    walk_only = ds.select(ds.frame["task"].astype(str) == "walk")
    with pytest.raises(FitError, match="regime 'run'"):
        fit_template_to(walk_only, calibrate_iterations=0)

"""The gait template: loading, validation, basis, derivatives, regimes, cadence."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from anklegait.data.synth.template import (
    JOINTS,
    GaitTemplate,
    TemplateError,
    basis_rows,
    fourier_basis,
    load_template,
)

ANKLE = JOINTS.index("ankle_angle")
KNEE = JOINTS.index("knee_angle")


def _curves(tpl: GaitTemplate, speed: float, n: int = 200) -> np.ndarray:
    p = np.arange(n) / n
    regime = tpl.walk if tpl.run_weight(np.array([speed]))[0][0] < 0.5 else tpl.run
    return regime.evaluate(basis_rows(p, tpl.n_harmonics), np.full(n, speed))[0]


def test_default_template_names_its_source():
    tpl = load_template()
    src = tpl.source
    assert src["kind"] == "fitted to recordings"
    assert any(r.startswith("subject01/Run_") for r in src["recordings"])
    assert src["command"].startswith("anklegait data fit-template")
    assert len(src["date"]) == 10


def test_json_round_trip(tmp_path: Path):
    tpl = load_template()
    back = load_template(tpl.save(tmp_path / "t.json"))
    np.testing.assert_allclose(back.run.coefficients, tpl.run.coefficients, atol=1e-6)
    assert back.walk.variation == tpl.walk.variation
    assert back.walk.cadence_poly == tpl.walk.cadence_poly


def test_malformed_template_names_the_field(tmp_path: Path):
    data = load_template().to_dict()
    del data["run"]["cadence_poly"]
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(data))
    with pytest.raises(TemplateError, match=r"bad.json: run: missing field 'cadence_poly'"):
        load_template(path)
    data = load_template().to_dict()
    data["walk"]["coefficients"] = [[1.0, 2.0]]
    path.write_text(json.dumps(data))
    with pytest.raises(TemplateError, match="coefficients must have shape"):
        load_template(path)
    path.write_text("{not json")
    with pytest.raises(TemplateError, match="invalid JSON"):
        load_template(path)


def test_basis_rows_match_the_direct_basis():
    p = np.random.default_rng(0).uniform(-0.2, 1.2, 500)
    direct, _ = fourier_basis(p, 8)
    np.testing.assert_allclose(basis_rows(p, 8), direct.T, atol=1e-12)


def test_analytic_derivatives_match_finite_differences():
    regime = load_template().walk
    rng = np.random.default_rng(1)
    p, v = rng.uniform(0, 1, 300), rng.uniform(0.4, 2.0, 300)
    h, k = 1e-5, regime.n_harmonics

    def ev(pp: np.ndarray, vv: np.ndarray) -> tuple[np.ndarray, ...]:
        return regime.evaluate(basis_rows(pp, k), vv)

    _, _, dq_dp, dq_dv, dm_dv = ev(p, v)
    num_p = (ev(p + h, v)[0][ANKLE] - ev(p - h, v)[0][ANKLE]) / (2 * h)
    num_v = (ev(p, v + h)[0][ANKLE] - ev(p, v - h)[0][ANKLE]) / (2 * h)
    num_m = (ev(p, v + h)[1][ANKLE] - ev(p, v - h)[1][ANKLE]) / (2 * h)
    np.testing.assert_allclose(dq_dp, num_p, rtol=1e-6, atol=1e-4)
    np.testing.assert_allclose(dq_dv, num_v, rtol=1e-6, atol=1e-4)
    np.testing.assert_allclose(dm_dv, num_m, rtol=1e-6, atol=1e-4)


def test_walk_run_transition_around_two_metres_per_second():
    tpl = load_template()
    w, _ = tpl.run_weight(np.array([0.5, 1.8, 1.89, 1.95, 2.0, 3.0]))
    np.testing.assert_allclose(w[[0, 1, 2]], 0.0)
    assert 0.0 < w[3] < 1.0
    np.testing.assert_allclose(w[[4, 5]], 1.0)


def test_cadence_rises_with_speed():
    tpl = load_template()
    walk = tpl.cadence_spm(np.array([0.5, 1.0, 1.5]))
    run = tpl.cadence_spm(np.array([2.5, 5.0]))
    assert np.all(np.diff(walk) > 0) and run[1] > run[0]
    assert 20 < walk[0] < 50 and 45 < walk[2] < 75 and 75 < run[1] < 110


def test_coefficients_vary_smoothly_and_clamp_outside_the_data():
    tpl = load_template()
    for v in (0.5, 1.0, 1.5, 2.5, 3.5, 4.5):
        step = np.abs(_curves(tpl, v + 0.02) - _curves(tpl, v)).max()
        assert step < 1.0, f"curves jump by {step:.2f} deg between {v} and {v + 0.02} m/s"
    np.testing.assert_allclose(_curves(tpl, 6.0), _curves(tpl, tpl.run.speed_max_mps))


def test_slow_walking_still_looks_like_walking():
    tpl = load_template()
    slow, walk, run = _curves(tpl, 0.5), _curves(tpl, 1.25), _curves(tpl, 3.5)
    # a walking knee: straight-ish at heel strike, swing peak well below running's
    assert slow[KNEE, 0] < 15 and slow[KNEE].max() < run[KNEE].max() - 20
    for joint in (ANKLE, KNEE):
        to_walk = np.sqrt(np.mean((slow[joint] - walk[joint]) ** 2))
        to_run = np.sqrt(np.mean((slow[joint] - run[joint]) ** 2))
        assert to_walk < to_run

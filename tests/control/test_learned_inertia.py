"""The learned (repetitive) inertial feed-forward: converges, is causal, warms up on the
template, and reaches the controllers that use an inertial term."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from anklegait.control.controllers import (
    ControllerError,
    Impedance,
    PidFeedForward,
    fitted,
)
from anklegait.control.controllers.base import LoopContext
from anklegait.control.controllers.learned import (
    LearnedInertia,
    LearnedInertiaError,
    learned_acceleration,
)
from anklegait.control.controllers.plans import references
from anklegait.control.fieldtest import FieldTestConfig, FieldTestError, fitted_controller
from anklegait.control.kernel import TAU_FF
from anklegait.control.reference import phase_rate_pct_s, template
from anklegait.sim.ankle_load import load_ankle_load
from anklegait.sim.components import default_prosthesis

FRAME_HZ = 100.0
STRIDE_S = 1.1


def _sines(strides: float) -> tuple[np.ndarray, ...]:
    """An exactly periodic reference (rad) in phase, its true acceleration (rad/s²)."""
    t = np.arange(round(strides * STRIDE_S * FRAME_HZ)) / FRAME_HZ
    w = 2 * np.pi / STRIDE_S
    angle = 0.2 * np.sin(w * t) + 0.05 * np.sin(2 * w * t + 0.3)
    acc = -0.2 * w**2 * np.sin(w * t) - 0.2 * w**2 * np.sin(2 * w * t + 0.3)
    phase = np.mod(t / STRIDE_S * 100.0, 100.0)
    return t, angle, acc, phase, np.full(t.size, 100.0 / STRIDE_S)


@pytest.mark.parametrize("smoothing", [0.0, 1.0, 2.0])
def test_periodic_reference_converges_to_its_true_acceleration(smoothing: float) -> None:
    """After the warm-up the learned acceleration of two harmonics in phase is the true one
    (by hand: −A ω² sin ωt − 4 B ω² sin 2ωt) within 4 % of its peak, at the frame's phase and
    one frame ahead; nothing before two strides of phase."""
    t, angle, acc, phase, rate = _sines(6.0)
    spec = LearnedInertia(smoothing_bins=smoothing)
    a0, a1, ready = learned_acceleration(angle, phase, rate, np.ones(t.size, bool), FRAME_HZ,
                                         spec)  # fmt: skip
    first = int(np.flatnonzero(ready)[0])
    assert 2.0 * STRIDE_S * FRAME_HZ - 2 <= first <= 2.0 * STRIDE_S * FRAME_HZ + 2
    assert not ready[:first].any() and ready[first:].all()
    w, t1 = 2 * np.pi / STRIDE_S, t + 0.01
    ahead = -0.2 * w**2 * (np.sin(w * t1) + np.sin(2 * w * t1 + 0.3))
    peak = np.abs(acc).max()
    assert np.abs(a0[ready] - acc[ready]).max() < 0.04 * peak
    assert np.abs(a1[ready] - ahead[ready]).max() < 0.04 * peak


def test_never_uses_a_later_frame() -> None:
    """Changing one frame (its angle, or its validity) changes nothing before it."""
    t, angle, _, phase, rate = _sines(5.0)
    ok = np.ones(t.size, bool)
    base = learned_acceleration(angle, phase, rate, ok, FRAME_HZ, LearnedInertia())
    k = 400
    bumped = angle.copy()
    bumped[k] += 0.3
    stale = ok.copy()
    stale[k] = False
    spec = LearnedInertia()
    for out in (learned_acceleration(bumped, phase, rate, ok, FRAME_HZ, spec),
                learned_acceleration(angle, phase, rate, stale, FRAME_HZ, spec)):  # fmt: skip
        for a, b in zip(base, out, strict=True):
            np.testing.assert_array_equal(a[:k], b[:k])
        assert not np.array_equal(base[0][k:], out[0][k:])


def _ctx(strides: float = 5.0, speed: float = 1.2) -> LoopContext:
    """A run whose estimates follow the load model's template exactly."""
    load = load_ankle_load()
    rate = float(phase_rate_pct_s(load, np.array([speed]))[0])
    n = round(strides * 100.0 / rate * FRAME_HZ)
    ph = np.mod(np.arange(n) / FRAME_HZ * rate, 100.0)
    ang, vel = template(load, ph, np.full(n, speed))
    est = np.column_stack([ph, np.full(n, speed), ang, vel])
    return LoopContext(default_prosthesis("sea"), load, 75.0, est, 0.02, n * 10)


def test_references_are_causal_and_warm_up_on_the_template() -> None:
    """Through :func:`references` (preview, middle level, governor): the learned
    acceleration equals the template's until two strides of phase have passed, differs
    after, and a later frame's angle changes no earlier driver period."""
    ctx = _ctx()
    tmpl = references(ctx, 0.03, governed=True)
    lrn = references(ctx, 0.03, governed=True, inertial="learned")
    frames_per_stride = 100.0 / float(phase_rate_pct_s(ctx.load, np.array([1.2]))[0]) * FRAME_HZ
    warm = int(2 * frames_per_stride) * ctx.per - ctx.per
    np.testing.assert_array_equal(tmpl.acceleration_rad_s2[:warm], lrn.acceleration_rad_s2[:warm])
    assert not np.allclose(tmpl.acceleration_rad_s2[warm + 2 * ctx.per :],
                           lrn.acceleration_rad_s2[warm + 2 * ctx.per :])  # fmt: skip
    est = ctx.estimates.copy()
    k = 350
    est[k, 2] += 5.0
    later = references(dataclasses.replace(ctx, estimates=est), 0.03, True, "learned")
    np.testing.assert_array_equal(lrn.acceleration_rad_s2[: k * ctx.per],
                                  later.acceleration_rad_s2[: k * ctx.per])  # fmt: skip
    assert not np.array_equal(lrn.acceleration_rad_s2, later.acceleration_rad_s2)


def test_learned_tracks_the_template_it_is_shown() -> None:
    """Shown the template itself, the learned acceleration is the template's (RMS within 15 %
    of the template's RMS: the template's own 0.5 % central difference and the smoothing)."""
    ctx = _ctx(6.0)
    tmpl = references(ctx, 0.0, governed=False).acceleration_rad_s2
    lrn = references(ctx, 0.0, governed=False, inertial="learned").acceleration_rad_s2
    tail = slice(tmpl.size // 2, None)
    err = np.sqrt(np.mean((lrn[tail] - tmpl[tail]) ** 2))
    assert err < 0.15 * np.sqrt(np.mean(tmpl[tail] ** 2))


def test_the_parameter_reaches_the_controllers_plan() -> None:
    """``inertial`` is a parameter (get_params, with the profile's fields), goes through
    ``fitted`` and the field test's config, and changes the plan's feed-forward."""
    for cls in (PidFeedForward, Impedance):
        params = cls(inertial="learned").get_params()
        assert params["inertial"] == "learned" and params["smoothing_bins"] >= 0
    ctx = _ctx()
    a = Impedance(optimise=False).fit(ctx.prosthesis).plan(ctx)
    b = Impedance(optimise=False, inertial="learned").fit(ctx.prosthesis).plan(ctx)
    assert a.law is not None and b.law is not None
    assert not np.allclose(a.law.aux[:, TAU_FF], b.law.aux[:, TAU_FF])
    p = default_prosthesis("rigid")
    ff = fitted("pid-ff", p, 75.0, "output", None, "learned")
    assert ff.get_params()["inertial"] == "learned"
    with pytest.raises(ControllerError, match="inertial"):
        fitted("pid", p, 75.0, "output", None, "learned")
    cfg = FieldTestConfig(actuator="sea", controller="impedance", inertial="learned")
    with pytest.MonkeyPatch.context() as mp:
        seen: list[tuple[object, ...]] = []
        import anklegait.control.fieldtest as ft

        mp.setattr(ft, "fitted", lambda *args: seen.append(args) or Impedance())
        fitted_controller(cfg)
    assert seen[0][-1] == "learned"


def test_bad_values_are_refused() -> None:
    with pytest.raises(LearnedInertiaError, match="bins"):
        LearnedInertia(bins=4)
    with pytest.raises(LearnedInertiaError, match="memory"):
        LearnedInertia(memory_strides=0.0)
    with pytest.raises(LearnedInertiaError, match="smoothing"):
        LearnedInertia(smoothing_bins=-1.0)
    with pytest.raises(ControllerError, match="inertial"):
        references(_ctx(1.0), 0.0, governed=False, inertial="psychic")
    with pytest.raises(FieldTestError, match="inertial"):
        FieldTestConfig(controller="pid", inertial="learned")
    with pytest.raises(FieldTestError, match="inertial"):
        FieldTestConfig(controller="impedance", inertial="future")

"""The seed's prosthesis field test (§IV.C, Fig. 6) on the plant model.

Per run: a synthetic-cohort trial at a constant speed (IMU signals + labels, seeded) → the
high-level estimator (100 Hz: the trained network through the runtime, or the label replay)
→ the controller (:mod:`anklegait.control.controllers`: the seed's PID or the field's
controllers; the middle level's rate limit and ±50° inside it) → the 1 kHz driver loop →
the plant, loaded in stance by the biological ankle moment × body mass (swing: only
the foot's inertia, which the plant carries). Measured as the paper did: angle from the
encoder, torque from (motor current − idle current) × Kt × ratio (the idle current calibrated
without load as a function of motion, :mod:`anklegait.control.torquemeter`; the seed's
constant idle current beside it; with the SEA also from the spring deflection), power =
torque × encoder speed; compared with the biological reference (angle: the trial's labels;
torque: the moment template at the true phase and speed), and the angle also against the
estimator's own reference (``vs_reference.*``: the seed's definition, its "Bio" curve being
the network's output).
"""

from __future__ import annotations

import dataclasses
import functools
import itertools
import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from anklegait.control.controllers import CONTROLLERS, Controller, fitted
from anklegait.control.controllers.learned import INERTIAL_CHOICES
from anklegait.control.controllers.optimise import TRAINING_SEEDS
from anklegait.control.estimator import GaitEstimator, load_streaming_estimator
from anklegait.control.servo import ServoTrace, run_servo
from anklegait.control.torquemeter import constant_idle_torque_nm, current_torque_nm, fit_idle_model
from anklegait.control.trial import (
    DRIVER_RATE_HZ,
    WARMUP_CYCLES,
    Trial,
    estimates_of,
    estimator_latency_s,
    make_trial,
    own_reference_deg,
    replay_estimator,
    walk,
)
from anklegait.control.tuning import FEEDBACKS, Tuning, tuned
from anklegait.errors import AnkleGaitError
from anklegait.runtime.normative import STAGE2_CHOICES
from anklegait.sim.ankle_load import AnkleLoad, load_ankle_load
from anklegait.sim.components import ActuatorKind, Prosthesis, default_prosthesis
from anklegait.sim.plant import Plant

Array = NDArray[np.float64]

#: Field-test speeds of the seed (m/s): walking, running, sprinting.
PAPER_SPEEDS = (1.2, 3.2, 3.9)
#: Default body mass (kg). ASSUMPTION: 75 kg (the load template is per kg).
DEFAULT_BODY_MASS_KG = 75.0
#: The seed's own field-test figures (§IV.C).
PAPER_FIGURES = {
    "delay_pct_cycle": "up to 3",
    "peak_angle_error_pct": "-5 (5 % low)",
    "torque_rms_error_pct": "up to 3",
    "torque_peak_error_pct": "0 (identical)",
    "power_peak_error_pct": "0 (identical)",
}
ESTIMATORS = ("replay", "network")
#: What the torque controllers' gains are fitted on (``FieldTestConfig.fit_on``).
FIT_ON = ("replay", "network")
THERMAL_HORIZON_S = 600.0


class FieldTestError(AnkleGaitError):
    """A field-test parameter out of range."""


@dataclass(frozen=True)
class FieldTestConfig:
    """One run: speed (m/s), actuator, gait cycles analysed, seed, body mass (kg)."""

    speed_mps: float = 1.2
    actuator: ActuatorKind = "rigid"
    cycles: int = 30
    seed: int = 0
    body_mass_kg: float = DEFAULT_BODY_MASS_KG
    #: SEA stack stiffness (Nm/°) overriding the seed's stack; None = the component default.
    stiffness_nm_per_deg: float | None = None
    #: Plant torque constant (Nm/A); None = the component default (1/KV100).
    kt_nm_per_a: float | None = None
    #: Teeth of the belt's ankle pulley (the motor pulley has 18); None = the seed's 83.
    belt_driven_teeth: int | None = None
    #: Battery voltage (V); None = the seed's 24 V.
    bus_voltage_v: float | None = None
    #: Kt used to turn current into torque (as the paper did); None = the plant's.
    measurement_kt_nm_per_a: float | None = None
    #: The label replay's delay (s), the latency it states to the controller.
    estimator_delay_s: float = 0.02
    #: The label replay's smooth angle noise (deg, sd; its velocity noise is 10 °/s per °):
    #: 1° stands for a good estimator, 0 isolates the actuator.
    replay_noise_deg: float = 1.0
    #: The controller, by name (:data:`anklegait.control.controllers.CONTROLLERS`).
    controller: str = "pid"
    #: "replay" (the label-replay stand-in) or "network" (``model_path`` through the
    #: runtime's streaming estimator); None = "network" when a model is given, else replay.
    estimator: str | None = None
    #: A trained model (folder or runtime ``.npz``) for the runtime streaming estimator.
    model_path: str | None = None
    #: SEA position loop: "output" (ankle = encoder − deflection) or "motor" (encoder only).
    sea_feedback: str = "output"
    #: The network estimator's stage 2: "network" (default) or "normative" (the model
    #: folder's normative table at the network's phase and speed, ``runtime.normative``).
    stage2: str = "network"
    #: What the torque controllers' (cascade, impedance) gains are fitted on: "replay" (the
    #: label replay of the training trials, against the biological angle) or "network"
    #: (this run's model's causal estimates of the same training trials, against the
    #: reference it gives). The PID controllers have no fitted gains and ignore it.
    fit_on: str = "replay"
    #: The inertial feed-forward's acceleration (pid-ff, cascade, impedance): "template"
    #: (the load model's at the estimated phase) or "learned" (from the reference's own
    #: past strides, :mod:`anklegait.control.controllers.learned`).
    inertial: str = "template"

    def __post_init__(self) -> None:
        if not 0.3 <= self.speed_mps <= 6.0:
            raise FieldTestError(f"speed: must be 0.3-6 m/s, got {self.speed_mps}")
        if self.actuator not in ("rigid", "sea"):
            raise FieldTestError(f"actuator: must be 'rigid' or 'sea', got {self.actuator!r}")
        if not 1 <= self.cycles <= 2000:
            raise FieldTestError(f"cycles: must be 1-2000, got {self.cycles}")
        if self.sea_feedback not in FEEDBACKS:
            raise FieldTestError(
                f"sea feedback: must be one of {FEEDBACKS}, got {self.sea_feedback!r}"
            )
        if not 20.0 <= self.body_mass_kg <= 200.0:
            raise FieldTestError(f"body mass: must be 20-200 kg, got {self.body_mass_kg}")
        if self.belt_driven_teeth is not None and not 18 <= self.belt_driven_teeth <= 400:
            raise FieldTestError(f"belt driven teeth: must be 18-400, got {self.belt_driven_teeth}")
        if not 0.0 <= self.replay_noise_deg <= 20.0:
            raise FieldTestError(f"replay noise: must be 0-20 deg, got {self.replay_noise_deg}")
        if self.bus_voltage_v is not None and not 6.0 <= self.bus_voltage_v <= 100.0:
            raise FieldTestError(f"bus voltage: must be 6-100 V, got {self.bus_voltage_v}")
        self._check_choices()

    def _check_choices(self) -> None:
        if self.controller not in CONTROLLERS:
            raise FieldTestError(
                f"controller: must be one of {', '.join(CONTROLLERS)}, got {self.controller!r}"
            )
        if self.estimator is None:
            kind = "replay" if self.model_path is None else "network"
            object.__setattr__(self, "estimator", kind)
        if self.estimator not in ESTIMATORS:
            raise FieldTestError(f"estimator: must be one of {ESTIMATORS}, got {self.estimator!r}")
        if self.estimator == "network" and self.model_path is None:
            raise FieldTestError("estimator: 'network' needs a model (--model PATH)")
        if self.stage2 not in STAGE2_CHOICES:
            raise FieldTestError(
                f"stage2: must be {' or '.join(STAGE2_CHOICES)}, got {self.stage2!r}"
            )
        if self.stage2 != "network" and self.estimator != "network":
            raise FieldTestError("stage2: 'normative' needs the network estimator (--model)")
        if self.fit_on not in FIT_ON:
            raise FieldTestError(f"fit on: must be one of {FIT_ON}, got {self.fit_on!r}")
        if self.fit_on == "network" and (self.estimator != "network" or self.stage2 != "network"):
            raise FieldTestError("fit on: 'network' needs the network estimator, stage 2 network")
        if self.inertial not in INERTIAL_CHOICES:
            raise FieldTestError(
                f"inertial: must be one of {INERTIAL_CHOICES}, got {self.inertial!r}"
            )
        takes = "inertial" in CONTROLLERS[self.controller].param_names()
        if self.inertial != "template" and not takes:
            raise FieldTestError(f"inertial: {self.controller!r} has no inertial feed-forward")
        if self.seed in TRAINING_SEEDS:
            raise FieldTestError(
                f"seed: {self.seed} is reserved for the controllers' training strides "
                "(anklegait.control.controllers.optimise.TRAINING_SEEDS); never scored"
            )

    def prosthesis(self) -> Prosthesis:
        """The drive train this run uses."""
        p = default_prosthesis(self.actuator)
        if self.actuator == "sea" and self.stiffness_nm_per_deg is not None:
            p = p.with_spring(self.stiffness_nm_per_deg)
        if self.kt_nm_per_a is not None:
            p = p.with_kt(self.kt_nm_per_a)
        if self.belt_driven_teeth is not None:
            p = p.with_belt(self.belt_driven_teeth)
        if self.bus_voltage_v is not None:
            p = p.with_bus_voltage(self.bus_voltage_v)
        return p


@dataclass(frozen=True)
class PhaseCurves:
    """Mean over the analysed strides on 100 phase bins (plantarflexion-positive torque)."""

    phase_pct: Array
    bio_angle_deg: Array
    angle_deg: Array
    bio_torque_nm: Array
    torque_nm: Array
    bio_power_w: Array
    power_w: Array


@dataclass
class FieldTestResult:
    """Metrics (``metrics``), phase curves, the fitted controller, the parameters a run
    used and its driver-loop trace."""

    config: FieldTestConfig
    metrics: dict[str, float]
    curves: PhaseCurves
    controller: Controller
    used: dict[str, Any] = field(default_factory=dict)
    trace: ServoTrace | None = None

    @property
    def tuning(self) -> Tuning:
        """The PID tuning the loop ran (the SEA's inner loop for the torque controllers)."""
        t = getattr(self.controller, "tuning_", None) or getattr(
            self.controller, "inner_tuning_", None
        )
        if t is None:
            raise FieldTestError(f"{self.controller.name}: no PID tuning")
        return t


@functools.lru_cache(maxsize=32)
def idle_current_a(p: Prosthesis, speed_rad_s: float = 2.0) -> float:
    """The paper's idle current: mean |current| driving the unloaded actuator at constant
    ankle speed (a calibration run on the plant)."""
    g = tuned(p).gains
    n = 1500
    t = np.arange(150) / 100.0
    plant = Plant(p)
    tr = run_servo(plant, g, speed_rad_s * t - 0.5, np.full(t.size, speed_rad_s), np.zeros(n))
    return float(np.mean(np.abs(tr.current_a[500:])))


def _estimator(cfg: FieldTestConfig, trial: Trial, given: GaitEstimator | None) -> GaitEstimator:
    if given is not None:
        return given
    if cfg.estimator == "network":
        return load_streaming_estimator(cfg.model_path, stage2=cfg.stage2)
    return replay_estimator(trial, cfg.estimator_delay_s, cfg.replay_noise_deg)


def fitted_controller(cfg: FieldTestConfig) -> Controller:
    """The run's controller, fitted to its drive train and wearer (cached per process:
    the fit is deterministic); with ``fit_on="network"`` on the run's model's estimates."""
    model = cfg.model_path if cfg.fit_on == "network" else None
    return fitted(cfg.controller, cfg.prosthesis(), cfg.body_mass_kg, cfg.sea_feedback, model,
                  cfg.inertial)  # fmt: skip


def run_field_test(
    cfg: FieldTestConfig,
    load: AnkleLoad | None = None,
    estimator: GaitEstimator | None = None,
) -> FieldTestResult:
    """Run one field test; see the module docstring."""
    p = cfg.prosthesis()
    load = load if load is not None else load_ankle_load()
    trial = make_trial(cfg.speed_mps, cfg.cycles, cfg.seed, cfg.body_mass_kg, load)
    est = _estimator(cfg, trial, estimator)
    estimates = estimates_of(est, trial)
    ctrl = fitted_controller(cfg)
    t0 = time.process_time()
    w = walk(p, ctrl, trial, load, cfg.body_mass_kg, estimates, estimator_latency_s(est))
    cpu = time.process_time() - t0
    tr = w.trace
    i_idle = idle_current_a(p)
    kt_meas = cfg.measurement_kt_nm_per_a or p.motor.torque_constant_nm_per_a
    own = own_reference_deg(p, estimates, tr.ref_rad.size, trial.per)
    metrics, curves = _evaluate(cfg, p, tr, trial, own, i_idle, kt_meas)
    n = tr.ref_rad.size
    metrics["realtime_factor"] = float(n / DRIVER_RATE_HZ / max(cpu, 1e-9))
    metrics["loop_cpu_s"] = cpu
    metrics["governor_min_scale"] = float(np.min(w.plan.scale))
    metrics.update(_energy(cfg, p, w.plant, metrics["strides"], n / DRIVER_RATE_HZ))
    gains = w.plan.gains
    used = {
        "torque_constant_nm_per_a": p.motor.torque_constant_nm_per_a,
        "measurement_kt_nm_per_a": kt_meas,
        "idle_current_a": i_idle,
        "idle_model": dataclasses.asdict(fit_idle_model(p)),
        "ratio": p.ratio,
        "stiffness_nm_per_deg": None
        if p.spring.rigid
        else p.spring.stiffness_nm_per_rad * math.pi / 180.0,
        "controller": ctrl.name,
        "controller_params": ctrl.get_params(),
        "estimator": cfg.estimator if estimator is None else "given",
        "estimator_name": getattr(est, "name", type(est).__name__),
        "estimator_latency_s": estimator_latency_s(est),
        "gains": gains,
        "feedback": ctrl_feedback(ctrl, w.plan.feedback),
        "body_mass_kg": cfg.body_mass_kg,
    }
    return FieldTestResult(cfg, metrics, curves, ctrl, used, trace=tr)


def ctrl_feedback(ctrl: Controller, code: str) -> str:
    """What the PID closes on, in words (the tuning's description)."""
    t = getattr(ctrl, "tuning_", None) or getattr(ctrl, "inner_tuning_", None)
    return t.feedback if t is not None else code


def _strides(phase: Array, start: int) -> list[tuple[int, int]]:
    hs = np.flatnonzero(np.diff(phase) < -50.0) + 1
    hs = hs[hs >= start]
    return [(int(a), int(b)) for a, b in itertools.pairwise(hs)]


def _xcorr_lag(a: Array, b: Array, max_lag: int) -> float:
    """Lag (samples, > 0 when ``a`` trails ``b``) of the cross-correlation peak, refined
    by a parabola through the three best lags."""
    from scipy.fft import irfft, next_fast_len, rfft

    a = a - a.mean()
    b = b - b.mean()
    # circular correlation on a length with room for the lags asked: the same values at
    # those lags as the full linear correlation, on half the transform
    size = next_fast_len(a.size + max_lag + 1, real=True)
    circ = irfft(rfft(a, size) * np.conj(rfft(b, size)), size)  # index j ↔ lag j (mod size)
    lags = np.arange(-max_lag, max_lag + 1)
    c = circ[lags % size]
    i = int(np.argmax(c))
    if 0 < i < c.size - 1:
        den = c[i - 1] - 2 * c[i] + c[i + 1]
        off = 0.5 * (c[i - 1] - c[i + 1]) / den if den != 0 else 0.0
    else:
        off = 0.0
    return float(lags[i] + off)


def _peak_err(x: Array, ref: Array, strides: list[tuple[int, int]], absolute: bool) -> float:
    f = np.abs if absolute else (lambda v: v)
    px = np.mean([f(x[a:b]).max() for a, b in strides])
    pr = np.mean([f(ref[a:b]).max() for a, b in strides])
    return float((px - pr) / pr * 100.0)


def _rms_pct(x: Array, ref: Array) -> float:
    return float(np.sqrt(np.mean((x - ref) ** 2)) / np.abs(ref).max() * 100.0)


def _evaluate(
    cfg: FieldTestConfig,
    p: Prosthesis,
    tr: ServoTrace,
    trial: Trial,
    own_ref_deg: Array,
    i_idle: float,
    kt_meas: float,
) -> tuple[dict[str, float], PhaseCurves]:
    dt = 1.0 / DRIVER_RATE_HZ
    stride_s = trial.stride_s
    strides = _strides(trial.phase_pct, round(WARMUP_CYCLES * stride_s / dt))[: cfg.cycles]
    if not strides:
        raise FieldTestError("field test: no complete stride after the warm-up")
    a, b = strides[0][0], strides[-1][1]
    sl = slice(a, b)
    ang = np.rad2deg(tr.measured_ankle_rad[sl])
    bio = trial.bio_angle_deg[sl]
    bio_torque = trial.bio_torque_nm
    torque_cur = current_torque_nm(tr, p, kt_meas)
    torque_const = constant_idle_torque_nm(tr, p, kt_meas, i_idle)
    torque_spr = -p.spring.stiffness_nm_per_rad * tr.deflection_rad if not p.spring.rigid else None
    w_meas = np.gradient(tr.measured_ankle_rad, dt)
    w_meas = np.convolve(w_meas, np.ones(5) / 5, mode="same")
    pw = torque_cur * -w_meas
    bio_pw = bio_torque * -trial.bio_velocity_rad_s
    rel = [(s - a, e - a) for s, e in strides]
    stride_mean = float(np.mean([e - s for s, e in strides]) * dt)
    m = {
        "speed_mps": cfg.speed_mps,
        "strides": float(len(strides)),
        "stride_time_s": stride_mean,
        **_tracking(ang, bio, rel, stride_s, stride_mean, dt),
        "torque_rms_error_pct": _rms_pct(torque_cur[sl], bio_torque[sl]),
        "torque_rms_error_pct_constant_idle": _rms_pct(torque_const[sl], bio_torque[sl]),
        "torque_peak_error_pct": _peak_err(torque_cur[sl], bio_torque[sl], rel, absolute=False),
        "power_rms_error_pct": _rms_pct(pw[sl], bio_pw[sl]),
        "power_peak_error_pct": _peak_err(pw[sl], bio_pw[sl], rel, absolute=False),
        "peak_torque_nm": float(torque_cur[sl].max()),
        "bio_peak_torque_nm": float(bio_torque[sl].max()),
        "peak_power_w": float(pw[sl].max()),
        "bio_peak_power_w": float(bio_pw[sl].max()),
        "work_fraction_delivered": _work_fraction(tr, trial, sl),
        "estimator_angle_rms_error_deg": float(np.sqrt(np.mean((own_ref_deg[sl] - bio) ** 2))),
        "peak_current_a": float(np.abs(tr.current_a[sl]).max()),
        "rms_current_a": float(np.sqrt(np.mean(tr.current_a[sl] ** 2))),
        "peak_motor_power_w": float(
            np.max(
                p.motor.torque_constant_nm_per_a * tr.current_a[sl] * tr.motor_velocity_rad_s[sl]
            )
        ),
        "voltage_saturated_pct": float(
            np.mean(np.abs(tr.voltage_v[sl]) >= 0.999 * p.battery.voltage_v) * 100.0
        ),
        "current_saturated_pct": float(
            np.mean(np.abs(tr.current_a[sl]) >= 0.999 * p.peak_current_a) * 100.0
        ),
    }
    if torque_spr is not None:
        m["spring_torque_rms_error_pct"] = _rms_pct(torque_spr[sl], bio_torque[sl])
        m["peak_deflection_deg"] = float(np.rad2deg(np.abs(tr.deflection_rad[sl]).max()))
    own = _tracking(ang, own_ref_deg[sl], rel, stride_s, stride_mean, dt)
    m.update({f"vs_reference.{k}": v for k, v in own.items()})
    curves = _curves(trial.phase_pct[sl], bio, ang, bio_torque[sl], torque_cur[sl], bio_pw[sl],
                     pw[sl])  # fmt: skip
    return m, curves


def _tracking(
    ang: Array, ref: Array, rel: list[tuple[int, int]], stride_s: float, stride_mean: float,
    dt: float,
) -> dict[str, float]:  # fmt: skip
    """Delay (% of the cycle), peak error (%) and RMS error (deg) of ``ang`` against ``ref``."""
    lag = _xcorr_lag(ang, ref, round(0.2 * stride_s / dt))
    return {
        "delay_pct_cycle": lag * dt / stride_mean * 100.0,
        "peak_angle_error_pct": _peak_err(ang, ref, rel, absolute=True),
        "angle_rms_error_deg": float(np.sqrt(np.mean((ang - ref) ** 2))),
    }


def _work_fraction(tr: ServoTrace, trial: Trial, sl: slice) -> float:
    """Positive work the prosthesis did on the wearer's load over the analysed strides, as
    a fraction of the biological ankle's positive work over the same strides."""
    dt = 1.0 / DRIVER_RATE_HZ
    delivered = np.maximum(-trial.load_nm[sl] * tr.ankle_velocity_rad_s[sl], 0.0).sum() * dt
    bio = np.maximum(-trial.bio_torque_nm[sl] * trial.bio_velocity_rad_s[sl], 0.0).sum() * dt
    return float(delivered / bio) if bio > 0 else math.nan


def _curves(phase: Array, *series: Array) -> PhaseCurves:
    bins = np.minimum((phase).astype(int), 99)
    cnt = np.maximum(np.bincount(bins, minlength=100), 1)
    means = [np.bincount(bins, weights=s, minlength=100) / cnt for s in series]
    return PhaseCurves(np.arange(100, dtype=np.float64) + 0.5, *means)


def _energy(
    cfg: FieldTestConfig, p: Prosthesis, plant: Plant, strides: float, sim_s: float
) -> dict[str, float]:
    led = plant.ledger
    stride_count = sim_s / _stride_time(cfg)
    neg = led.electrical_positive_j - led.electrical_j
    battery_j = led.electrical_positive_j - p.battery.regen_fraction * neg
    per_stride = battery_j / stride_count
    power = battery_j / sim_s + p.battery.electronics_power_w
    hours = p.battery.energy_j / power / 3600.0
    mean_cu = led.copper_j / sim_s
    return {
        "energy_per_stride_j": per_stride,
        "electrical_positive_per_stride_j": led.electrical_positive_j / stride_count,
        "mechanical_per_stride_j": led.load_work_j / stride_count,
        "copper_per_stride_j": led.copper_j / stride_count,
        "mean_battery_power_w": power,
        "battery_time_h": hours,
        "battery_distance_km": hours * cfg.speed_mps * 3.6,
        "winding_temp_10min_c": winding_temp_after(p, mean_cu, THERMAL_HORIZON_S),
        # discretisation error of the 1 kHz step: electrical − (out + losses + Δstored)
        "energy_residual_pct": led.residual_j / max(led.electrical_positive_j, 1e-9) * 100.0,
    }


def _stride_time(cfg: FieldTestConfig) -> float:
    from anklegait.data.synth import load_template

    return 60.0 / float(load_template().cadence_spm(np.array([cfg.speed_mps]))[0])


def winding_temp_after(p: Prosthesis, copper_w: float, horizon_s: float) -> float:
    """Winding temperature (°C) after ``horizon_s`` of a steady gait whose cycle-mean copper
    loss is ``copper_w`` (W, at ambient temperature; rescaled with R(T)); the thermal model
    of the plant integrated at 1 s steps (the ripple within a stride is far below its
    15-minute time constant)."""
    m = p.motor
    temp = p.ambient_temp_c
    r_sim = 1.0 + m.copper_tempco_per_k * (p.ambient_temp_c - 20.0)
    for _ in range(int(horizon_s)):
        r = 1.0 + m.copper_tempco_per_k * (temp - 20.0)
        pcu = copper_w * r / r_sim
        temp += (pcu - (temp - p.ambient_temp_c) / m.thermal_resistance_k_per_w) / (
            m.thermal_capacitance_j_per_k
        )
    return temp

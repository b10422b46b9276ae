"""IMU, motor and load-cell devices against the simulated devices, through ptys."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

from anklegait.hardware.devices import CONTROL_MODES, ControlModeError, CubeMarsActuator, WitImu
from anklegait.hardware.devices.base import DeviceNotStartedError
from anklegait.hardware.devices.loadcell import SerialLoadcell
from anklegait.hardware.protocols import cubemars as cm
from anklegait.hardware.protocols import wit
from anklegait.hardware.simulated.imu import SimulatedImu
from anklegait.hardware.simulated.loadcell import SimulatedLoadcell
from anklegait.hardware.simulated.motor import BELT_RATIO, SimulatedMotor
from anklegait.hardware.simulated.prosthesis import plant_and_pid
from anklegait.hardware.simulated.trial import ImuTrial
from anklegait.hardware.transport import SerialTransport

CLOCK = time.monotonic


def _spin(update, seconds: float) -> None:  # type: ignore[no-untyped-def]
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        update()
        time.sleep(0.005)


def test_imu_streams_the_trial(trial: ImuTrial) -> None:
    with SimulatedImu(trial, CLOCK) as sim, WitImu(SerialTransport(sim.path)) as imu:
        got = []
        end = time.monotonic() + 0.5
        while time.monotonic() < end:
            got += imu.update()
            time.sleep(0.005)
        assert 35 <= len(got) <= 75  # 100 Hz for about 0.5 s (a busy OS may delay the reads)
        assert imu.stats.checksum_errors == 0 and imu.stats.dropped_bytes == 0
        angles = np.array([s.angles_deg for s in got])
        # every received sample is one of the trial's samples, to the int16 step (180/32768)
        d = np.abs(trial.angles_deg[:, None, :] - angles[None, :, :]).max(axis=2).min(axis=0)
        assert d.max() < 0.006
        assert math.isfinite(imu.gyro_x) and imu.acc_z == pytest.approx(9.8, abs=3.0)
        assert imu.age_s() < 1.0


def test_imu_configuration_and_register_read(trial: ImuTrial) -> None:
    sim = SimulatedImu(trial, CLOCK)
    with sim, WitImu(SerialTransport(sim.path), configure_rate_hz=200) as imu:
        _spin(imu.update, 0.1)
        assert sim.registers[wit.REG_RATE] == 0x0B  # unlock, write, save arrived
        imu.write_link(wit.read_register(wit.REG_RATE))
        _spin(imu.update, 0.1)
        assert imu.last_registers is not None and imu.last_registers[0] == 0x0B


def test_nan_words_become_nan(trial: ImuTrial) -> None:
    from anklegait.hardware.simulated.faults import Fault

    with SimulatedImu(trial, CLOCK, [Fault("imu-nan", 0.0, 10.0)]) as sim:
        sim.epoch = CLOCK()
        with WitImu(SerialTransport(sim.path)) as imu:
            _spin(imu.update, 0.1)
            assert imu.sample is not None and not imu.sample.finite


def _motor_sim(command_timeout_s: float | None = None) -> SimulatedMotor:
    plant, pid, _ = plant_and_pid("rigid")
    return SimulatedMotor(plant, pid, CLOCK, command_timeout_s=command_timeout_s)


def test_the_simulated_driver_releases_the_motor_when_commands_stop() -> None:
    """One 2 A command, then none: 50 ms later the driver's timeout releases the motor
    (zero current), as a lost link leaves it (the ASSUMPTION of SafetyConfig)."""
    with _motor_sim(0.05) as sim, CubeMarsActuator(SerialTransport(sim.path)) as motor:
        motor.set_control_mode(CONTROL_MODES.CURRENT)
        motor.set_motor_current(2.0)
        _spin(motor.update, 0.2)
        assert [mode for _, mode in sim.released] == ["current"]
        t_release = sim.released[0][0]
        t_cmd = max(t for t, c in sim.received if c.name == "set_current")
        assert sim.mode == "idle" and sim.current_cmd_a == 0.0
        assert t_release >= t_cmd + 0.05 - 1e-9


def test_motor_mode_guard_raises_and_sends_nothing() -> None:
    with _motor_sim() as sim, CubeMarsActuator(SerialTransport(sim.path)) as motor:
        motor.set_control_mode(CONTROL_MODES.CURRENT)
        with pytest.raises(ControlModeError, match=r"set_output_position.*CURRENT"):
            motor.set_output_position(0.1)
        with pytest.raises(ValueError, match="finite"):
            motor.set_motor_current(math.nan)
        time.sleep(0.05)
        assert not [c for _, c in sim.received if c.name == "set_position"]
        motor.set_motor_current(2.0)
        _spin(motor.update, 0.2)
        currents = [c.value for _, c in sim.received if c.name == "set_current"]
        assert currents == [2.0]
        assert motor.motor_current == pytest.approx(2.0, abs=0.05)
        assert motor.output_velocity > 0  # 2 A accelerates the free plant
    with pytest.raises(DeviceNotStartedError):
        CubeMarsActuator(SerialTransport("/dev/null")).update()


def test_motor_position_loop_reaches_target() -> None:
    with _motor_sim() as sim, CubeMarsActuator(SerialTransport(sim.path)) as motor:
        motor.set_control_mode(CONTROL_MODES.POSITION)
        target = math.radians(10.0)

        def tick() -> None:
            motor.update()
            motor.set_output_position(target)

        _spin(tick, 1.0)
        assert math.degrees(motor.output_position) == pytest.approx(10.0, abs=0.5)
        (_, cmd), *_ = [x for x in sim.received if x[1].name == "set_position"]
        assert cmd.value == pytest.approx(10.0 * BELT_RATIO, abs=1e-5)  # output-shaft degrees
        assert 20 <= motor.winding_temperature < 80


def test_loadcell_tare_and_force(trial: ImuTrial) -> None:
    with SimulatedLoadcell(trial, CLOCK) as sim, SerialLoadcell(SerialTransport(sim.path)) as cell:
        frames = []
        end = time.monotonic() + 1.5
        while time.monotonic() < end:
            frames += cell.update()
            time.sleep(0.01)
        swing = [f.counts for f in frames if f.counts[2] == sim.offset[2]]  # zero load
        assert not cell.is_calibrated and len(swing) > 10
        cell.calibrate(swing[:10])
        assert cell.is_calibrated
        np.testing.assert_allclose(cell.calibration.forces_n(swing[0]), 0.0)
        assert math.isnan(cell.mx)
        peak = max(cell.calibration.forces_n(x.counts)[2] for x in frames)
        assert peak == pytest.approx(700.0, rel=0.02)  # the simulated body-weight peak


def test_motor_impedance_goes_as_mit_and_settles_at_the_equilibrium() -> None:
    """The ankle's impedance reaches the driver as the MIT frame with the gains referred
    through the belt; the unloaded ankle settles at the equilibrium; the wrong mode, a
    negative gain or a NaN raise and send nothing."""
    with _motor_sim() as sim, CubeMarsActuator(SerialTransport(sim.path)) as motor:
        with pytest.raises(ControlModeError, match=r"set_output_impedance.*IDLE"):
            motor.set_output_impedance(0.1, 0.0, 300.0, 10.0)
        motor.set_control_mode(CONTROL_MODES.IMPEDANCE)
        with pytest.raises(ValueError, match="finite"):
            motor.set_output_impedance(math.nan, 0.0, 300.0, 10.0)
        with pytest.raises(ValueError, match="kp and kd"):
            motor.set_output_impedance(0.1, 0.0, -1.0, 10.0)
        target = math.radians(8.0)

        def tick() -> None:
            motor.update()
            motor.set_output_impedance(target, 0.0, 600.0, 20.0, 0.0)

        _spin(tick, 1.0)
        mits = [c.value for _, c in sim.received if c.name == "mit"]
        assert mits, "no MIT frame reached the driver"
        p, v, i_ff, kp, kd = mits[0]  # type: ignore[misc]
        n = BELT_RATIO
        assert p == pytest.approx(target * n, abs=1e-3)  # output-shaft rad, × 1000 on the wire
        assert kp == pytest.approx(600.0 / n**2, abs=1e-3)
        assert kd == pytest.approx(20.0 / n**2, abs=1e-3)
        assert v == 0.0 and i_ff == 0.0
        assert math.degrees(motor.output_position) == pytest.approx(8.0, abs=0.5)
    old = CubeMarsActuator(SerialTransport("/dev/null"), framing=cm.Framing.OLD)
    old._started = True  # the framing check comes before anything is written
    old.set_control_mode(CONTROL_MODES.IMPEDANCE)
    with pytest.raises(ControlModeError, match="V3"):
        old.set_output_impedance(0.0, 0.0, 1.0, 1.0)

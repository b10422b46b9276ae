"""IMU sources: an SDK IMU's orientation and rates become the estimator's six signals."""

from __future__ import annotations

import math

import pytest

pytest.importorskip("opensourceleg", reason="the opensourceleg extra")

from opensourceleg.sensors.base import IMUBase

from anklegait.hardware.devices.imu import ImuMounting
from anklegait.hardware.simulated.trial import synthetic_trial
from anklegait.integrations.opensourceleg.imu import ImuSourceError, SdkImuSource
from anklegait.integrations.opensourceleg.trial_imu import TrialImu


class Clock:
    def __init__(self) -> None:
        self.t = 0.0

    def __call__(self) -> float:
        return self.t


def test_trial_imu_gives_the_trial_in_degrees_once_per_sample() -> None:
    trial = synthetic_trial(1.2, 2.0, seed=1)
    clock = Clock()
    imu = TrialImu(trial, clock=clock)
    src = SdkImuSource(imu)
    imu.start()
    clock.t = 0.255  # sample 25
    (t, six), *rest = src.read(0.255)
    assert not rest and t == 0.255
    assert six[:3] == pytest.approx(tuple(trial.angles_deg[25]))
    assert six[3:] == pytest.approx(tuple(trial.rates_dps[25]))
    assert src.read(0.258) == []  # same sample: nothing new
    g = math.sqrt(imu.acc_x**2 + imu.acc_y**2 + imu.acc_z**2)
    assert g == pytest.approx(9.80665)


def test_mounting_maps_axes_and_signs() -> None:
    trial = synthetic_trial(1.2, 2.0, seed=1)
    imu = TrialImu(trial, clock=Clock())
    imu.start()
    src = SdkImuSource(imu, ImuMounting(axes=(1, 0, 2), signs=(-1.0, 1.0, 1.0)))
    ((_, six),) = src.read(0.0)
    a = trial.angles_deg[0]
    assert six[:3] == pytest.approx((-a[1], a[0], a[2]))


def test_an_sdk_imu_without_orientation_is_refused() -> None:
    class AccelGyroOnly(IMUBase):  # the SDK's base: accelerations and rates only
        def start(self) -> None: ...
        def stop(self) -> None: ...
        def update(self) -> None: ...

        data = None
        is_streaming = True
        acc_x = acc_y = acc_z = gyro_x = gyro_y = gyro_z = 0.0

    with pytest.raises(ImuSourceError, match="roll, pitch, yaw"):
        SdkImuSource(AccelGyroOnly(tag="bno"))


def test_wit_source_reads_our_driver_on_a_pseudo_terminal() -> None:
    """Our CMP10A driver through the adapter's source: the trial's samples (to the int16 step
    of the WIT frames), in order, stamped on the loop's clock."""
    import time

    import numpy as np

    from anklegait.hardware.devices.imu import WitImu
    from anklegait.hardware.simulated.imu import SimulatedImu
    from anklegait.hardware.transport import SerialTransport
    from anklegait.integrations.opensourceleg.imu import WitImuSource

    trial = synthetic_trial(1.2, 3.0, seed=2)
    with (
        SimulatedImu(trial, time.monotonic) as sim,
        WitImu(SerialTransport(sim.path), clock=time.monotonic) as driver,
    ):
        t0 = time.monotonic()
        sim.restart(t0)
        src = WitImuSource(driver, t0_s=t0)
        got: list[tuple[float, tuple[float, ...]]] = []
        while time.monotonic() < t0 + 0.6:
            got += src.read(time.monotonic() - t0)
            time.sleep(0.005)
        assert src.link_ok  # the serial link is open
    assert len(got) >= 35
    times = np.array([t for t, _ in got])
    assert np.all(np.diff(times) >= 0) and 0.0 <= times[0] < 0.2 and times[-1] < 0.7
    six = np.array([s for _, s in got])
    step = 180.0 / 32768
    n = len(got)
    np.testing.assert_allclose(six[:, :3], trial.angles_deg[:n], atol=step)  # from sample 0
    assert driver.stats.checksum_errors == 0


def test_the_simulated_leg_runs_on_our_wit_driver() -> None:
    """The SDK's loop end to end with the IMU on real WIT framing (our driver, a pty)."""
    from anklegait.integrations.opensourceleg.sim import simulated_leg

    with simulated_leg(2.0, imu="wit") as leg:
        res = leg.controller.run()
        stats = leg.imu.stats
    assert res.imu_samples >= 170  # 100 Hz for 2 s (the start-up check included)
    assert stats.checksum_errors == 0 and stats.resyncs == 0
    assert [e.reason for e in res.events] == ["startup", "shutdown"]
    assert res.state_seconds()["run"] > 1.6
    assert res.truth_rmse_deg() < 10.0  # the ankle follows the trial's angle


def test_an_unknown_imu_kind_is_refused() -> None:
    from anklegait.errors import AnkleGaitError
    from anklegait.integrations.opensourceleg.sim import simulated_leg

    with (
        pytest.raises(AnkleGaitError, match="imu: 'lord' is not sdk or wit"),
        simulated_leg(1.0, imu="lord"),
    ):
        pass

"""The CMP10A (WIT protocol) as a device: shank angles and rates in degrees, SI accelerations.

One sample is completed by each 0x53 angle packet, with the latest 0x52 rate and 0x51
acceleration. A channel word of 0x8000 (the full-scale negative code a saturated or failing
WIT channel sends) makes that packet's values NaN, so the loop's guards see an invalid
reading rather than a plausible number. Frames pass the parser's plausibility gate
(:mod:`anklegait.hardware.protocols.wit_gate`, ``gate=``: on by default, for ``rate_hz``);
it forgets its reference frames when the link re-opens and after a silence of more than two
periods.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

from anklegait.errors import ParameterError
from anklegait.hardware.devices.base import LinkedDevice
from anklegait.hardware.protocols import wit
from anklegait.hardware.protocols.stats import ParserStats
from anklegait.hardware.protocols.wit_gate import WitGate, WitGateConfig
from anklegait.hardware.transport import Transport

G_MPS2 = 9.80665
INVALID_WORD = -32768
NAN3 = (math.nan, math.nan, math.nan)


@dataclass(frozen=True)
class ImuMounting:
    """Which sensor axis (0 x/roll, 1 y/pitch, 2 z/yaw) and sign gives each body plane."""

    axes: tuple[int, int, int] = (0, 1, 2)
    signs: tuple[float, float, float] = (1.0, 1.0, 1.0)

    def __post_init__(self) -> None:
        if sorted(self.axes) != [0, 1, 2] or any(abs(s) != 1 for s in self.signs):
            raise ParameterError("ImuMounting: axes must permute (0, 1, 2) and signs be ±1")

    def apply(self, v: tuple[float, float, float]) -> tuple[float, float, float]:
        """(sagittal, coronal, transverse) from sensor-axis values."""
        a, s = self.axes, self.signs
        return (v[a[0]] * s[0], v[a[1]] * s[1], v[a[2]] * s[2])


@dataclass(frozen=True)
class ImuSample:
    """One shank-IMU sample: host receive time (s), angles (deg), rates (deg/s), accel (m/s²)."""

    time_s: float
    angles_deg: tuple[float, float, float]
    rates_dps: tuple[float, float, float]
    accel_mps2: tuple[float, float, float]

    @property
    def finite(self) -> bool:
        """True when every angle and rate is a number."""
        return all(math.isfinite(x) for x in (*self.angles_deg, *self.rates_dps))


def _valid(pkt: wit.Packet) -> bool:
    return INVALID_WORD not in pkt.to_words()[:3]


class WitImu(LinkedDevice):
    """A WIT-protocol IMU on a serial transport (Open-Source Leg ``IMUBase`` names)."""

    def __init__(
        self,
        transport: Transport,
        *,
        tag: str = "imu",
        mounting: ImuMounting = ImuMounting(),
        configure_rate_hz: float | None = None,
        rate_hz: float = 100.0,
        clock: Callable[[], float] = time.monotonic,
        gate: WitGateConfig | bool = True,
    ) -> None:
        super().__init__(transport, tag)
        self.rate_hz = rate_hz
        self.mounting = mounting
        self.configure_rate_hz = configure_rate_hz
        self.clock = clock
        if gate is True:
            gate = WitGateConfig.for_rate(rate_hz)
        self.parser = wit.WitParser(WitGate(gate) if gate is not False else None)
        self._last_bytes_s = -math.inf
        self._rate: tuple[float, float, float] = NAN3
        self._acc: tuple[float, float, float] = NAN3
        self.sample: ImuSample | None = None
        self.new_samples: list[ImuSample] = []
        self.samples_received = 0
        self.last_registers: tuple[int, int, int, int] | None = None

    @property
    def stats(self) -> ParserStats:
        """Parser counters (checksum errors, resyncs, dropped bytes)."""
        return self.parser.stats

    def start(self) -> None:
        """Open the link and, if asked, configure the output rate."""
        self._open()
        self.on_reopen()

    def on_reopen(self) -> None:
        """Re-send the rate configuration after a (re)connection (the plausibility gate
        forgets its reference frames: the body moved while the link was down)."""
        if self.parser.gate is not None:
            self.parser.gate.reset()
        if self.configure_rate_hz is not None:
            self.write_link(wit.configure([wit.set_rate(self.configure_rate_hz)]))

    def stop(self) -> None:
        """Close the link."""
        self._close()

    def update(self) -> list[ImuSample]:
        """Read and parse what arrived; return the samples completed (also in ``new_samples``)."""
        self._require_started()
        now = self.clock()
        out: list[ImuSample] = []
        data = self.read_link()
        if data:
            # after a silence of more than two periods the gate's references are stale
            if self.parser.gate is not None and now - self._last_bytes_s > 2.0 / self.rate_hz:
                self.parser.gate.reset()
            self._last_bytes_s = now
        for pkt in self.parser.feed(data):
            if isinstance(pkt, wit.AccelPacket):
                a = pkt.accel_g
                self._acc = (a[0] * G_MPS2, a[1] * G_MPS2, a[2] * G_MPS2) if _valid(pkt) else NAN3
            elif isinstance(pkt, wit.GyroPacket):
                self._rate = self.mounting.apply(pkt.rate_dps) if _valid(pkt) else NAN3
            elif isinstance(pkt, wit.AnglePacket):
                ang = self.mounting.apply(pkt.angle_deg) if _valid(pkt) else NAN3
                out.append(ImuSample(now, ang, self._rate, self._acc))
            elif isinstance(pkt, wit.RegisterPacket):
                self.last_registers = pkt.registers
        if out:
            out = self._stamp(out, now)
            self.sample = out[-1]
            self.samples_received += len(out)
        self.new_samples = out
        return out

    def _stamp(self, samples: list[ImuSample], now: float) -> list[ImuSample]:
        """Samples that arrived in one read get times ``1/rate_hz`` apart ending at ``now``
        (strictly increasing across reads), so a streaming estimator sees a time series."""
        n, dt = len(samples), 1.0 / self.rate_hz
        prev = self.sample.time_s if self.sample is not None else -math.inf
        out = []
        for k, s in enumerate(samples):
            t = max(now - (n - 1 - k) * dt, prev + 1e-6)
            out.append(ImuSample(t, s.angles_deg, s.rates_dps, s.accel_mps2))
            prev = t
        return out

    def age_s(self) -> float:
        """Seconds since the last sample arrived (inf before the first)."""
        return math.inf if self.sample is None else self.clock() - self.sample.time_s

    # --- Open-Source Leg IMUBase names (SI units) ----------------------------------------
    @property
    def data(self) -> ImuSample | None:
        """The latest sample."""
        return self.sample

    def _acc_i(self, i: int) -> float:
        return self.sample.accel_mps2[i] if self.sample else math.nan

    def _gyro_i(self, i: int) -> float:
        return math.radians(self.sample.rates_dps[i]) if self.sample else math.nan

    @property
    def acc_x(self) -> float:
        """Acceleration along the sensor x axis (m/s²)."""
        return self._acc_i(0)

    @property
    def acc_y(self) -> float:
        """Acceleration along the sensor y axis (m/s²)."""
        return self._acc_i(1)

    @property
    def acc_z(self) -> float:
        """Acceleration along the sensor z axis (m/s²)."""
        return self._acc_i(2)

    @property
    def gyro_x(self) -> float:
        """Sagittal angular rate (rad/s)."""
        return self._gyro_i(0)

    @property
    def gyro_y(self) -> float:
        """Coronal angular rate (rad/s)."""
        return self._gyro_i(1)

    @property
    def gyro_z(self) -> float:
        """Transverse angular rate (rad/s)."""
        return self._gyro_i(2)

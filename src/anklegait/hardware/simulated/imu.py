"""Simulated CMP10A: streams the WIT bytes of a trial at its rate through a pty.

Each sample goes out as three packets (0x51 acceleration, 0x52 rate, 0x53 angle), like a
CMP10A configured for that content. Configuration writes from the host are parsed and a
read-register command (``FF AA 27 addr 00``) is answered with a 0x5F packet. Faults:
``imu-silence`` (nothing sent), ``imu-nan`` (saturated 0x8000 words, which the host device
reads as invalid), ``imu-garbage`` (line noise: a corrupted byte in every packet plus a
few random bytes), ``link-loss`` (the pty disappears for the fault's duration, then comes
back behind the same path).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from anklegait.hardware.protocols import wit
from anklegait.hardware.simulated.faults import Fault
from anklegait.hardware.simulated.pty_device import Clock, PtyDevice
from anklegait.hardware.simulated.trial import ImuTrial

#: The word a saturated or invalid WIT channel carries.
INVALID_WORD = -32768


def sample_packets(
    trial: ImuTrial, k: int
) -> tuple[wit.AccelPacket, wit.GyroPacket, wit.AnglePacket]:
    """The 0x51, 0x52 and 0x53 packets of sample ``k`` of ``trial`` (it repeats): gravity as
    a shank-mounted sensor sees it (x forward, y lateral, z along the shank) at 30 °C, the
    rates with no supply voltage word, the angles with firmware version 0x0101."""
    i = k % trial.n
    ang = tuple(float(x) for x in trial.angles_deg[i])
    rate = tuple(float(x) for x in trial.rates_dps[i])
    sag, cor = math.radians(ang[0]), math.radians(ang[1])
    acc = (math.sin(sag), -math.sin(cor) * math.cos(sag), math.cos(sag) * math.cos(cor))
    return (
        wit.AccelPacket(acc, 30.0),
        wit.GyroPacket(rate, 0.0),  # type: ignore[arg-type]
        wit.AnglePacket(ang, 0x0101),  # type: ignore[arg-type]
    )


class SimulatedImu(PtyDevice):
    """The device side of a simulated IMU (see the module docstring)."""

    def __init__(
        self,
        trial: ImuTrial,
        clock: Clock,
        faults: list[Fault] | tuple[Fault, ...] = (),
        seed: int = 0,
        directory: Path | None = None,
    ) -> None:
        super().__init__("imu", clock, directory)
        self.trial = trial
        self.faults = [f for f in faults if f.device == "imu"]
        self._rng = np.random.default_rng(seed)
        self._next = 0
        self.t0_s: float | None = None  # clock time of sample 0
        self._dropped: set[Fault] = set()
        self._commands = wit.WitCommandParser()
        self.registers: dict[int, int] = {wit.REG_RATE: 0x09, wit.REG_BAUD: 0x09, 0x02: 0x1E}
        self.sent_samples = 0
        self._restart_at: float | None = None

    def on_bytes(self, data: bytes, now_s: float) -> None:
        """Apply register writes; answer read-register commands."""
        for reg, value in self._commands.feed(data):
            if reg == wit.REG_READ:
                regs = tuple(self.registers.get(value + k, 0) for k in range(4))
                self.send(wit.encode_packet(wit.RegisterPacket(regs)))  # type: ignore[arg-type]
            elif reg not in (wit.REG_KEY, wit.REG_SAVE):
                self.registers[reg] = value

    def sample_bytes(self, k: int, mode: str | None) -> bytes:
        """The three packets of sample ``k`` (``mode`` 'nan' saturates every word)."""
        if mode == "nan":
            bad = (INVALID_WORD,) * 4
            return b"".join(wit.encode_words(t, bad) for t in (0x51, 0x52, 0x53))
        return b"".join(wit.encode_packet(p) for p in sample_packets(self.trial, k))

    def _garbage(self, frames: bytes) -> bytes:
        """Line noise: one corrupted byte in every frame, plus a few random bytes."""
        buf = bytearray(frames)
        for start in range(0, len(buf), wit.FRAME_LEN):
            buf[start + int(self._rng.integers(1, wit.FRAME_LEN))] ^= int(
                self._rng.integers(1, 256)
            )
        noise = self._rng.integers(0, 256, int(self._rng.integers(0, 6)), dtype=np.uint8)
        return bytes(buf) + noise.tobytes()

    def _mode(self, now_s: float) -> str | None:
        """The fault mode now: of several active faults, the one that sends least (a link
        loss during garbage takes the link down: every active fault is injected)."""
        t = self.fault_time(now_s)
        modes = set()
        for f in self.faults:
            if f.active(t):
                if f.kind == "link-loss" and f not in self._dropped:
                    self._dropped.add(f)
                    self.drop_link(f.end_s - t)
                modes.add(f.kind.removeprefix("imu-"))
        return next((m for m in ("link-loss", "silence", "nan", "garbage") if m in modes), None)

    def restart(self, t0_s: float) -> None:
        """Play the trial again from sample 0 at clock time ``t0_s`` (a loop's start); taken
        by the device thread at its next tick, so no sample is sent twice or skipped."""
        self._restart_at = t0_s

    def tick(self, now_s: float) -> None:
        """Send every sample that is due by ``now_s``."""
        if self._restart_at is not None:
            self.t0_s, self._next, self._restart_at = self._restart_at, 0, None
        if self.t0_s is None:
            self.t0_s = now_s
        due = int((now_s - self.t0_s) * self.trial.rate_hz) + 1
        mode = self._mode(now_s)
        out = b""
        while self._next < due:
            if mode == "garbage":
                out += self._garbage(self.sample_bytes(self._next, None))
            elif mode not in ("silence", "link-loss"):
                out += self.sample_bytes(self._next, mode)
                self.sent_samples += 1
            self._next += 1
        if out and self.link_up:
            self.send(out)

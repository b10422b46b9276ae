"""What every device shares: a transport with automatic re-open, and the mode enum."""

from __future__ import annotations

import time
from enum import Enum
from typing import Any

from anklegait.errors import AnkleGaitError
from anklegait.hardware.transport import LinkLostError, Transport


class CONTROL_MODES(Enum):  # noqa: N801 - the Open-Source Leg SDK's name
    """Actuator control modes (the Open-Source Leg SDK's enum and values)."""

    IDLE = -1
    POSITION = 0
    VOLTAGE = 1
    CURRENT = 2
    IMPEDANCE = 3
    VELOCITY = 4
    TORQUE = 5


class ControlModeError(AnkleGaitError):
    """A command that is invalid in the actuator's present mode (it is not sent)."""


class DeviceNotStartedError(AnkleGaitError):
    """``update()`` or a command before ``start()``."""


class LinkedDevice:
    """A device on a :class:`Transport`; a lost link is re-opened every ``reopen_s``."""

    def __init__(self, transport: Transport, tag: str, reopen_s: float = 0.05) -> None:
        self.transport = transport
        self.tag = tag
        self.reopen_s = reopen_s
        self.link_losses = 0
        self.reopens = 0
        self._started = False
        self._next_try = 0.0

    @property
    def is_streaming(self) -> bool:
        """True while started and the link is open."""
        return self._started and self.transport.is_open

    @property
    def link_ok(self) -> bool:
        """True while the link is open."""
        return self.transport.is_open

    def _open(self) -> None:
        self.transport.open()
        self._started = True

    def _close(self) -> None:
        self._started = False
        self.transport.close()

    def _require_started(self) -> None:
        if not self._started:
            raise DeviceNotStartedError(f"{self.tag}: call start() first")

    def _lost(self) -> None:
        self.link_losses += 1
        self._next_try = time.monotonic() + self.reopen_s

    def _try_reopen(self) -> bool:
        now = time.monotonic()
        if now < self._next_try:
            return False
        self._next_try = now + self.reopen_s
        self.transport.close()
        try:
            self.transport.open()
        except LinkLostError:
            return False
        self.reopens += 1
        self.on_reopen()
        return True

    def on_reopen(self) -> None:
        """Hook: the link came back (re-send configuration)."""

    def read_link(self) -> bytes:
        """Bytes from the link; ``b""`` while it is down (re-opening it when due)."""
        if not self.transport.is_open and not self._try_reopen():
            return b""
        try:
            return self.transport.read()
        except LinkLostError:
            self._lost()
            return b""

    def write_link(self, data: bytes) -> bool:
        """Send bytes; False when the link is down."""
        if not self.transport.is_open and not self._try_reopen():
            return False
        try:
            self.transport.write(data)
        except LinkLostError:
            self._lost()
            return False
        return True

    def __enter__(self) -> Any:
        self.start()  # type: ignore[attr-defined]
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()  # type: ignore[attr-defined]

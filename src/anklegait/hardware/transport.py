"""Byte transports: a serial port (pyserial, the ``hardware`` extra) or a pseudo-terminal.

The simulated devices serve the device side of a pseudo-terminal pair and the host opens
the other side with the same :class:`SerialTransport` it uses for a real USB adapter, so the
simulated path runs the same bytes through the same parsers. A lost link (unplugged adapter,
closed pty) raises :class:`LinkLostError`; :meth:`SerialTransport.reopen` retries without
restarting the program.
"""

from __future__ import annotations

import contextlib
from typing import Any, Protocol

from anklegait.errors import AnkleGaitError

#: Largest read per call (bytes); a 100 Hz tick sees a few hundred.
_READ_MAX = 65536


class LinkLostError(AnkleGaitError):
    """The serial link is gone (read/write failed or the port vanished)."""


class Transport(Protocol):
    """What a device needs from a byte link."""

    @property
    def is_open(self) -> bool:
        """True while the link is usable."""
        ...

    def open(self) -> None:
        """Open the link (raise :class:`LinkLostError` when it cannot be opened)."""

    def close(self) -> None:
        """Close the link; safe to call twice."""

    def read(self) -> bytes:
        """All bytes available now (never blocks; ``b""`` when none)."""
        ...

    def write(self, data: bytes) -> None:
        """Send bytes."""


class SerialTransport:
    """A serial port through pyserial: a USB adapter (``/dev/ttyUSB0``) or a pty path."""

    def __init__(self, port: str, baud: int = 921600) -> None:
        self.port = port
        self.baud = baud
        self._serial: Any = None
        self.reopens = 0

    @property
    def is_open(self) -> bool:
        """True while the port is open."""
        return self._serial is not None

    def open(self) -> None:
        """Open the port non-blocking; raise :class:`LinkLostError` naming it on failure."""
        from anklegait._extras import require

        serial = require("serial", "hardware")
        try:
            self._serial = serial.Serial(self.port, self.baud, timeout=0, write_timeout=0.05)
        except (OSError, serial.SerialException) as exc:
            self._serial = None
            raise LinkLostError(f"{self.port}: cannot open serial port ({exc})") from exc

    def close(self) -> None:
        """Close the port (errors while closing a dead port are ignored)."""
        if self._serial is not None:
            with contextlib.suppress(OSError):
                self._serial.close()
            self._serial = None

    def reopen(self) -> bool:
        """Try once to re-open a lost port; True on success."""
        self.close()
        try:
            self.open()
        except LinkLostError:
            return False
        self.reopens += 1
        return True

    def _fail(self, exc: Exception) -> LinkLostError:
        self.close()
        return LinkLostError(f"{self.port}: serial link lost ({exc})")

    def read(self) -> bytes:
        """All bytes waiting in the driver."""
        if self._serial is None:
            raise LinkLostError(f"{self.port}: serial port is not open")
        try:
            return bytes(self._serial.read(_READ_MAX))
        except Exception as exc:  # pyserial raises SerialException or OSError
            raise self._fail(exc) from exc

    def write(self, data: bytes) -> None:
        """Write all of ``data``."""
        if self._serial is None:
            raise LinkLostError(f"{self.port}: serial port is not open")
        try:
            self._serial.write(data)
        except Exception as exc:
            raise self._fail(exc) from exc

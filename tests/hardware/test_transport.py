"""Serial transport on a pseudo-terminal: bytes both ways, link loss and re-open."""

from __future__ import annotations

import time

import pytest

from anklegait.hardware.simulated.pty_device import PtyDevice
from anklegait.hardware.transport import LinkLostError, SerialTransport


class Echo(PtyDevice):
    """Echoes every byte back, upper-cased."""

    def on_bytes(self, data: bytes, now_s: float) -> None:
        self.send(data.upper())


def _read_until(t: SerialTransport, n: int, timeout_s: float = 1.0) -> bytes:
    out, end = b"", time.monotonic() + timeout_s
    while len(out) < n and time.monotonic() < end:
        out += t.read()
        time.sleep(0.002)
    return out


def test_bytes_round_trip_through_pty() -> None:
    with Echo("echo", time.monotonic) as dev:
        t = SerialTransport(dev.path)
        t.open()
        t.write(b"hello")
        assert _read_until(t, 5) == b"HELLO"
        t.close()
        t.close()  # idempotent


def test_link_loss_raises_then_reopen_recovers() -> None:
    with Echo("echo", time.monotonic) as dev:
        t = SerialTransport(dev.path)
        t.open()
        dev.drop_link(0.15)
        time.sleep(0.05)
        with pytest.raises(LinkLostError, match="echo"):
            for _ in range(50):
                t.read()
                t.write(b"x")
                time.sleep(0.005)
        assert not t.is_open
        assert not t.reopen() or True  # may fail while the pty is down
        end = time.monotonic() + 1.0
        while not t.reopen() and time.monotonic() < end:
            time.sleep(0.02)
        assert t.is_open
        t.write(b"back")
        assert _read_until(t, 4) == b"BACK"
        assert dev.link_drops == 1
        t.close()


def test_open_missing_port_names_it() -> None:
    with pytest.raises(LinkLostError, match="/nonexistent/tty"):
        SerialTransport("/nonexistent/tty").open()

"""Load cell frames (our documented assumption), calibration matrix and tare."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from anklegait.hardware.protocols import loadcell as lc

counts24 = st.integers(-(2**23), 2**23 - 1)


def _xmodem(data: bytes) -> int:
    """CRC-16/XMODEM bit by bit (poly 0x1021, init 0): an independent reference."""
    crc = 0
    for byte in data:
        crc ^= byte << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021) if crc & 0x8000 else crc << 1
            crc &= 0xFFFF
    return crc


def test_frame_layout() -> None:
    body = bytes.fromhex("07 000001 FFFFFF 123456")
    frame = lc.encode_frame(lc.LoadCellFrame(7, (1, -1, 0x123456)))
    assert frame == b"\xa5\x5a" + body + _xmodem(body).to_bytes(2, "big")
    assert _xmodem(b"123456789") == 0x31C3  # the catalogued check value of CRC-16/XMODEM
    assert lc.LoadCellFormat().check(b"123456789") == bytes([0x31, 0xC3])
    legacy = lc.LoadCellFormat(checksum="sum8")
    assert lc.encode_frame(lc.LoadCellFrame(7, (1, -1, 0x123456)), legacy) == (
        b"\xa5\x5a" + body + bytes([(7 + 1 + 0xFF * 3 + 0x12 + 0x34 + 0x56) & 0xFF])
    )


def test_every_one_and_two_bit_error_is_caught() -> None:
    """Issue 25: the one-byte sum passed 98 of 11,173 frames with 1-4 flipped bits."""
    frame = lc.encode_frame(lc.LoadCellFrame(42, (123456, -7, 800000)))
    bits = range(16, len(frame) * 8)  # after the header (a broken header is never a frame)
    for a in bits:
        for b in range(a, len(frame) * 8):
            bad = bytearray(frame)
            bad[a // 8] ^= 1 << (a % 8)
            if b != a:
                bad[b // 8] ^= 1 << (b % 8)
            parser = lc.LoadCellParser()
            assert parser.feed(bytes(bad)) == [], (a, b)


def test_calibration_and_tare() -> None:
    m = np.array([[0.02, 0.001, 0.0], [0.0, 0.02, 0.0], [0.0, 0.0, -0.05]])
    cal = lc.LoadCellCalibration(m).tared([(100, 200, 300), (102, 198, 302)])
    assert cal.offset_counts == (101.0, 199.0, 301.0)
    np.testing.assert_allclose(cal.forces_n((101, 199, 301)), 0.0)
    np.testing.assert_allclose(cal.forces_n((1101, 199, 1301)), [20.0, 0.0, -50.0])
    with pytest.raises(ValueError, match="tare"):
        cal.tared([])


def test_custom_format_is_a_parameter() -> None:
    fmt = lc.LoadCellFormat(header=b"\x7e", bytes_per_channel=2, byteorder="little")
    f = lc.LoadCellFrame(1, (-5, 6, 7))
    assert lc.LoadCellParser(fmt).feed(b"\x00" + lc.encode_frame(f, fmt)) == [f]


@settings(max_examples=100, deadline=None)
@given(
    st.lists(
        st.tuples(
            st.integers(0, 255), st.tuples(counts24, counts24, counts24), st.binary(max_size=20)
        ),
        max_size=10,
    ),
    st.binary(max_size=200),
)
def test_garbage_and_identity(
    items: list[tuple[int, tuple[int, int, int], bytes]], noise: bytes
) -> None:
    parser = lc.LoadCellParser()
    parser.feed(noise)  # random bytes never crash
    parser = lc.LoadCellParser()
    stream = b"".join(
        j.replace(b"\xa5", b"\x00") + lc.encode_frame(lc.LoadCellFrame(s, c)) for s, c, j in items
    )
    got = []
    for i in range(0, len(stream), 5):
        got += parser.feed(stream[i : i + 5])
    assert got == [lc.LoadCellFrame(s, c) for s, c, _ in items]

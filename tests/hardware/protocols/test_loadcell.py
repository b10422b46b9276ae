"""Load cell frames (our documented assumption), calibration matrix and tare."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from anklegait.hardware.protocols import loadcell as lc

counts24 = st.integers(-(2**23), 2**23 - 1)


def test_frame_layout() -> None:
    frame = lc.encode_frame(lc.LoadCellFrame(7, (1, -1, 0x123456)))
    assert frame == bytes.fromhex("A5 5A 07 000001 FFFFFF 123456") + bytes(
        [(7 + 1 + 0xFF * 3 + 0x12 + 0x34 + 0x56) & 0xFF]
    )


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

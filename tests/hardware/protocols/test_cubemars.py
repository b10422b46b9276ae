"""CubeMars AK serial protocol: the manuals' frames, the values reply, property tests."""

from __future__ import annotations

import struct

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from anklegait.hardware.protocols import cubemars as cm

PROPS = settings(max_examples=150, deadline=None)
V3, OLD = cm.Framing.V3, cm.Framing.OLD


@pytest.mark.parametrize(
    ("frame", "expected"),
    [
        (cm.set_current(5.0), "AA 05 47 00 00 13 88 30 1C BB"),
        (cm.set_speed(1000), "AA 05 49 00 00 03 E8 90 61 BB"),
        (cm.set_position(180.0), "AA 05 4A 0A BA 95 00 E1 4D BB"),
        (cm.start_position_stream(OLD), "02 02 0B 04 9C 7E 03"),
        (cm.set_origin(True, OLD), "02 02 5F 01 0E A0 03"),
    ],
)
def test_manual_frames(frame: bytes, expected: str) -> None:
    assert frame == bytes.fromhex(expected)
    (decoded,) = cm.CubeMarsParser().feed(bytes.fromhex(expected))
    assert cm.encode_frame(decoded.command, decoded.payload, decoded.framing) == frame


@pytest.mark.parametrize(
    ("hexframe", "name", "value"),
    [
        ("AA 05 47 00 00 13 88 30 1C BB", "set_current", 5.0),
        ("AA 05 49 00 00 03 E8 90 61 BB", "set_speed", 1000.0),
        ("AA 05 4A 0A BA 95 00 E1 4D BB", "set_position", 180.0),
        ("02 02 0B 04 9C 7E 03", "position_stream", 4),
        ("02 02 5F 01 0E A0 03", "set_origin", 1),
    ],
)
def test_manual_frames_decode_to_commands(hexframe: str, name: str, value: float) -> None:
    (frame,) = cm.CubeMarsParser().feed(bytes.fromhex(hexframe))
    cmd = cm.decode_command(frame)
    assert cmd is not None and cmd.name == name
    assert cmd.value == pytest.approx(value)


def test_crc_is_xmodem() -> None:
    assert cm.crc16(b"123456789") == 0x31C3  # the CRC-16/XMODEM check value


def test_all_commands_both_framings() -> None:
    for framing in (OLD, V3):
        frames = [
            cm.get_values(framing),
            cm.set_duty(0.25, framing),
            cm.set_current(-2.5, framing),
            cm.set_brake_current(1.0, framing),
            cm.set_speed(-3000, framing),
            cm.set_position(-12.5, framing),
            cm.start_position_stream(framing),
            cm.set_origin(False, framing),
        ]
        got = cm.CubeMarsParser().feed(b"".join(frames))
        cmds = [cm.decode_command(f) for f in got]
        assert [c.name for c in cmds if c] == [
            "get_values", "set_duty", "set_current", "set_brake_current",
            "set_speed", "set_position", "position_stream", "set_origin",
        ]  # fmt: skip
        values = [c.value for c in cmds if c]
        assert values[1:6] == pytest.approx([0.25, -2.5, 1.0, -3000, -12.5])
    (mit,) = cm.CubeMarsParser().feed(cm.mit_command(1.5, -2.0, 3.25, 50.0, 1.2))
    cmd = cm.decode_command(mit)
    assert cmd is not None and cmd.name == "mit"
    assert cmd.value == pytest.approx((1.5, -2.0, 3.25, 50.0, 1.2))
    with pytest.raises(ValueError, match="OLD"):
        cm.command_id("mit", OLD)


def _values(fault: int = 0) -> cm.MotorValues:
    return cm.MotorValues(
        mosfet_temperature_c=41.3,
        motor_temperature_c=55.0,
        output_current_a=-3.21,
        input_current_a=1.5,
        id_current_a=0.02,
        iq_current_a=-3.2,
        duty=0.125,
        speed_erpm=18900,
        input_voltage_v=24.1,
        fault_code=fault,
        position_deg=-123.456789,
        motor_id=104,
        vd_v=0.5,
        vq_v=-1.25,
    )


def test_values_reply_layout_and_scaling() -> None:
    frame = cm.values_reply(_values(), V3)
    assert frame[0] == 0xAA and frame[1] == 0x49 and frame[2] == 0x45
    p = frame[3:-3]
    assert len(p) == 72
    assert struct.unpack(">h", p[0:2])[0] == 413  # MOSFET temperature × 10
    assert struct.unpack(">i", p[4:8])[0] == -321  # output current × 100
    assert struct.unpack(">i", p[22:26])[0] == 18900  # ERPM
    assert p[52] == 0 and p[57] == 104
    assert struct.unpack(">i", p[53:57])[0] == -123456789  # position × 1e6
    assert struct.unpack(">i", p[68:72])[0] == -1250  # Vq × 1000
    (f,) = cm.CubeMarsParser().feed(frame)
    v = cm.decode_values(f.payload)
    assert v == _values()
    # 18900 ERPM / 21 pole pairs / 9 = 100 rpm at the output
    assert v is not None and v.output_speed_rad_s() == pytest.approx(100 * 2 * 3.14159265 / 60)


@pytest.mark.parametrize("code", list(range(7)))
def test_fault_codes(code: int) -> None:
    v = cm.decode_values(cm.encode_values(_values(code)))
    assert v is not None and v.fault == cm.MotorFault(code)
    assert cm.decode_values(cm.encode_values(_values(9))).fault is None  # type: ignore[union-attr]
    assert cm.decode_values(b"\x00" * 10) is None


def test_position_reply() -> None:
    (f,) = cm.CubeMarsParser().feed(cm.position_reply(-90.1234, OLD))
    assert f.command == 0x16 and cm.decode_position(f.payload) == pytest.approx(-90.1234)


def test_corrupt_length_byte_does_not_hide_next_frames() -> None:
    bad = bytearray(cm.set_current(1.0))
    bad[1] = 0x50  # claims 80 bytes: the parser must not wait for them
    parser = cm.CubeMarsParser()
    got = parser.feed(bytes(bad) + cm.set_speed(5))
    assert [f.command for f in got] == [0x49]
    assert parser.stats.resyncs == 1


commands = st.integers(0, 255)
payloads = st.binary(max_size=cm.MAX_LENGTH - 1)
framings = st.sampled_from([OLD, V3])


@PROPS
@given(st.binary(max_size=400), st.integers(1, 17))
def test_random_bytes_never_crash(data: bytes, chunk: int) -> None:
    parser = cm.CubeMarsParser()
    for i in range(0, len(data), chunk):
        parser.feed(data[i : i + chunk])
    assert parser.stats.bytes_in == len(data)


def _protocol_frame(item: tuple[int, bytes, cm.Framing, bytes]) -> bool:
    """A frame the protocol allows: a known command with its own length, or an unknown id."""
    c, p, f, _ = item
    allowed = cm.known_lengths(f.start, c)
    return allowed is None or len(p) + 1 in allowed


#: Traffic after the frames under test: junk that looks like a known frame's start makes the
#: parser wait for that frame's announced length (at most 101 bytes) before it gives up on
#: it, so the frames behind it come out once that many more bytes have arrived.
_TAIL = cm.get_values(cm.Framing.V3) * 15


@PROPS
@given(
    st.lists(
        st.tuples(commands, payloads, framings, st.binary(max_size=40)).filter(_protocol_frame),
        max_size=12,
    ),
    st.integers(1, 29),
)
def test_frames_in_garbage_all_recovered(
    items: list[tuple[int, bytes, cm.Framing, bytes]], chunk: int
) -> None:
    stream = b"".join(junk + cm.encode_frame(c, p, f) for c, p, f, junk in items) + _TAIL
    parser = cm.CubeMarsParser()
    got = []
    for i in range(0, len(stream), chunk):
        got += parser.feed(stream[i : i + chunk])
    assert got[: len(items)] == [cm.Frame(c, p, f) for c, p, f, _ in items]


def test_a_reply_whose_payload_holds_an_old_format_frame_is_never_lost() -> None:
    """Issue 25: a V3 values reply whose payload bytes form a valid old-format frame lost the
    real reply in 20 of 77 ways of splitting it across two reads; every split now gives the
    reply, and only the reply."""
    inner = cm.position_reply(12.3456, cm.Framing.OLD)  # 02 05 16 .. crc crc 03: valid
    payload = bytes(10) + inner + bytes(72 - 10 - len(inner))
    reply = cm.encode_frame(cm.command_id("get_values", cm.Framing.V3), payload, cm.Framing.V3)
    assert len(reply) == 78 and cm.CubeMarsParser().feed(inner)  # the inner bytes do parse
    for k in range(1, len(reply)):
        parser = cm.CubeMarsParser()
        got = parser.feed(reply[:k]) + parser.feed(reply[k:])
        assert got == [cm.Frame(0x45, payload, cm.Framing.V3)], k
        assert parser.stats.checksum_errors == 0 and parser.stats.dropped_bytes == 0


def test_a_known_command_with_a_foreign_length_is_rejected_at_once() -> None:
    bad = bytes([0xAA, 0x30, 0x47])  # set_current announcing 48 bytes instead of 5
    parser = cm.CubeMarsParser()
    assert parser.feed(bad + cm.set_current(1.5)) == [
        cm.CubeMarsParser().feed(cm.set_current(1.5))[0]
    ]
    assert parser.stats.dropped_bytes == 3


@PROPS
@given(st.floats(-100, 100), st.floats(-1e5, 1e5), st.floats(-2000, 2000), framings)
def test_command_encode_decode_identity(
    current: float, erpm: float, deg: float, f: cm.Framing
) -> None:
    frames = cm.set_current(current, f) + cm.set_speed(erpm, f) + cm.set_position(deg, f)
    got = [cm.decode_command(x) for x in cm.CubeMarsParser().feed(frames)]
    assert [g.value for g in got if g] == pytest.approx(
        [round(current * 1e3) / 1e3, round(erpm), round(deg * 1e6) / 1e6]
    )


def test_encode_values_names_a_field_it_cannot_hold() -> None:
    from dataclasses import replace

    ok = cm.decode_values(bytes(72))
    assert ok is not None
    with pytest.raises(ValueError, match=r"MotorValues\.position_deg: .* outside"):
        cm.encode_values(replace(ok, position_deg=3000.0))  # x 1e6 beyond int32
    with pytest.raises(ValueError, match=r"MotorValues\.duty: nan is not finite"):
        cm.encode_values(replace(ok, duty=float("nan")))


def test_a_fault_reply_whose_fault_byte_ends_an_old_format_frame_is_never_lost() -> None:
    """Issue 25: with fault code 3 (driver fault) the fault byte is the old format's end
    byte 0x03, so reserved bytes before it that form an old-format position reply made a
    valid false frame and lost the fault reply itself in 22 of 77 splits; every split now
    gives the reply, with its fault."""
    payload = bytearray(cm.encode_values(_values(fault=3)))
    assert payload[52] == 0x03
    inner = cm.position_reply(0.2, cm.Framing.OLD)  # 02 05 16 <int32> crc crc 03
    payload[53 - len(inner) : 53] = inner  # ends on the fault byte: reserved bytes 43..51
    assert payload[52] == 0x03 and cm.CubeMarsParser().feed(bytes(payload[43:53]))
    reply = cm.encode_frame(
        cm.command_id("get_values", cm.Framing.V3), bytes(payload), cm.Framing.V3
    )
    for k in range(1, len(reply)):
        parser = cm.CubeMarsParser()
        got = parser.feed(reply[:k]) + parser.feed(reply[k:])
        assert got == [cm.Frame(0x45, bytes(payload), cm.Framing.V3)], k
        values = cm.decode_values(got[0].payload)
        assert values is not None and values.fault == cm.MotorFault(3)


@pytest.mark.parametrize("value", [float("nan"), float("inf"), 3000.0])
def test_a_set_point_it_cannot_carry_names_the_command(value: float) -> None:
    from anklegait.errors import AnkleGaitError

    with pytest.raises(AnkleGaitError, match="position"):
        cm.set_position(value)


@pytest.mark.parametrize("chunk", [1, 2, 3])
def test_start_like_noise_fed_byte_by_byte_loses_no_reply(chunk: int) -> None:
    """The benchmark's noisy mix (20 bytes before every reply, two thirds 0xAA/0x02),
    through the one-byte-per-read shortcuts: every reply comes out, in order."""
    import numpy as np

    rng = np.random.default_rng(chunk)
    replies = [cm.values_reply(_values(fault=k % 7)) for k in range(200)]
    stream = bytearray()
    for r in replies:
        noise = rng.integers(0, 256, 20)
        starts = rng.random(20) < 2 / 3
        noise[starts] = rng.choice([0xAA, 0x02], int(starts.sum()))
        stream += bytes(noise.astype(np.uint8)) + r
    parser = cm.CubeMarsParser()
    got = [
        f for i in range(0, len(stream), chunk) for f in parser.feed(bytes(stream[i : i + chunk]))
    ]
    assert [cm.encode_frame(f.command, f.payload, f.framing) for f in got] == replies


def test_an_empty_read_is_nothing() -> None:
    """A read that returned no bytes (the loop polls every tick) changes nothing."""
    parser = cm.CubeMarsParser()
    assert parser.feed(b"") == [] and parser.feed(b"\x01") == [] and parser.feed(b"") == []
    assert parser.stats.dropped_bytes == 1
    assert parser.feed(b"\xaa") == [] and parser.feed(b"") == []
    assert len(parser.feed(cm.set_current(1.0)[1:])) == 1 and parser.feed(b"") == []


def _unknown_ids(start: int) -> list[int]:
    return [c for c in range(256) if cm.known_lengths(start, c) is None and c not in (0x02, 0xAA)]


_FILLER = [b for b in range(256) if b not in (0x02, 0xAA)]
false_starts = st.lists(
    st.one_of(
        st.tuples(st.sampled_from([0xAA, 0x02]), st.integers(1, cm.MAX_LENGTH)).flatmap(
            lambda sn: st.sampled_from(_unknown_ids(sn[0])).map(lambda c: bytes([*sn, c]))
        ),
        st.binary(min_size=1, max_size=5).map(
            lambda b: bytes(_FILLER[x % len(_FILLER)] for x in b)
        ),
    ),
    max_size=12,
).map(b"".join)


@PROPS
@given(false_starts, st.integers(0, 6), st.integers(1, 3))
def test_a_reply_behind_false_starts_comes_out_with_its_last_byte(
    junk: bytes, fault: int, chunk: int
) -> None:
    """Behind start bytes of unknown commands whose lengths run past it (read in small
    chunks), a reply is returned by the very read that completes it: the look-ahead never
    sleeps through a frame that ends (the fast path watches for new start bytes)."""
    reply = cm.values_reply(_values(fault=fault))
    stream = junk + reply + bytes([0x11]) * 120
    end = len(junk) + len(reply)  # the reply is complete once this many bytes are in
    parser = cm.CubeMarsParser()
    fed, at = 0, None
    for i in range(0, len(stream), chunk):
        part = stream[i : i + chunk]
        fed += len(part)
        if any(
            cm.encode_frame(f.command, f.payload, f.framing) == reply for f in parser.feed(part)
        ):
            at = fed
            break
    assert at is not None, "the reply was lost"
    assert at == min(len(stream), -(-end // chunk) * chunk)  # the read holding its last byte

"""AK10-9 MIT-mode CAN packing, and a round trip over a python-can virtual bus."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from anklegait.hardware.protocols import can_mit as mit


def test_centre_codes_and_special_frames() -> None:
    data = mit.pack_command(mit.MitCommand(0.0, 0.0, 0.0, 0.0, 0.0))
    # position 0 → 0x8000, velocity 0 → 0x800, Kp/Kd 0 → 0, torque 0 → 0x800
    assert data == bytes([0x80, 0x00, 0x80, 0x00, 0x00, 0x00, 0x08, 0x00])
    assert mit.ENTER.hex() == "fffffffffffffffc"
    assert mit.EXIT[-1] == 0xFD and mit.ZERO[-1] == 0xFE


def test_v3_order_differs() -> None:
    cmd = mit.MitCommand(1.0, -2.0, 100.0, 1.0, 5.0)
    assert mit.pack_command(cmd, v3=True) != mit.pack_command(cmd)
    back = mit.unpack_command(mit.pack_command(cmd, v3=True), v3=True)
    assert back.kp == pytest.approx(100.0, abs=0.2)


@settings(max_examples=150, deadline=None)
@given(
    st.floats(-12.5, 12.5), st.floats(-50, 50), st.floats(0, 500), st.floats(0, 5),
    st.floats(-65, 65), st.booleans(),
)  # fmt: skip
def test_pack_unpack_within_quantisation(
    p: float, v: float, kp: float, kd: float, t: float, v3: bool
) -> None:
    back = mit.unpack_command(mit.pack_command(mit.MitCommand(p, v, kp, kd, t), v3=v3), v3=v3)
    assert back.position_rad == pytest.approx(p, abs=25 / 2**16 + 1e-9)
    assert back.velocity_rad_s == pytest.approx(v, abs=100 / 2**12 + 1e-9)
    assert back.kp == pytest.approx(kp, abs=500 / 2**12 + 1e-9)
    assert back.kd == pytest.approx(kd, abs=5 / 2**12 + 1e-9)
    assert back.torque_nm == pytest.approx(t, abs=130 / 2**12 + 1e-9)


def test_reply_round_trip() -> None:
    r = mit.MitReply(3, -1.25, 4.0, -10.0, 35.0, 0)
    back = mit.unpack_reply(mit.pack_reply(r))
    assert back is not None and back.motor_id == 3 and back.temperature_c == 35.0
    assert back.position_rad == pytest.approx(-1.25, abs=1e-3)
    assert mit.unpack_reply(b"\x00" * 3) is None


def test_virtual_bus_round_trip() -> None:
    can = pytest.importorskip("can", reason="python-can is in the 'hardware' extra")
    from anklegait.hardware.can_motor import MitCanMotor, serve_mit_once

    with (
        can.Bus(interface="virtual", channel="anklegait-test", receive_own_messages=False) as host,
        can.Bus(interface="virtual", channel="anklegait-test", receive_own_messages=False) as dev,
    ):
        motor = MitCanMotor(host, motor_id=2)
        motor.enter()
        msg = dev.recv(1.0)
        assert msg is not None and bytes(msg.data) == mit.ENTER and msg.arbitration_id == 2
        motor.command(mit.MitCommand(0.5, 0.0, 100.0, 1.0, 2.0))
        got = serve_mit_once(dev, mit.MitReply(2, 0.49, 0.1, 1.9, 30.0, 0), timeout_s=1.0)
        assert got is not None and got.position_rad == pytest.approx(0.5, abs=1e-3)
        reply = motor.poll(timeout_s=1.0)
        assert reply is not None and reply.position_rad == pytest.approx(0.49, abs=1e-3)


def test_full_scale_minus_one_encodes_the_top_of_the_range_as_the_top_code() -> None:
    """Issue 25: 500 * (4095 / 500) rounds to 4094.9999; the manufacturer's driver
    multiplies first, giving 4095."""
    from anklegait.hardware.protocols.can_mit import MitLimits, float_to_uint

    lim = MitLimits(full_scale="pow2_minus_1")
    assert float_to_uint(500.0, 0.0, 500.0, 12, lim) == 4095
    assert float_to_uint(5.0, 0.0, 5.0, 12, lim) == 4095
    assert float_to_uint(0.0, 0.0, 500.0, 12, lim) == 0


def test_a_non_finite_command_is_one_clean_error() -> None:
    import math

    import pytest

    from anklegait.errors import AnkleGaitError
    from anklegait.hardware.protocols.can_mit import MitCommand

    with pytest.raises(AnkleGaitError, match=r"MitCommand\.kp: nan is not finite"):
        MitCommand(0.0, 0.0, math.nan, 1.0, 0.0)


def test_the_temperature_byte_offset_is_a_parameter() -> None:
    from anklegait.hardware.protocols.can_mit import MitLimits, MitReply, pack_reply, unpack_reply

    reply = MitReply(1, 0.0, 0.0, 0.0, temperature_c=35.0, error_code=0)
    assert pack_reply(reply)[6] == 35  # default, the manual's: the byte is °C as it is
    plus40 = MitLimits(temperature_offset_c=40.0)
    assert pack_reply(reply, plus40)[6] == 75
    got = unpack_reply(pack_reply(reply, plus40), plus40)
    assert got is not None and got.temperature_c == 35.0
    wrong = unpack_reply(pack_reply(reply, plus40))  # a +40 byte read raw: reads high (safe)
    assert wrong is not None and wrong.temperature_c == 75.0


def test_a_non_finite_reply_value_names_its_field() -> None:
    import math

    import pytest

    from anklegait.errors import AnkleGaitError
    from anklegait.hardware.protocols.can_mit import MitReply, pack_reply

    with pytest.raises(AnkleGaitError, match=r"MitReply\.torque_nm: nan"):
        pack_reply(MitReply(1, 0.0, 0.0, math.nan))
    with pytest.raises(AnkleGaitError, match=r"MitReply\.temperature_c: inf"):
        pack_reply(MitReply(1, 0.0, 0.0, 0.0, temperature_c=math.inf, error_code=0))


def test_each_temperature_offset_names_its_source() -> None:
    from anklegait.hardware.protocols.can_mit import MitLimits, temperature_source

    default = temperature_source(MitLimits())
    assert "offset 0 degC" in default and "Manual V1.0.8" in default
    plus40 = temperature_source(MitLimits(temperature_offset_c=40.0))
    assert "+ 40" in plus40 and "known temperature" in plus40
    assert "set by the user" in temperature_source(MitLimits(temperature_offset_c=10.0))

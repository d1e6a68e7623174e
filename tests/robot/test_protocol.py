"""The UDP packet format: round trips, and every kind of damage is detected."""

from __future__ import annotations

import struct
import zlib

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from comotion import InvalidInputError
from comotion.robot import (
    VERSION,
    Flag,
    MalformedPacketError,
    PacketType,
    decode,
    encode,
    split_state,
    state_size,
)

finite = st.floats(-1e6, 1e6, allow_nan=False)


@settings(max_examples=80, deadline=None)
@given(
    kind=st.sampled_from([PacketType.RESET, PacketType.COMMAND, PacketType.STATE]),
    seq=st.integers(0, 2**32 - 1),
    ack=st.integers(0, 2**32 - 1),
    stamp=st.floats(0, 1e9, allow_nan=False),
    flags=st.integers(0, 31),
    n_agents=st.integers(1, 3),
    n_dims=st.integers(1, 3),
    data=st.data(),
)
def test_round_trip(kind, seq, ack, stamp, flags, n_agents, n_dims, data) -> None:
    size = state_size(n_agents, n_dims) if kind is PacketType.STATE else n_agents * n_dims
    values = np.array(data.draw(st.lists(finite, min_size=size, max_size=size)))
    packet = decode(encode(kind, seq, stamp, n_agents, n_dims, values, ack=ack, flags=flags))
    assert (packet.type, packet.seq, packet.ack, packet.timestamp, int(packet.flags)) == (
        kind, seq, ack, stamp, flags)
    assert (packet.n_agents, packet.n_dims) == (n_agents, n_dims)
    np.testing.assert_array_equal(packet.values, values)


def test_state_fields_split_by_name() -> None:
    values = np.arange(state_size(2, 1), dtype=float)
    fields = split_state(decode(encode(PacketType.STATE, 1, 0.0, 2, 1, values)))
    assert fields["t"] == 0.0
    np.testing.assert_array_equal(fields["position"], [[1.0], [2.0]])
    np.testing.assert_array_equal(fields["force"], [[3.0], [4.0]])
    assert fields["orientation"].shape == (2, 4)
    assert fields["object_orientation"].shape == (4,)


def test_error_packets_carry_text() -> None:
    packet = decode(encode(PacketType.ERROR, 3, 1.0, 1, 1, ack=2, text="command refused"))
    assert (packet.type, packet.ack, packet.text) == (PacketType.ERROR, 2, "command refused")


@settings(max_examples=100, deadline=None)
@given(position=st.integers(0, 8 * 6 + 27), bit=st.integers(0, 7))
def test_any_flipped_bit_is_detected(position: int, bit: int) -> None:
    data = bytearray(encode(PacketType.COMMAND, 7, 2.5, 2, 3, np.arange(6.0)))
    data[position % len(data)] ^= 1 << bit
    with pytest.raises(MalformedPacketError):
        decode(bytes(data))


@settings(max_examples=60, deadline=None)
@given(cut=st.integers(0, 75))
def test_truncated_packets_are_rejected(cut: int) -> None:
    data = encode(PacketType.COMMAND, 7, 2.5, 2, 3, np.arange(6.0))
    with pytest.raises(MalformedPacketError):
        decode(data[:cut])


def _rechecksum(body: bytes) -> bytes:
    return body + struct.pack("<I", zlib.crc32(body))


def test_exact_reasons() -> None:
    good = encode(PacketType.COMMAND, 1, 0.0, 1, 1, np.array([0.5]))[:-4]
    with pytest.raises(MalformedPacketError) as info:
        decode(b"\x00" * 5)
    assert str(info.value) == "packet too short: 5 bytes, a packet has at least 32"
    with pytest.raises(MalformedPacketError) as info:
        decode(_rechecksum(good[:2] + bytes([VERSION + 1]) + good[3:]))
    assert str(info.value) == "unsupported protocol version 3, expected 1 or 2"
    with pytest.raises(MalformedPacketError) as info:
        decode(_rechecksum(b"XY" + good[2:]))
    assert str(info.value) == "bad magic b'XY', expected b'CM'"
    with pytest.raises(MalformedPacketError) as info:
        decode(_rechecksum(good[:3] + bytes([9]) + good[4:]))
    assert str(info.value) == "unknown packet type 9"
    nan = _rechecksum(good[:-8] + struct.pack("<d", float("nan")))
    with pytest.raises(MalformedPacketError) as info:
        decode(nan)
    assert str(info.value) == "COMMAND payload holds NaN or infinite values (value 0 of 1 is nan)"


def test_encode_checks_sizes() -> None:
    with pytest.raises(InvalidInputError) as info:
        encode(PacketType.COMMAND, 1, 0.0, 2, 3, np.zeros(5))
    assert str(info.value) == "a COMMAND packet for 2 agent(s) x 3 dim(s) carries 6 values, got 5"
    with pytest.raises(InvalidInputError, match=r"seq must be in \[0, 4294967295\], got -1"):
        encode(PacketType.COMMAND, -1, 0.0, 1, 1, np.zeros(1))
    assert Flag.HOLD | Flag.FORCE_STOP == 9


def test_the_protocol_layout_is_what_the_plant_measures_and_the_client_reads() -> None:
    from comotion.robot import OBJECT_FIELDS, STATE_FIELDS, state_values
    from comotion.sim.mujoco import MujocoPlant

    plant = MujocoPlant("stick", axes="xz")
    measurement = plant.reset(np.array([[0.75, 0.7], [0.75, 0.7]]))
    names = [name for name, _ in STATE_FIELDS + OBJECT_FIELDS]
    assert set(names) - {"position", "force"} <= set(measurement.extra)
    packet = decode(encode(PacketType.STATE, 1, 0.0, 2, 2, state_values(measurement)))
    fields = split_state(packet)
    assert fields["t"] == measurement.t
    np.testing.assert_array_equal(fields["position"], measurement.position)
    np.testing.assert_array_equal(fields["force"], measurement.force)
    for name in names[2:]:
        np.testing.assert_array_equal(fields[name], measurement.extra[name])


def test_hkdf_gives_the_rfc_5869_test_vector() -> None:
    from comotion.robot import hkdf

    okm = hkdf(bytes([0x0B] * 22), salt=bytes(range(13)), info=bytes(range(0xF0, 0xFA)),
               length=42)
    assert okm.hex() == ("3cb25f25faacd57a90434f64d0362f2a2d2d0a90cf1a5a4c5db02d56ecc4c5bf"
                         "34007208d5b887185865")


@given(st.lists(st.integers(0, 300), max_size=60))
def test_the_replay_window_flags_exactly_what_was_seen_or_fell_out(seqs: list[int]) -> None:
    from comotion.robot import ReplayWindow

    window, seen = ReplayWindow(size=64), set()
    for seq in seqs:
        highest = max(seen, default=-1)
        assert window.seen(seq) == (seq in seen or seq <= highest - 64)
        if not window.seen(seq):
            window.mark(seq)
            seen.add(seq)


def test_a_session_tag_binds_the_session_and_the_direction() -> None:
    from comotion.robot import AuthenticationError, SessionKeys, Stage, check_tag, seal, unseal

    key = bytes(range(32))
    keys = SessionKeys.derive(key, b"c" * 32, b"s" * 32)
    other = SessionKeys.derive(key, b"c" * 32, b"t" * 32)  # another server nonce
    packet = encode(PacketType.COMMAND, 7, 1.0, 1, 2, np.array([0.1, 0.2]))
    data = seal(packet, Stage.SESSION, keys.client, keys.session_id, 0)
    trailer = unseal(data)
    assert (trailer.stage, trailer.session_id, trailer.packet) == (Stage.SESSION,
                                                                   keys.session_id, packet)
    assert decode(trailer.packet).seq == 7 and len(data) == len(packet) + 2 + 8 + 2 + 32
    check_tag(data, keys.client)
    assert keys.session_id != other.session_id
    flipped = data[:-1] + bytes([data[-1] ^ 1])
    for bad, mac_key in ((flipped, keys.client), (data, keys.server), (data, other.client)):
        with pytest.raises(AuthenticationError) as info:
            check_tag(bad, mac_key)
        assert str(info.value) == ("packet authentication tag (HMAC-SHA256) does not match "
                                   "the shared key")
    with pytest.raises(AuthenticationError) as info:
        unseal(packet)  # no trailer
    assert str(info.value) == "datagram carries no authentication trailer"


def test_a_state_field_of_the_wrong_size_is_refused_not_cut() -> None:
    from comotion.robot import state_values
    from comotion.sim import Measurement

    longer = Measurement(0.0, np.zeros((2, 2)), np.zeros((2, 3)))  # 6 forces for 2 x 2 slots
    with pytest.raises(InvalidInputError, match="^measurement force holds 6 values, a "
                                                "version-1 state for 2 agent"):
        state_values(longer)

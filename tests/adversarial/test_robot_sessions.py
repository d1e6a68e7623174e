"""A session belongs to the client that opened it; beyond loopback, a shared key.

Client A streams to a lockstep server on 127.0.0.1 while a second socket (another port) sends a
RESET and commands: they are refused with one ERROR line and counted, the arm is not moved, and
A carries on. With a shared key, datagrams with a bad or missing HMAC tag are dropped and
counted (a plain packet or HELLO that fails gets one unauthenticated notice, nothing more).
"""

from __future__ import annotations

import socket
import time
from pathlib import Path

import numpy as np
import pytest
from _robot_helpers import RecordingPlant

from comotion import FileFormatError, InvalidInputError
from comotion.cli import main
from comotion.robot import (
    MODE_CODES,
    ErrorCode,
    PacketType,
    RobotConnectionError,
    RobotServer,
    Stage,
    UdpPlant,
    decode,
    encode,
    handshake_key,
    read_key,
    seal,
)
from comotion.sim.mujoco import MujocoPlant

pytestmark = pytest.mark.network

KEY = b"0123456789abcdef-shared-secret"


@pytest.fixture(scope="module")
def plant() -> RecordingPlant:
    return RecordingPlant(MujocoPlant("table-contact", axes="z"))


def ask(sock: socket.socket, data: bytes, address: tuple[str, int]) -> object:
    """Send one datagram and return the decoded answer, or None if none comes in 0.3 s."""
    sock.sendto(data, address)
    sock.settimeout(0.3)
    try:
        return decode(sock.recv(8192))
    except TimeoutError:
        return None


def reset_packet(seq: int, z: float) -> bytes:
    return encode(PacketType.RESET, seq, time.monotonic(), 1, 1, np.array([z]),
                  flags=MODE_CODES["lockstep"])


def hello(seq: int, z: float, key: bytes) -> bytes:
    """The first datagram of a handshake under ``key``."""
    return seal(reset_packet(seq, z), Stage.HELLO, handshake_key(key), b"n" * 32)


def test_another_client_cannot_take_over_a_live_session(plant: RecordingPlant) -> None:
    with RobotServer(plant, mode="lockstep") as server, \
            UdpPlant(server.address[1], n_agents=1, n_dims=1, mode="lockstep") as owner, \
            socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as intruder:
        owner.reset([[0.9]])
        for _ in range(5):
            owner.step([[0.9]])
        applied = len(plant.applied)
        answer = ask(intruder, reset_packet(1, 0.7), server.address)
        command = encode(PacketType.COMMAND, 2, time.monotonic(), 1, 1, np.array([0.7]))
        second = ask(intruder, command, server.address)
        assert len(plant.applied) == applied  # nothing moved, nothing was reset
        measurement = owner.step([[0.9]])  # the owner carries on
        assert server.stats["not_owner"] == 2 and server.stats["resets"] == 1
    for refusal in (answer, second):
        assert refusal.type is PacketType.ERROR and refusal.error is ErrorCode.NOT_OWNER
        assert refusal.text == "refused: another client owns the session"
    assert measurement.position[0, 0] == pytest.approx(0.9, abs=2e-3)


def test_an_expired_session_may_be_taken_and_its_owner_is_told(plant: RecordingPlant) -> None:
    with RobotServer(plant, mode="lockstep", session_timeout_s=0.2) as server, \
            UdpPlant(server.address[1], n_agents=1, n_dims=1, mode="lockstep") as first, \
            UdpPlant(server.address[1], n_agents=1, n_dims=1, mode="lockstep") as second:
        first.reset([[0.9]])
        first.step([[0.9]])
        time.sleep(0.3)  # the owner falls silent for longer than the session timeout
        second.reset([[0.85]])
        with pytest.raises(RobotConnectionError) as info:
            first.step([[0.9]])
        second.step([[0.85]])
    assert str(info.value) == ("robot server: session ended: the session expired after 0.2 s "
                               "without a packet")


def test_with_a_key_bad_and_missing_tags_are_dropped_and_counted(plant: RecordingPlant) -> None:
    with RobotServer(plant, mode="lockstep", key=KEY) as server, \
            UdpPlant(server.address[1], n_agents=1, n_dims=1, mode="lockstep",
                     key=KEY) as owner, \
            socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as forger:
        owner.reset([[0.9]])
        good = owner.step([[0.9]])
        answers = [ask(forger, hello(1, 0.7, b"not-the-key-0123456789"), server.address),
                   ask(forger, reset_packet(2, 0.7), server.address)]
        flipped = bytearray(hello(3, 0.7, KEY))
        flipped[-1] ^= 1
        answers.append(ask(forger, bytes(flipped), server.address))
        owner.step([[0.9]])
        assert server.stats["bad_tag"] == 3 and server.stats["resets"] == 1
        assert server.stats["challenges"] == 1  # the owner's only
    for answer in answers:  # a notice without a secret, no challenge, nothing moved
        assert answer.type is PacketType.ERROR and answer.error is ErrorCode.AUTH_FAILED
        assert answer.text == ("authentication failed: this server drops datagrams that are "
                               "not authenticated under its shared key")
    assert good.position[0, 0] == pytest.approx(0.9, abs=2e-3)


def test_a_client_without_the_key_gets_no_session(plant: RecordingPlant) -> None:
    with RobotServer(plant, mode="lockstep", key=KEY) as server, \
            UdpPlant(server.address[1], n_agents=1, n_dims=1, mode="lockstep",
                     reset_timeout_s=0.3) as client:
        with pytest.raises(RobotConnectionError) as info:
            client.reset([[0.9]])
        assert server.stats["bad_tag"] >= 1 and server.stats["resets"] == 0
    assert str(info.value) == ("robot server: authentication failed: this server drops "
                               "datagrams that are not authenticated under its shared key")


def test_beyond_loopback_a_key_is_required(plant: RecordingPlant) -> None:
    with pytest.raises(InvalidInputError) as info:
        RobotServer(plant, host="0.0.0.0", mode="lockstep")
    assert str(info.value) == ("host 0.0.0.0 is not a loopback address: serving beyond "
                               "loopback needs a shared key (--key-file)")


def test_serve_refuses_a_public_address_without_a_key(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["sim", "serve", "--scene", "table-contact", "--axes", "z", "--host", "0.0.0.0",
                 "--port", "0"]) == 2
    assert capsys.readouterr().err == (
        "comotion: error: host 0.0.0.0 is not a loopback address: serving beyond loopback "
        "needs a shared key (--key-file)\n")


def test_key_files_are_read_and_checked(tmp_path: Path) -> None:
    path = tmp_path / "robot.key"
    path.write_bytes(KEY + b"\n")
    path.chmod(0o600)
    assert read_key(path) == KEY
    path.write_bytes(b"short\n")
    with pytest.raises(FileFormatError) as info:
        read_key(path)
    assert str(info.value) == (f"the key file {path} holds 5 bytes, a shared key needs at "
                               "least 16")
    with pytest.raises(FileFormatError, match="cannot read the key file .*missing.key"):
        read_key(tmp_path / "missing.key")

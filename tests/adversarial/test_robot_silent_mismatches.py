"""Nothing in the loop's set-up fails silently: key files, NaN commands, resets off their pose.

A key file that others may read, a device, a FIFO or a key without entropy is refused at once
with one line naming the file; a NaN command is answered with an ERROR naming the problem; a
reset whose arms settle away from the asked pose is flagged by the server and raised by the
client.
"""

from __future__ import annotations

import os
import socket
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from comotion import FileFormatError, InvalidInputError
from comotion.cli import main
from comotion.robot import (
    MODE_CODES,
    ErrorCode,
    PacketType,
    ResetIncompleteError,
    RobotServer,
    UdpPlant,
    decode,
    encode,
)
from comotion.robot import read_key as read_key_file
from comotion.sim import Measurement
from comotion.sim.mujoco import MujocoPlant

KEY = b"0123456789abcdef-shared-secret"


def key_file(tmp_path: Path, content: bytes, mode: int) -> Path:
    path = tmp_path / "robot.key"
    path.write_bytes(content)
    path.chmod(mode)
    return path


@pytest.mark.parametrize("mode", [0o644, 0o666, 0o640, 0o604])
def test_a_key_file_others_may_read_is_refused(tmp_path: Path, mode: int) -> None:
    path = key_file(tmp_path, KEY, mode)
    with pytest.raises(FileFormatError) as info:
        read_key_file(path)
    assert str(info.value) == (f"the key file {path} has mode {mode:04o}, open to its group or "
                               f"others: chmod 600 {path}")


@pytest.mark.parametrize(("content", "distinct"), [(b" " * 16, 1), (b"\0" * 64, 1),
                                                   (b"abababababababab", 2)])
def test_a_key_without_entropy_is_refused(tmp_path: Path, content: bytes,
                                          distinct: int) -> None:
    path = key_file(tmp_path, content, 0o600)
    with pytest.raises(FileFormatError) as info:
        read_key_file(path)
    assert str(info.value) == (
        f"the key file {path} holds only {distinct} distinct byte value(s), a shared key needs "
        "at least 8 (make one with: head -c 32 /dev/urandom)")
    plant = MujocoPlant("table-contact", axes="z")
    with pytest.raises(InvalidInputError, match="^key holds only"):
        RobotServer(plant, key=content)


def test_a_device_is_not_a_key_file() -> None:
    with pytest.raises(FileFormatError) as info:
        read_key_file("/dev/zero")
    assert str(info.value) == ("the key file /dev/zero is not a regular file (a character "
                               "device)")


def test_a_fifo_is_refused_without_blocking(tmp_path: Path) -> None:
    path = tmp_path / "robot.key"
    os.mkfifo(path, 0o600)
    outcome: list[BaseException] = []

    def read() -> None:
        try:
            read_key_file(path)
        except BaseException as error:
            outcome.append(error)

    thread = threading.Thread(target=read, daemon=True)
    thread.start()
    thread.join(10.0)
    blocked = thread.is_alive()
    if blocked:  # release the reader blocked in open()
        writer = os.open(path, os.O_WRONLY | os.O_NONBLOCK)
        os.close(writer)
        thread.join(10.0)
    assert not blocked
    assert str(outcome[0]) == f"the key file {path} is not a regular file (a FIFO)"


def test_serve_refuses_an_open_key_file_in_one_line(tmp_path: Path,
                                                    capsys: pytest.CaptureFixture[str]) -> None:
    path = key_file(tmp_path, KEY, 0o644)
    assert main(["sim", "serve", "--scene", "table-contact", "--axes", "z", "--port", "0",
                 "--duration", "0.5", "--key-file", str(path)]) == 2
    assert capsys.readouterr().err == (f"comotion: error: the key file {path} has mode 0644, "
                                       f"open to its group or others: chmod 600 {path}\n")


@pytest.mark.network
def test_a_nan_command_is_answered_with_an_error_naming_it() -> None:
    plant = MujocoPlant("table-contact", axes="z")
    with RobotServer(plant, mode="lockstep") as server, \
            socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as client:
        client.settimeout(2.0)
        client.sendto(encode(PacketType.RESET, 1, time.monotonic(), 1, 1, np.array([0.9]),
                             flags=MODE_CODES["lockstep"]), server.address)
        _, session = client.recvfrom(8192)
        answers = []
        for seq, value in ((2, np.nan), (3, np.inf)):
            client.sendto(encode(PacketType.COMMAND, seq, time.monotonic(), 1, 1,
                                 np.array([value])), session)
            answers.append(decode(client.recv(8192)))
        assert server.stats["accepted"] == 0 and server.stats["non_finite"] == 2
    for seq, (answer, value) in enumerate(zip(answers, ("nan", "inf"), strict=True), start=2):
        assert answer.type is PacketType.ERROR and answer.error is ErrorCode.REFUSED
        assert answer.ack == seq
        assert answer.text == ("command refused, the arms hold: COMMAND payload holds NaN or "
                               f"infinite values (value 0 of 1 is {value})")


class ShortResetPlant:
    """A driver whose reset travels at most 65 mm from where the arm is (as a real arm's reset
    stopped by its own limits would), then settles there."""

    def __init__(self) -> None:
        self.plant = MujocoPlant("table-contact", axes="z")
        self.dt, self.n_agents, self.n_dims = self.plant.dt, 1, 1
        self.workspace = self.plant.workspace
        self.position: np.ndarray | None = None

    def check_command(self, command: np.ndarray) -> np.ndarray:
        return self.plant.check_command(command)

    def reset(self, position: np.ndarray) -> Measurement:
        target = np.asarray(position, dtype=float)
        if self.position is not None:
            target = self.position + np.clip(target - self.position, -0.065, 0.065)
        measurement = self.plant.reset(target)
        self.position = np.array(measurement.position)
        return measurement

    def step(self, command: np.ndarray) -> Measurement:
        measurement = self.plant.step(command)
        self.position = np.array(measurement.position)
        return measurement


@pytest.mark.network
def test_a_reset_that_stops_short_of_its_pose_is_flagged_and_raised() -> None:
    from comotion.robot import Flag

    with RobotServer(ShortResetPlant(), mode="lockstep") as server, \
            UdpPlant(server.address[1], n_agents=1, n_dims=1, mode="lockstep") as client:
        client.reset([[0.9]])
        z = 0.9
        for _ in range(60):  # down at 0.5 m/s to 0.75 m
            z -= 0.5 * 0.005
            moving = client.step([[z]])
        with pytest.raises(ResetIncompleteError) as info:
            client.reset([[0.9]])
        assert server.stats["reset_incomplete"] == 1
    measurement = info.value.measurement
    miss = 0.9 - moving.position[0, 0] - 0.065
    assert measurement.extra["flags"] & Flag.RESET_INCOMPLETE
    assert measurement.extra["reset_error_m"] == pytest.approx(miss, abs=2e-3)
    assert str(info.value) == (
        f"the robot server's reset settled {measurement.extra['reset_error_m'] * 1e3:.1f} mm "
        "from the asked position; the arms hold there: reset again")


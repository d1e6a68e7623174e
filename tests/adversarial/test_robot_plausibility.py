"""One implausible packet cannot lock a session.

A command stamped 1000 s ahead used to become the baseline delay (every later command stale);
one with sequence number 2^32 - 1 used to become the last sequence (every later one out of
order). Both are now rejected, counted, and the session carries on.
"""

from __future__ import annotations

import numpy as np
import pytest
from _robot_helpers import RecordingPlant

from comotion.robot import MODE_CODES, PacketType, RobotServer, SafetyLimits, encode
from comotion.sim.mujoco import MujocoPlant

NOW = 100.0


def session() -> RobotServer:
    server = RobotServer(RecordingPlant(MujocoPlant("table-contact", axes="z")),
                         mode="lockstep")
    server.handle_datagram(encode(PacketType.RESET, 1, NOW, 1, 1, np.array([0.9]),
                                  flags=MODE_CODES["lockstep"]), ("127.0.0.1", 1), NOW)
    return server


def command(server: RobotServer, seq: int, stamp: float, received: float) -> None:
    server.handle_datagram(encode(PacketType.COMMAND, seq, stamp, 1, 1, np.array([0.9])),
                           ("127.0.0.1", 1), received)


@pytest.mark.parametrize("ahead", [1000.0, 0.5])
def test_a_command_stamped_in_the_future_is_rejected_not_adopted(ahead: float) -> None:
    server = session()
    try:
        command(server, 2, NOW + 0.005 + ahead, NOW + 0.006)
        for k in range(3, 13):
            command(server, k, NOW + 0.005 * k, NOW + 0.005 * k + 0.001)
    finally:
        server.stop()
    assert server.stats["implausible_timestamp"] == 1
    assert (server.stats["accepted"], server.stats["stale"]) == (10, 0)


def test_a_sequence_jump_is_rejected_not_adopted() -> None:
    server = session()
    try:
        command(server, 2**32 - 1, NOW + 0.005, NOW + 0.006)
        command(server, 2 + SafetyLimits().max_seq_jump, NOW + 0.006, NOW + 0.007)
        for k in range(2, 12):
            command(server, k, NOW + 0.005 * k, NOW + 0.005 * k + 0.001)
        command(server, 11 + SafetyLimits().max_seq_jump, NOW + 0.07, NOW + 0.071)  # lost ones
    finally:
        server.stop()
    assert server.stats["seq_jump"] == 2 and server.stats["out_of_order"] == 0
    assert server.stats["accepted"] == 11


def test_a_reset_with_a_sequence_jump_does_not_lock_the_owner_out() -> None:
    server = session()
    try:
        server.handle_datagram(encode(PacketType.RESET, 2**32 - 1, NOW + 0.01, 1, 1,
                                      np.array([0.9]), flags=MODE_CODES["lockstep"]),
                               ("127.0.0.1", 1), NOW + 0.011)
        for k in range(2, 6):
            command(server, k, NOW + 0.005 * k, NOW + 0.005 * k + 0.001)
    finally:
        server.stop()
    assert (server.stats["seq_jump"], server.stats["resets"], server.stats["accepted"]) == (
        1, 1, 4)

"""The robot server and client over real UDP sockets on 127.0.0.1, with and without faults."""

from __future__ import annotations

import socket
import time

import numpy as np
import pytest

from comotion import InvalidInputError, SafetyError
from comotion.robot import (
    MODE_CODES,
    FaultyLink,
    Flag,
    LinkFaults,
    PacketType,
    RobotConnectionError,
    RobotServer,
    SafePlant,
    SafetyLimits,
    UdpPlant,
    encode,
)
from comotion.sim import Measurement
from comotion.sim.mujoco import MujocoPlant

pytestmark = pytest.mark.network

LIMITS = SafetyLimits(max_velocity=0.5, max_acceleration=5.0, max_force=250.0,
                      watchdog_s=0.05)


class RecordingPlant:
    """Forwards to a plant and records every position the server applied."""

    def __init__(self, plant: MujocoPlant) -> None:
        self.plant = plant
        self.dt, self.n_agents, self.n_dims = plant.dt, plant.n_agents, plant.n_dims
        self.workspace = plant.workspace
        self.applied: list[np.ndarray] = []

    def check_command(self, command: np.ndarray) -> np.ndarray:
        return self.plant.check_command(command)

    def reset(self, position: np.ndarray) -> Measurement:
        measurement = self.plant.reset(position)
        self.applied = [np.array(measurement.position)]  # where the safety filter starts
        return measurement

    def step(self, command: np.ndarray) -> Measurement:
        self.applied.append(np.array(command, dtype=float))
        return self.plant.step(command)


@pytest.fixture(scope="module")
def table_plant() -> RecordingPlant:
    return RecordingPlant(MujocoPlant("table-contact", axes="z"))


def assert_within_limits(applied: list[np.ndarray], dt: float) -> None:
    trace = np.array(applied)[:, :, 0]
    velocity = np.diff(trace, axis=0) / dt
    acceleration = np.diff(np.vstack([np.zeros((1, trace.shape[1])), velocity]), axis=0) / dt
    assert np.max(np.abs(velocity)) <= LIMITS.max_velocity * (1 + 1e-6)
    assert np.max(np.abs(acceleration)) <= LIMITS.max_acceleration * (1 + 1e-6)


def descent(n: int, dt: float = 0.005) -> np.ndarray:
    """A 1-D descent from 0.9 m at 0.1 m/s, as (n, 1, 1) commands."""
    return (0.9 - 0.1 * dt * np.arange(1, n + 1)).reshape(n, 1, 1)


def test_lockstep_loop_matches_the_in_process_plant(table_plant: RecordingPlant) -> None:
    reference = SafePlant(MujocoPlant("table-contact", axes="z"), LIMITS)  # the same filter
    reference.reset([[0.9]])
    expected = [reference.step(c).position for c in descent(40)]
    with RobotServer(table_plant, limits=LIMITS, mode="lockstep") as server, \
            UdpPlant(server.address[1], n_agents=1, n_dims=1, mode="lockstep") as client:
        first = client.reset([[0.9]])
        got = [client.step(c).position for c in descent(40)]
    assert first.t == 0.0
    np.testing.assert_allclose(got, expected, atol=1e-9)  # same physics, bit for bit
    assert_within_limits(table_plant.applied, 0.005)


def test_random_and_truncated_datagrams_do_not_stop_the_server(
    table_plant: RecordingPlant,
) -> None:
    rng = np.random.default_rng(5)
    with RobotServer(table_plant, limits=LIMITS, mode="lockstep") as server, \
            UdpPlant(server.address[1], n_agents=1, n_dims=1, mode="lockstep") as client:
        client.reset([[0.9]])
        valid = encode(PacketType.COMMAND, 99, time.monotonic(), 1, 1, np.array([0.89]))
        attacker = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            for k in range(10_000):
                if k % 2:
                    junk = rng.bytes(int(rng.integers(0, 120)))
                else:
                    junk = valid[: int(rng.integers(0, len(valid)))]
                attacker.sendto(junk, server.address)
                if k % 500 == 0:
                    time.sleep(0.002)  # let the server drain: bounded socket buffers
        finally:
            attacker.close()
        # Loopback UDP may drop datagrams when the socket buffer is full (a loaded machine):
        # wait until the server has drained what arrived, then count only those.
        deadline = time.monotonic() + 5.0
        seen = -1
        while server.stats["received"] != seen and time.monotonic() < deadline:
            seen = server.stats["received"]
            time.sleep(0.1)
        assert server.running
        for _ in range(60):
            measurement = client.step([[0.895]])
    stats = server.stats
    from_client = (stats["resets"] + stats["accepted"] + stats["duplicate"]
                   + stats["out_of_order"] + stats["stale"])
    junk_received = stats["received"] - from_client
    assert junk_received >= 1_000
    # every junk datagram that arrived was rejected: parsed, or dropped over the peer's budget
    assert stats["malformed"] + stats["over_budget"] == junk_received
    assert stats["accepted"] == 60
    assert measurement.position[0, 0] == pytest.approx(0.895, abs=2e-3)


def test_duplicate_stale_and_out_of_order_commands_are_dropped(
    table_plant: RecordingPlant,
) -> None:
    server = RobotServer(table_plant, limits=LIMITS, mode="lockstep")
    try:
        peer = ("127.0.0.1", 1)
        now = 100.0
        server.handle_datagram(encode(PacketType.RESET, 1, now, 1, 1, np.array([0.9]),
                                      flags=MODE_CODES["lockstep"]), peer, now)
        for seq, stamp, received in [(2, now + 0.005, now + 0.006),   # accepted
                                     (2, now + 0.005, now + 0.007),   # duplicate
                                     (4, now + 0.015, now + 0.016),   # accepted (3 was lost)
                                     (3, now + 0.010, now + 0.017),   # out of order
                                     (5, now + 0.020, now + 0.300)]:  # 0.28 s late: stale
            server.handle_datagram(encode(PacketType.COMMAND, seq, stamp, 1, 1,
                                          np.array([0.9])), peer, received)
        other = encode(PacketType.COMMAND, 6, now + 0.025, 1, 1, np.array([0.9]))
        server.handle_datagram(other, ("127.0.0.1", 2), now + 0.026)  # not the session peer
    finally:
        server.stop()
    assert (server.stats["accepted"], server.stats["duplicate"], server.stats["out_of_order"],
            server.stats["stale"], server.stats["not_owner"]) == (2, 1, 1, 1, 1)
    assert server.stats["periods"] == 2


def test_unsafe_commands_are_refused_and_the_arm_holds(table_plant: RecordingPlant) -> None:
    with RobotServer(table_plant, limits=LIMITS, mode="lockstep") as server, \
            UdpPlant(server.address[1], n_agents=1, n_dims=1, mode="lockstep") as client:
        client.reset([[0.9]])
        held = client.step([[0.9]]).position
        with pytest.raises(InvalidInputError) as info:
            client.step([[0.2]])
        assert str(info.value) == (
            "robot server: command refused, the arms hold: command for arm 'arm' is outside the "
            "table-contact workspace [[0.4, -0.3, 0.55], [0.8, 0.3, 1.2]] m, got [0.6, 0.0, 0.2]")
        with pytest.raises(InvalidInputError, match="command must contain only finite values"):
            client.step([[np.nan]])  # refused by the client before anything is sent
        after = client.step([[0.9]])
        assert server.stats["unsafe_command"] == 1
    np.testing.assert_allclose(after.position, held, atol=1e-3)
    assert after.extra["flags"] & Flag.COMMAND_REJECTED


def test_far_jumps_are_clamped_and_flagged(table_plant: RecordingPlant) -> None:
    with RobotServer(table_plant, limits=LIMITS, mode="lockstep") as server, \
            UdpPlant(server.address[1], n_agents=1, n_dims=1, mode="lockstep") as client:
        client.reset([[0.9]])
        flags = Flag.NONE
        for _ in range(10):
            flags |= client.step([[0.7]]).extra["flags"]
        assert server.filter.counts["velocity_clamped"] > 0
    assert flags & Flag.ACCELERATION_CLAMPED
    assert_within_limits(table_plant.applied, 0.005)


def test_port_in_use_is_a_clear_error(table_plant: RecordingPlant) -> None:
    with RobotServer(table_plant, mode="lockstep") as server:
        port = server.address[1]
        with pytest.raises(InvalidInputError) as info:
            RobotServer(table_plant, port=port)
    assert str(info.value) == f"port {port} on 127.0.0.1 is in use"


def test_client_stops_the_skill_when_states_stop(table_plant: RecordingPlant) -> None:
    server = RobotServer(table_plant, limits=LIMITS, mode="lockstep").start()
    client = UdpPlant(server.address[1], n_agents=1, n_dims=1, mode="lockstep",
                      state_timeout_s=0.2)
    try:
        client.reset([[0.9]])
        client.step([[0.9]])
        server.stop()
        with pytest.raises(RobotConnectionError) as info:
            client.step([[0.9]])
        assert str(info.value) == "robot server: session ended: the server is shutting down"
        with pytest.raises(RobotConnectionError, match="the robot link is stopped"):
            client.step([[0.9]])
    finally:
        client.close()
    silent = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)  # a server that never answers
    silent.bind(("127.0.0.1", 0))
    port = silent.getsockname()[1]
    try:
        with UdpPlant(port, n_agents=1, n_dims=1, reset_timeout_s=0.2) as client, \
                pytest.raises(RobotConnectionError) as info:
            client.reset([[0.9]])
    finally:
        silent.close()
    assert str(info.value) == (
        f"no state from the robot server at 127.0.0.1:{port} for 0.2 s; the skill was stopped")


def test_realtime_watchdog_holds_when_the_stream_is_lost() -> None:
    plant = RecordingPlant(MujocoPlant("table-contact", axes="z"))
    with RobotServer(plant, limits=LIMITS, mode="realtime") as server, \
            UdpPlant(server.address[1], n_agents=1, n_dims=1, mode="realtime") as client:
        client.reset([[0.9]])
        for command in descent(40):
            client.step(command)
        last_command = float(descent(40)[-1, 0, 0])
        time.sleep(0.3)  # the stream is lost: the server keeps its loop and holds
        periods_while_silent = server.stats["periods"]
        held = server.last_measurement
        # One hold for the lost stream; a loaded machine may delay the stream past the
        # watchdog earlier too, and each such gap holds once more.
        assert server.stats["holds"] >= 1
        assert server.running
    assert periods_while_silent > 40
    applied = np.array(plant.applied)[-20:, 0, 0]
    assert np.ptp(applied) < 1e-9  # the target no longer moves
    assert abs(applied[-1] - last_command) < 0.005  # held near the last command
    assert held.position[0, 0] == pytest.approx(applied[-1], abs=2e-3)
    assert_within_limits(plant.applied, 0.005)


def test_loop_survives_loss_spikes_duplicates_and_reordering(
    table_plant: RecordingPlant,
) -> None:
    faults = LinkFaults(loss=0.1, spike_probability=0.05, spike_s=0.02, duplicate=0.1,
                        reorder=0.1)
    reference = SafePlant(MujocoPlant("table-contact", axes="z"), LIMITS)  # the same filter
    reference.reset([[0.9]])
    commands = descent(150)
    expected = [reference.step(c).position for c in commands]
    with RobotServer(table_plant, limits=LIMITS, mode="lockstep") as server, \
            FaultyLink(server.address[1], faults, np.random.default_rng(1)) as link, \
            UdpPlant(link.port, n_agents=1, n_dims=1, mode="lockstep", retransmit_s=0.01,
                     state_timeout_s=1.0) as client:
        client.reset([[0.9]])
        got = [client.step(c).position for c in commands]
    assert link.counts["dropped"] > 10 and link.counts["duplicated"] > 10
    assert link.counts["reordered"] > 10 and link.counts["spiked"] > 3
    # every command was applied exactly once, in order: the same physics as without faults
    np.testing.assert_allclose(got, expected, atol=1e-9)
    assert server.stats["duplicate"] > 0
    assert_within_limits(table_plant.applied, 0.005)


def test_force_stop_reaches_the_client() -> None:
    plant = MujocoPlant("table-contact", axes="z")
    limits = SafetyLimits(max_force=40.0)
    with RobotServer(plant, limits=limits, mode="lockstep") as server, \
            UdpPlant(server.address[1], n_agents=1, n_dims=1, mode="lockstep") as client:
        client.reset([[0.7]])
        with pytest.raises(SafetyError, match="the robot server stopped the arms"):
            for command in (0.7 - 0.1 * 0.005 * np.arange(1, 400)):
                client.step([[command]])
        assert server.filter.counts["force_stops"] == 1
        assert command > 0.6  # stopped soon after the contact at 0.665 m


def test_spikes_longer_than_the_stale_limit_are_survived_by_retransmission(
    table_plant: RecordingPlant,
) -> None:
    limits = SafetyLimits(max_packet_age_s=0.05)
    faults = LinkFaults(spike_probability=0.2, spike_s=0.08)
    reference = SafePlant(MujocoPlant("table-contact", axes="z"), limits)
    reference.reset([[0.9]])
    commands = descent(40)
    expected = [reference.step(c).position for c in commands]
    with RobotServer(table_plant, limits=limits, mode="lockstep") as server, \
            FaultyLink(server.address[1], faults, np.random.default_rng(2)) as link, \
            UdpPlant(link.port, n_agents=1, n_dims=1, mode="lockstep",
                     retransmit_s=0.01) as client:
        client.reset([[0.9]])
        got = [client.step(c).position for c in commands]
    assert link.counts["spiked"] > 5
    np.testing.assert_allclose(got, expected, atol=1e-9)


class _DivergingPlant(RecordingPlant):
    def step(self, command: np.ndarray) -> Measurement:
        measurement = super().step(command)
        return Measurement(measurement.t, measurement.position * np.nan, measurement.force)


def test_a_diverging_plant_is_reported_not_fatal() -> None:
    plant = _DivergingPlant(MujocoPlant("table-contact", axes="z"))
    with RobotServer(plant, mode="lockstep") as server, \
            UdpPlant(server.address[1], n_agents=1, n_dims=1, mode="lockstep") as client:
        client.reset([[0.9]])
        with pytest.raises(InvalidInputError) as info:
            client.step([[0.9]])
        assert str(info.value) == ("robot server: server error: FloatingPointError: the "
                                   "plant's measurement is not finite (physics diverged)")
        assert server.running and server.stats["internal_errors"] == 1

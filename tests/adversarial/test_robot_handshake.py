"""Keyed sessions are bound to fresh randomness of both sides: a capture is worth nothing later.

An attacker on 127.0.0.1 records a whole authenticated session through a relay, then replays it
to the server after the session expired (and another one moved the arm), or plays the server's
captured STATEs back to a client after the real server stopped. Neither is believed: the
server's handshake answers a replayed HELLO with a fresh challenge the replay cannot answer, and
every later datagram is tagged under keys of the session's two nonces. No socket of the server
can be shared by another process (no SO_REUSEPORT).
"""

from __future__ import annotations

import socket
import threading
import time

import numpy as np
import pytest

from comotion import InvalidInputError
from comotion.robot import FaultyLink, LinkFaults, RobotConnectionError, RobotServer, UdpPlant
from comotion.sim.mujoco import MujocoPlant

pytestmark = pytest.mark.network

KEY = b"0123456789abcdef-shared-secret"
MOVED = [[0.5, -0.2, 0.9]]


class CapturingLink(FaultyLink):
    """A relay without faults that records every datagram with its time and direction."""

    def __post_init__(self) -> None:
        super().__post_init__()
        self.captured: list[tuple[float, str, bytes]] = []

    def _schedule(self, data: bytes, direction: str) -> None:
        self.captured.append((time.monotonic(), direction, data))
        super()._schedule(data, direction)


def capture(server: RobotServer, n: int) -> list[tuple[float, str, bytes]]:
    """One authenticated lockstep session (reset and ``n`` commands) through a relay."""
    with CapturingLink(server.address[1], LinkFaults(), np.random.default_rng(0)) as link, \
            UdpPlant(link.port, n_agents=1, n_dims=3, mode="lockstep", key=KEY) as client:
        client.reset([[0.6, 0.0, 1.0]])
        for k in range(n):
            client.step([[0.6, 0.001 * k, 1.0]])
    return link.captured


def test_a_captured_session_replayed_after_expiry_does_not_move_the_arm() -> None:
    plant = MujocoPlant("table-contact")
    with RobotServer(plant, mode="lockstep", key=KEY, session_timeout_s=0.3) as server:
        captured = capture(server, 100)
        time.sleep(0.4)  # the captured session expires
        with UdpPlant(server.address[1], n_agents=1, n_dims=3, mode="lockstep",
                      key=KEY) as second:
            second.reset(MOVED)
            for _ in range(5):
                moved = second.step(MOVED)
        time.sleep(0.4)  # and so does the second
        before = dict(server.stats)
        start = captured[0][0]
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as attacker:
            attacker.bind(("127.0.0.1", 0))
            replayed = time.monotonic()
            for stamp, direction, data in captured:
                if direction != "to_server":
                    continue
                time.sleep(max(0.0, stamp - start - (time.monotonic() - replayed)))
                attacker.sendto(data, server.address)  # at the captured pace
            time.sleep(0.1)
        stats = dict(server.stats)
    assert stats["resets"] == before["resets"] == 2
    assert stats["accepted"] == before["accepted"]  # no replayed command was applied
    # the replayed HELLO got a fresh challenge; the OPEN's cookie names another address (or has
    # expired); every command names an ended session (dropped unanswered: the sender is not its
    # owner) or is beyond the stranger's budget
    diff = {name: stats.get(name, 0) - before.get(name, 0) for name in stats}
    assert diff["challenges"] >= 1
    assert diff.get("cookie_forged", 0) + diff.get("cookie_expired", 0) >= 1
    assert diff["not_owner"] + diff.get("unknown_session", 0) + diff["over_budget"] >= 100
    np.testing.assert_allclose(server.last_measurement.position, moved.position, atol=1e-9)
    np.testing.assert_allclose(moved.position, MOVED, atol=2e-3)


def test_a_client_does_not_believe_replayed_states_of_another_session() -> None:
    plant = MujocoPlant("table-contact")
    server = RobotServer(plant, mode="lockstep", key=KEY).start()
    try:
        captured = capture(server, 20)
        port = server.address[1]
    finally:
        server.stop()  # the real server is gone
    states = [data for _, direction, data in captured if direction == "to_client"]
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as fake, \
            UdpPlant(port, n_agents=1, n_dims=3, mode="lockstep", key=KEY,
                     reset_timeout_s=0.5) as client:
        fake.bind(("127.0.0.1", port))  # a fake server takes the port
        fake.settimeout(0.05)
        fake_answers = iter(states * 20)

        def answer_everything() -> None:
            while True:
                try:
                    _, origin = fake.recvfrom(8192)
                except TimeoutError:
                    return
                for _ in range(3):  # every captured answer, in turn
                    fake.sendto(next(fake_answers), origin)

        thread = threading.Thread(target=answer_everything, daemon=True)
        thread.start()
        with pytest.raises(RobotConnectionError) as info:
            client.reset([[0.6, 0.0, 1.0]])
        thread.join(5.0)
    assert str(info.value) == (f"no challenge from the robot server at 127.0.0.1:{port} for "
                               "0.5 s; the skill was stopped")
    assert client.stats["states"] == 0


@pytest.mark.parametrize("key", [None, KEY], ids=["plain", "keyed"])
def test_no_other_socket_can_bind_the_servers_ports(key: bytes | None) -> None:
    if not hasattr(socket, "SO_REUSEPORT"):
        pytest.skip("the platform has no SO_REUSEPORT")
    plant = MujocoPlant("table-contact", axes="z")
    with RobotServer(plant, mode="lockstep", key=key) as server, \
            UdpPlant(server.address[1], n_agents=1, n_dims=1, mode="lockstep",
                     key=key) as client:
        client.reset([[0.9]])
        client.step([[0.9]])
        session = getattr(server, "session_address", None) or server.address
        for port in {server.address[1], session[1]}:
            with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as thief:
                thief.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEPORT, 1)
                with pytest.raises(OSError, match="Address already in use"):
                    thief.bind(("127.0.0.1", port))
        assert client.step([[0.9]]).position[0, 0] == pytest.approx(0.9, abs=2e-3)


def test_a_client_with_another_key_is_told_the_keys_differ() -> None:
    plant = MujocoPlant("table-contact", axes="z")
    with RobotServer(plant, mode="lockstep", key=KEY) as server, \
            UdpPlant(server.address[1], n_agents=1, n_dims=1, mode="lockstep",
                     key=b"another-key-of-enough-bytes", reset_timeout_s=0.5) as client:
        port = server.address[1]
        with pytest.raises(RobotConnectionError) as info:
            client.reset([[0.9]])
        assert server.stats["resets"] == 0 and server.stats["bad_tag"] >= 1
    assert str(info.value) == (
        f"no valid answer to the handshake from the robot server at 127.0.0.1:{port} for 0.5 s: "
        "the server says this client's datagrams fail authentication (an unauthenticated "
        "notice): the two sides' keys differ")


@pytest.mark.parametrize("key", [None, KEY], ids=["plain", "keyed"])
def test_a_client_with_another_control_period_is_refused(key: bytes | None) -> None:
    plant = MujocoPlant("table-contact", axes="z")
    with RobotServer(plant, mode="lockstep", key=key) as server, \
            UdpPlant(server.address[1], n_agents=1, n_dims=1, dt=0.001, mode="lockstep",
                     key=key) as client:
        with pytest.raises(InvalidInputError) as info:
            client.reset([[0.9]])
        assert server.stats["resets"] == 0
    assert str(info.value) == ("robot server: control period mismatch: the server runs at dt "
                               "= 5 ms, the client at dt = 1 ms; use the same dt on both sides")


def test_keyed_sessions_survive_loss_and_duplicates() -> None:
    plant = MujocoPlant("table-contact", axes="z")
    faults = LinkFaults(loss=0.2, duplicate=0.2)
    with RobotServer(plant, mode="lockstep", key=KEY) as server:
        with FaultyLink(server.address[1], faults, np.random.default_rng(3)) as link, \
                UdpPlant(link.port, n_agents=1, n_dims=1, mode="lockstep", key=KEY) as owner:
            for z in (0.9, 0.85):  # every reset is a handshake of its own
                owner.reset([[z]])
                for _ in range(50):
                    last = owner.step([[z]])
        assert server.stats["resets"] == 2 and server.stats["accepted"] == 100
        assert link.counts["dropped"] > 0 and link.counts["duplicated"] > 0
    assert last.position[0, 0] == pytest.approx(0.85, abs=2e-3)


def test_a_keyed_session_keeps_its_owner_until_it_expires() -> None:
    plant = MujocoPlant("table-contact", axes="z")
    with RobotServer(plant, mode="lockstep", key=KEY, session_timeout_s=0.3) as server, \
            UdpPlant(server.address[1], n_agents=1, n_dims=1, mode="lockstep",
                     key=KEY) as owner, \
            UdpPlant(server.address[1], n_agents=1, n_dims=1, mode="lockstep",
                     key=KEY) as other:
        owner.reset([[0.9]])
        owner.step([[0.9]])
        with pytest.raises(RobotConnectionError) as refused:
            other.reset([[0.8]])
        time.sleep(0.4)  # the owner falls silent: its session expires
        other.reset([[0.8]])
        with pytest.raises(RobotConnectionError) as ended:
            owner.step([[0.9]])
        assert other.step([[0.8]]).position[0, 0] == pytest.approx(0.8, abs=2e-3)
        assert server.stats["resets"] == 2
    assert str(refused.value) == "robot server: refused: another client owns the session"
    assert str(ended.value) == ("robot server: session ended: the session expired after 0.3 s "
                                "without a packet")

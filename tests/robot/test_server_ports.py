"""Servers bound to port 0 never share a port.

With SO_REUSEPORT, Linux's bind to port 0 may hand out a port that another SO_REUSEPORT socket
of the same user already holds; two servers (two test workers) then split each other's
datagrams by the kernel's hash, and a client waits for a state the other server swallowed
("no state from the robot server ... for 0.5 s"). The server's sockets must not set it.
"""

from __future__ import annotations

import socket

import pytest

from comotion import InvalidInputError
from comotion.robot import RobotServer, UdpPlant
from comotion.sim.ideal import IdealPlant

pytestmark = pytest.mark.network


def _joinable(address: tuple[str, int]) -> bool:
    """Whether a SO_REUSEPORT socket of this user can bind ``address`` beside the server."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as other:
        other.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEPORT, 1)
        try:
            other.bind(address)
        except OSError:
            return False
        return True


@pytest.mark.skipif(not hasattr(socket, "SO_REUSEPORT"), reason="no SO_REUSEPORT here")
def test_neither_the_server_port_nor_a_session_port_can_be_joined() -> None:
    with RobotServer(IdealPlant(1, 1), mode="lockstep", workspace=None) as server, \
            UdpPlant(server.address[1], n_agents=1, n_dims=1, mode="lockstep") as client:
        client.reset([[0.9]])
        assert client.step([[0.9]]).position[0, 0] == pytest.approx(0.9)
        assert server.session_address is not None
        assert not _joinable(server.address)
        assert not _joinable(server.session_address)


def test_servers_bound_to_port_0_get_distinct_ports() -> None:
    servers = [RobotServer(IdealPlant(1, 1), mode="lockstep", workspace=None)
               for _ in range(40)]
    try:
        ports = [server.address[1] for server in servers]
    finally:
        for server in servers:
            server.stop()
    assert len(set(ports)) == len(ports)


@pytest.mark.parametrize("trouble", ["port in use", "unknown version"])
def test_a_server_that_cannot_start_leaves_an_existing_recording_alone(tmp_path, trouble):
    recording = tmp_path / "session.mcap"
    recording.write_bytes(b"an earlier session")
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as holder:
        holder.bind(("127.0.0.1", 0))
        port = holder.getsockname()[1] if trouble == "port in use" else 0
        versions = (9,) if trouble == "unknown version" else (1, 2)
        with pytest.raises((OSError, InvalidInputError)):
            RobotServer(IdealPlant(1, 1), mode="lockstep", workspace=None, port=port,
                        versions=versions, record=recording)
    assert recording.read_bytes() == b"an earlier session"

"""One name for the pacing choice (``mode``), said in the handshake; a mismatch is
refused with one line; ``comotion sim serve`` stops cleanly on SIGTERM as on Ctrl-C."""

from __future__ import annotations

import json
import re
import signal
import subprocess
import sys

import pytest
from _robot_helpers import RecordingPlant

from comotion import InvalidInputError
from comotion.cli import main
from comotion.robot import RobotServer, UdpPlant
from comotion.sim.mujoco import MujocoPlant

pytestmark = pytest.mark.network


@pytest.mark.parametrize(("server_mode", "client_mode"),
                         [("lockstep", "realtime"), ("realtime", "lockstep")])
def test_a_mode_mismatch_is_refused_with_one_line(server_mode: str, client_mode: str) -> None:
    plant = RecordingPlant(MujocoPlant("table-contact", axes="z"))
    with RobotServer(plant, mode=server_mode) as server, \
            UdpPlant(server.address[1], n_agents=1, n_dims=1, mode=client_mode) as client:
        with pytest.raises(InvalidInputError) as info:
            client.reset([[0.9]])
        assert server.stats["mode_mismatch"] == 1 and server.stats["resets"] == 0
    assert str(info.value) == (
        f"robot server: mode mismatch: the server runs in {server_mode} mode, the client in "
        f"{client_mode} mode; use the same mode on both sides")
    assert len(plant.applied) == 0  # nothing was reset or moved


def test_the_defaults_agree() -> None:
    plant = MujocoPlant("table-contact", axes="z")
    with RobotServer(plant) as server, UdpPlant(server.address[1], n_agents=1, n_dims=1) as c:
        c.reset([[0.9]])
        c.step([[0.9]])
        assert server.mode == c.mode == "realtime"


def test_unknown_modes_are_refused() -> None:
    with pytest.raises(InvalidInputError) as info:
        UdpPlant(5005, n_agents=1, n_dims=1, mode="fast")
    assert str(info.value) == "mode must be one of realtime, lockstep, got 'fast'"


def test_serve_names_an_unknown_mode_in_one_line(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["sim", "serve", "--scene", "table-contact", "--mode", "lock"]) == 2
    assert capsys.readouterr().err == (
        "comotion: error: --mode must be one of realtime, lockstep, got 'lock'\n")


def test_serve_stops_cleanly_on_sigterm_with_its_statistics() -> None:
    process = subprocess.Popen(
        [sys.executable, "-m", "comotion.cli", "sim", "serve", "--scene", "table-contact",
         "--axes", "z", "--port", "0", "--mode", "lockstep", "--json", "--duration", "60"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert process.stderr is not None
        for line in process.stderr:
            if re.search(r"udp://127\.0\.0\.1:(\d+)", line):
                assert "lockstep mode" in line
                break
        process.send_signal(signal.SIGTERM)
        out, err = process.communicate(timeout=20)
    finally:
        if process.poll() is None:
            process.kill()
            process.wait(10)
    assert process.returncode == 0
    assert "comotion: terminated, stopping the server\n" in err and "Traceback" not in err
    payload = json.loads(out)
    assert payload["mode"] == "lockstep" and payload["port"] > 0
    assert isinstance(payload["stats"], dict)

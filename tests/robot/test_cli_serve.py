"""``comotion sim serve`` and ``comotion sim scenes`` from the command line."""

from __future__ import annotations

import json
import socket

import pytest

from comotion.cli import main


def test_scenes_are_listed(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["sim", "scenes", "--json"]) == 0
    names = [s["name"] for s in json.loads(capsys.readouterr().out)["scenes"]]
    assert names == ["bar", "kitchen", "kitchen-hand", "lid", "obstacles", "stick",
                     "table-contact"]


def test_unknown_scene_exits_2_with_one_line(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["sim", "serve", "--scene", "garage", "--port", "0"]) == 2
    err = capsys.readouterr().err
    assert err == ("comotion: error: unknown scene 'garage'; known scenes: bar, kitchen, "
                   "kitchen-hand, lid, obstacles, stick, table-contact\n")


@pytest.mark.network
def test_port_in_use_exits_2(capsys: pytest.CaptureFixture[str]) -> None:
    blocker = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    blocker.bind(("127.0.0.1", 0))
    port = blocker.getsockname()[1]
    try:
        status = main(["sim", "serve", "--scene", "table-contact", "--axes", "z",
                       "--port", str(port)])
    finally:
        blocker.close()
    assert status == 2
    assert capsys.readouterr().err == f"comotion: error: port {port} on 127.0.0.1 is in use\n"


@pytest.mark.network
def test_serve_runs_for_a_bounded_time(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["sim", "serve", "--scene", "table-contact", "--axes", "z", "--port", "0",
                 "--duration", "0.2", "--json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    assert payload["scene"] == "table-contact" and payload["port"] > 0

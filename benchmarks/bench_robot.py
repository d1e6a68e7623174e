"""Robot loop under load: the session owner's round trip while another process floods the port.

Rows: p99 (and median, in the notes) of the owner's command-to-state round trip to a
``comotion sim serve --mode lockstep`` process (table-contact scene, one arm, z axis), while a
second process sends random 80-byte datagrams to the same port on 127.0.0.1 at 0, 10k and 60k
datagrams/s and as fast as it can. Each row's peer is the same round trip with no junk. The notes
give the junk rate actually sent and the server's counters (junk dropped over the sender's
budget, parsed as malformed). The target: the owner's p99 stays under one 200 Hz period.

Protocol rows: the command-to-state round trip (median and p99) to ``comotion sim serve --scene
stick --mode lockstep`` in its own process (2 arms, all axes), protocol version 2 (full tool
poses out, poses, wrenches and joint states back; the tools pitch by up to 10 degrees) beside
version 1 (positions) to the same server, the two versions' sessions interleaved in blocks so
that a change of the machine's load hits both alike. Target for version 2: p99 under 2 ms.

Handshake rows: a keyed reset's round trip (the handshake's two round trips, HELLO/CHALLENGE
and OPEN/STATE, to an in-process server of an ideal plant) beside a plain reset's one, and the
MAC work per datagram of a session (seal, tag check, unseal) beside the previous scheme's (one
HMAC-SHA256 under the long-term key), both measured here.

Server rows: the same commands handed to an in-process server (``RobotServer.handle_datagram``,
from the datagram to the state sent), version 2 beside version 1: its whole work per command,
and the part beyond the plant's step (decoding, checks, safety filter, encoding, sending). One
thread and no second process, so these are far less at the mercy of the scheduler than the
round trips.
"""

from __future__ import annotations

import hashlib
import hmac
import json
import os
import re
import socket
import statistics
import subprocess
import sys
import time
from typing import Any

import numpy as np

from _timing import row
from bench_physics import _stick_commands, _stick_orientations
from comotion.robot import (
    MODE_CODES,
    PacketType,
    RobotServer,
    SessionKeys,
    Stage,
    UdpPlant,
    check_tag,
    encode,
    seal,
    unseal,
)
from comotion.sim import Measurement
from comotion.sim.ideal import IdealPlant
from comotion.sim.mujoco import MujocoPlant

RATES = (0, 10_000, 60_000, None)  # None: as fast as the flooding process can
FLOOD = ("import time; from comotion.robot import junk_flood; t = time.monotonic(); "
         "n = junk_flood({port}, {rate}, {seconds}); print(n / (time.monotonic() - t))")


def _serve(scene: str = "table-contact", axes: str = "z") -> tuple[subprocess.Popen[str], int]:
    process = subprocess.Popen(
        [sys.executable, "-m", "comotion.cli", "sim", "serve", "--scene", scene,
         "--axes", axes, "--port", "0", "--mode", "lockstep", "--json", "--duration", "300"],
        stderr=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    assert process.stderr is not None
    for line in process.stderr:
        found = re.search(r"udp://127\.0\.0\.1:(\d+)", line)
        if found:
            return process, int(found.group(1))
    raise RuntimeError("the server did not report its port")


def _trips(client: UdpPlant, n: int) -> list[float]:
    samples = []
    for k in range(n):
        start = time.perf_counter()
        client.step([[0.9 - 0.05 * np.sin(k * 0.005 * np.pi)]])
        samples.append(time.perf_counter() - start)
        time.sleep(max(0.0, 0.005 - (time.perf_counter() - start)))  # a 200 Hz client
    return samples


def _under_flood(port: int, rate: int | None, n: int) -> tuple[list[float], float]:
    """Round trips with a flood at ``rate`` from a second process; (samples, junk rate sent)."""
    if rate == 0:
        with UdpPlant(port, n_agents=1, n_dims=1, mode="lockstep") as client:
            client.reset([[0.9]])
            return _trips(client, n), 0.0
    seconds = 1.5 + n * 0.006
    flood = subprocess.Popen(
        [sys.executable, "-c", FLOOD.format(port=port, rate=rate or 0, seconds=seconds)],
        stdout=subprocess.PIPE, text=True)
    try:
        time.sleep(1.2)  # the flooding interpreter starts
        with UdpPlant(port, n_agents=1, n_dims=1, mode="lockstep") as client:
            client.reset([[0.9]])
            samples = _trips(client, n)
    finally:
        out = flood.communicate(timeout=seconds + 30)[0]
    return samples, float(out)


def _version_trips(port: int, version: int, n: int) -> list[float]:
    """Round trips of ``n`` stick commands (version 2: with pitching tool orientations)."""
    scene = MujocoPlant("stick")
    commands = _stick_commands(n, scene.dt)
    orientations = _stick_orientations(scene, n)
    samples = []
    with UdpPlant(port, n_agents=2, n_dims=3, mode="lockstep", version=version) as client:
        home = np.array(scene.scene.home)
        client.reset(home, orientations[0] if version == 2 else None)
        for command, orientation in zip(commands, orientations, strict=True):
            start = time.perf_counter()
            if version == 2:
                client.step(command, orientation)
            else:
                client.step(command)
            samples.append(time.perf_counter() - start)
    return samples


def protocol_rows(n: int, blocks: int = 3) -> list[dict[str, Any]]:
    """Version 2 beside version 1 round trips to one served stick scene, ``n`` each, in
    ``blocks`` interleaved sessions per version."""
    server, port = _serve("stick", "xyz")
    trips: dict[int, list[float]] = {1: [], 2: []}
    try:
        for _ in range(blocks):
            for version in (1, 2):
                trips[version] += _version_trips(port, version, n // blocks)
                time.sleep(1.2)  # the session expires (1 s without packets) for the next client
    finally:
        server.terminate()
        server.communicate(timeout=30)
    v1, v2 = trips[1], trips[2]
    return [
        row("protocol v2 round trip, full poses, stick served (median)", statistics.median(v2),
            peer="protocol v1, positions, same server", peer_seconds=statistics.median(v1),
            target="p99 < 2 ms"),
        row("protocol v2 round trip, full poses, stick served (p99)",
            float(np.percentile(v2, 99)), peer="protocol v1, positions, same server",
            peer_seconds=float(np.percentile(v1, 99)), target="< 2 ms",
            notes=f"max v2 {max(v2) * 1e3:.1f} ms, v1 {max(v1) * 1e3:.1f} ms; {len(v2)} trips "
                  f"each; load average {_load():.2f}"),
    ]


class _TimedPlant:
    """Forwards to a plant and times its steps (the server's own work is the rest)."""

    def __init__(self, plant: MujocoPlant) -> None:
        self.plant = plant
        self.step_seconds: list[float] = []

    def __getattr__(self, name: str) -> Any:
        return getattr(self.plant, name)

    def step(self, *args: Any, **kwargs: Any) -> Measurement:
        start = time.perf_counter()
        measurement = self.plant.step(*args, **kwargs)
        self.step_seconds.append(time.perf_counter() - start)
        return measurement


def server_rows(n: int, blocks: int = 4) -> list[dict[str, Any]]:
    """Server work per command in process, version 2 beside version 1 (``n`` commands each, in
    ``blocks`` interleaved sessions per version)."""
    plant = _TimedPlant(MujocoPlant("stick"))
    server = RobotServer(plant, mode="lockstep")
    work: dict[int, list[float]] = {1: [], 2: []}
    beyond: dict[int, list[float]] = {1: [], 2: []}
    seq = 0
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as client:
        client.bind(("127.0.0.1", 0))
        client.setblocking(False)
        for _ in range(blocks):
            for version in (1, 2):
                seq = _handled(server, plant, client, version, n // blocks, seq,
                               work[version], beyond[version])
    server.stop()
    return [
        row("server work per command, protocol v2, in process (median)",
            statistics.median(work[2]), peer="protocol v1", peer_seconds=statistics.median(work[1]),
            notes=f"p99 v2 {np.percentile(work[2], 99) * 1e3:.2f} ms, v1 "
                  f"{np.percentile(work[1], 99) * 1e3:.2f} ms; datagram in to state sent, stick "
                  f"scene (2 arms, 10 physics steps); load average {_load():.2f}"),
        row("server work per command beyond the plant step, protocol v2 (median)",
            statistics.median(beyond[2]), peer="protocol v1",
            peer_seconds=statistics.median(beyond[1]),
            notes="decode, checks, safety filter, state encoding and sending"),
    ]


def _handled(server: RobotServer, plant: _TimedPlant, client: socket.socket, version: int,
             n: int, seq: int, work: list[float], beyond: list[float]) -> int:
    """One session of ``n`` stick commands handed to ``server``; returns the last seq."""
    commands = _stick_commands(n, plant.dt)
    orientations = _stick_orientations(plant.plant, n)
    home = np.array(plant.scene.home)
    address = client.getsockname()

    def handle(kind: PacketType, values: np.ndarray, flags: int = 0) -> float:
        data = encode(kind, seq, time.monotonic(), 2, 3, values, flags=flags, version=version)
        start = time.perf_counter()
        server.handle_datagram(data, address, time.monotonic())
        seconds = time.perf_counter() - start
        while True:
            try:
                client.recv(8192)
            except BlockingIOError:
                return seconds

    seq += 1  # the reset settles the arms (no plant step): not timed
    handle(PacketType.RESET, home if version == 1 else np.hstack((home, orientations[0])),
           MODE_CODES["lockstep"])
    for command, orientation in zip(commands, orientations, strict=True):
        seq += 1
        steps = len(plant.step_seconds)
        work.append(handle(PacketType.COMMAND,
                           command if version == 1 else np.hstack((command, orientation))))
        if len(plant.step_seconds) != steps + 1:
            raise RuntimeError(f"command {seq} was not applied: {dict(server.stats)}")
        beyond.append(work[-1] - plant.step_seconds[-1])
    return seq


def _load() -> float:
    return os.getloadavg()[0]


def run(quick: bool) -> list[dict[str, Any]]:
    rows = protocol_rows(300 if quick else 2000)
    rows += server_rows(400 if quick else 2000)
    rows += handshake_rows(90 if quick else 600)
    rows += _flood_rows(quick)
    return rows


def _flood_rows(quick: bool) -> list[dict[str, Any]]:
    n = 400 if quick else 2000
    server, port = _serve()
    results = {}
    try:
        for rate in RATES:
            results[rate] = _under_flood(port, rate, n)
    finally:
        server.terminate()
        out = server.communicate(timeout=30)[0]
    stats = json.loads(out)["stats"]
    baseline = float(np.percentile(results[0][0], 99))
    rows = []
    for rate, (samples, sent) in results.items():
        label = "unlimited" if rate is None else ("none" if rate == 0 else f"{rate / 1000:g}k/s")
        rows.append(row(
            f"owner round trip p99, junk {label} from another process",
            float(np.percentile(samples, 99)), peer="no junk", peer_seconds=baseline,
            target="< 5 ms (one 200 Hz period)",
            notes=f"median {statistics.median(samples) * 1e3:.2f} ms, max "
                  f"{max(samples) * 1e3:.1f} ms, junk sent {sent:,.0f}/s"))
    under = [r for r, (s, _) in results.items() if np.percentile(s, 99) < 0.005]
    best = "none" if not under else (
        "unlimited" if None in under else f"{max(r for r in under if r is not None):,}/s")
    rows[-1]["notes"] += (f"; highest junk rate with p99 < 5 ms: {best}; server: "
                          f"over_budget={stats.get('over_budget', 0)}, "
                          f"malformed={stats.get('malformed', 0)}, "
                          f"holds={stats.get('holds', 0)}")
    return rows


def _reset_trips(key: bytes | None, n: int) -> list[float]:
    """``n`` resets (each a new session) of an ideal plant (its reset costs nothing), s."""
    plant = IdealPlant(1, 3)
    samples = []
    with RobotServer(plant, mode="lockstep", key=key) as server, \
            UdpPlant(server.address[1], n_agents=1, n_dims=3, mode="lockstep",
                     key=key) as client:
        for _ in range(n):
            start = time.perf_counter()
            client.reset([[0.5, 0.0, 0.9]])
            samples.append(time.perf_counter() - start)
    return samples


def _per_datagram(function: Any, n: int) -> float:
    """Median over 5 batches of ``n`` calls of ``function``, s per call."""
    batches = []
    for _ in range(5):
        start = time.perf_counter()
        for _ in range(n):
            function()
        batches.append((time.perf_counter() - start) / n)
    return statistics.median(batches)


def handshake_rows(n: int) -> list[dict[str, Any]]:
    """The keyed session's cost: a reset's round trip with the handshake (HELLO, CHALLENGE,
    OPEN, STATE) beside a plain reset, and the MAC work per datagram beside the old scheme's
    (one HMAC-SHA256 under the long-term key, measured here as that function)."""
    key = bytes(range(32))
    keyed, plain = [], []
    for _ in range(3):  # interleaved, so that a change of load hits both
        keyed += _reset_trips(key, n // 3)
        plain += _reset_trips(None, n // 3)
    keys = SessionKeys.derive(key, b"c" * 32, b"s" * 32)
    packet = encode(PacketType.COMMAND, 7, 1.0, 2, 3, np.zeros(6))

    def session() -> None:  # the client seals, the server unseals and checks the tag
        data = seal(packet, Stage.SESSION, keys.client, keys.session_id, 0)
        check_tag(data, keys.client)
        unseal(data)

    def old() -> None:  # the previous scheme: one tag under the long-term key, checked
        data = packet + hmac.new(key, packet, hashlib.sha256).digest()
        hmac.compare_digest(data[-32:], hmac.new(key, data[:-32], hashlib.sha256).digest())

    calls = 2000 if n < 300 else 20000
    return [
        row("keyed reset round trip, handshake (HELLO, CHALLENGE, OPEN, state) (median)",
            statistics.median(keyed), peer="plain reset, no key (one round trip)",
            peer_seconds=statistics.median(plain),
            notes=f"p99 keyed {np.percentile(keyed, 99) * 1e3:.2f} ms, plain "
                  f"{np.percentile(plain, 99) * 1e3:.2f} ms; ideal plant in process, a thread "
                  f"each side; {len(keyed)} resets each; load average {_load():.2f}"),
        row("session MAC per datagram: seal, check tag, unseal (2x3 command)",
            _per_datagram(session, calls), peer="old scheme: HMAC under the long-term key",
            peer_seconds=_per_datagram(old, calls),
            notes="HMAC-SHA256 over the packet and trailer, both sides' work for one datagram"),
    ]

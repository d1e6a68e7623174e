"""Junk from another process on the host does not starve the session's owner.

A second process floods the server's port on 127.0.0.1 (at 60k datagrams/s, and as fast as it
can) while a 200 Hz real-time client streams: the owner keeps its session, the watchdog never
holds, and the junk is dropped (over the sender's budget, unparsed) and counted.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time

import numpy as np
import pytest

from comotion.robot import RobotServer, SafetyLimits, UdpPlant
from comotion.sim.mujoco import MujocoPlant

pytestmark = pytest.mark.network

# This tests what the server does with junk (where it queues, what it parses), not how a shared
# 2-core test machine schedules: the flooding process runs at the lowest CPU priority, the
# watchdog is 0.2 s rather than 0.05 s (the client thread alone can stall for 50 ms there) and
# the client waits up to 2 s for a state. Round trips under an un-niced flood are measured in
# benchmarks/bench_robot.py.
LIMITS = SafetyLimits(watchdog_s=0.2)
# at most 30 s; terminated as soon as the stream is done
FLOOD = "from comotion.robot import junk_flood; junk_flood({port}, {rate}, 30.0)"


@pytest.mark.parametrize("rate", [60_000, 0], ids=["60k", "unlimited"])
def test_a_flood_from_another_process_does_not_starve_the_owner(rate: int) -> None:
    plant = MujocoPlant("table-contact", axes="z")
    with RobotServer(plant, limits=LIMITS, mode="realtime") as server, \
            UdpPlant(server.address[1], n_agents=1, n_dims=1, mode="realtime",
                     state_timeout_s=2.0) as client:
        flood = subprocess.Popen(
            [sys.executable, "-c", FLOOD.format(port=server.address[1], rate=rate)],
            stdout=subprocess.DEVNULL, preexec_fn=lambda: os.nice(19))
        started = time.monotonic()
        try:
            while server.stats["received"] < 1_000:  # the flood is running
                time.sleep(0.05)
            client.reset([[0.9]])
            for k in range(300):  # 1.5 s at 200 Hz
                client.step([[0.9 - 0.05 * np.sin(k * 0.005 * np.pi)]])
            stats = dict(server.stats)  # before the client falls silent
            elapsed = time.monotonic() - started
            flooding = flood.poll() is None
        finally:
            flood.terminate()
            flood.wait(10)
    assert flooding  # the flood lasted the whole stream
    assert stats.get("holds", 0) == 0 and stats["resets"] == 1 and stats["accepted"] >= 300
    owner = sum(stats.get(name, 0) for name in (  # the owner's datagrams, however judged
        "accepted", "resets", "duplicate", "stale", "out_of_order", "implausible_timestamp",
        "seq_jump"))
    junk = stats["received"] - owner
    assert junk > 1_000
    assert stats["over_budget"] + stats["malformed"] == junk  # every junk datagram dropped
    # parsed only within the budget: a burst of peer_budget, then peer_budget per second
    assert stats["malformed"] <= server.peer_budget * (1.0 + elapsed)

"""Every stop the server makes on its own brakes within the acceleration limit.

A client streams a target moving at 0.5 m/s to a real-time server on 127.0.0.1; then the stream
stops (watchdog), a command is refused (outside the workspace), or the server shuts down. The
applied targets' acceleration stays within the limit + 5 %, and the arm comes to rest.
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np
import pytest
from _robot_helpers import RecordingPlant, accelerations

from comotion import InvalidInputError
from comotion.robot import RobotConnectionError, RobotServer, SafetyLimits, UdpPlant
from comotion.sim.mujoco import MujocoPlant

pytestmark = pytest.mark.network

LIMITS = SafetyLimits(max_velocity=0.5, max_acceleration=20.0, watchdog_s=0.05)
DT = 0.005


def stream(client: UdpPlant, periods: int) -> float:
    """Command y from -0.2 m at 0.5 m/s (after a 10-period ramp); returns the last command."""
    y = -0.2
    for k in range(periods):
        y += 0.5 * DT * min(1.0, (k + 1) / 10)
        client.step([[y]])
    return y


def assert_braked(plant: RecordingPlant) -> None:
    a = accelerations(plant.applied, DT)
    assert np.max(a) <= LIMITS.max_acceleration * 1.05, np.max(a)
    speed = np.abs(np.diff(np.array(plant.applied)[-2:, 0, 0])) / DT
    assert np.all(speed < 1e-9)  # at rest at the end


@pytest.fixture
def plant() -> RecordingPlant:
    return RecordingPlant(MujocoPlant("table-contact", axes="y"))


def test_the_watchdog_hold_brakes_within_the_limit(plant: RecordingPlant) -> None:
    with RobotServer(plant, limits=LIMITS, mode="realtime") as server, \
            UdpPlant(server.address[1], n_agents=1, n_dims=1, mode="realtime") as client:
        client.reset([[-0.2]])
        stream(client, 60)  # the client vanishes at 0.5 m/s
        time.sleep(0.3)
        assert server.stats["holds"] >= 1  # a loaded machine may delay the stream once more
    moving = np.abs(np.diff(np.array(plant.applied)[:, 0, 0])) / DT
    assert np.max(moving) == pytest.approx(0.5, abs=0.01)  # it was at full speed
    assert_braked(plant)


def test_a_refused_command_brakes_to_a_hold(plant: RecordingPlant) -> None:
    # A watchdog far longer than the test: every hold counted is the refusal's, even when a
    # loaded machine delays the stream by more than the usual 50 ms.
    limits = replace(LIMITS, watchdog_s=5.0)
    with RobotServer(plant, limits=limits, mode="realtime") as server, \
            UdpPlant(server.address[1], n_agents=1, n_dims=1, mode="realtime") as client:
        client.reset([[-0.2]])
        stream(client, 60)
        with pytest.raises(InvalidInputError, match="outside the table-contact workspace"):
            client.step([[0.9]])
        time.sleep(0.02)
        holds = server.stats["holds"]
        time.sleep(0.2)
    assert holds == 1 and server.stats["unsafe_command"] == 1
    assert_braked(plant)


def test_shutdown_brakes_and_tells_the_owner(plant: RecordingPlant) -> None:
    server = RobotServer(plant, limits=LIMITS, mode="realtime").start()
    with UdpPlant(server.address[1], n_agents=1, n_dims=1, mode="realtime") as client:
        client.reset([[-0.2]])
        stream(client, 60)
        server.stop()
        with pytest.raises(RobotConnectionError,
                           match="session ended: the server is shutting down"):
            for _ in range(20):
                client.step([[0.0]])
    assert_braked(plant)


def test_a_force_stop_brakes_at_the_stated_emergency_deceleration() -> None:
    plant = RecordingPlant(MujocoPlant("table-contact", axes="z"))
    limits = SafetyLimits(max_force=30.0, emergency_deceleration=100.0)
    with RobotServer(plant, limits=limits, mode="lockstep") as server, \
            UdpPlant(server.address[1], n_agents=1, n_dims=1, mode="lockstep") as client:
        client.reset([[0.72]])
        z = 0.72
        with pytest.raises(Exception, match="stopped the arms"):
            for _ in range(400):
                z -= 0.3 * DT
                client.step([[z]])
        assert server.filter.counts["force_stops"] == 1
    a = accelerations(plant.applied, DT)
    assert np.max(a) <= limits.emergency_deceleration * 1.05

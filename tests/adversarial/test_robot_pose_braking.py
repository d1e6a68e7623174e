"""Protocol version 2: every stop the server makes on its own brakes the tool's turning within
``max_angular_acceleration`` (watchdog, refused command, shutdown), on 127.0.0.1."""

from __future__ import annotations

import itertools
import time

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from comotion import InvalidInputError
from comotion.robot import (
    RobotConnectionError,
    RobotServer,
    SafetyLimits,
    UdpPlant,
    quaternion_conjugate,
    quaternion_log,
    quaternion_multiply,
)
from comotion.sim import Measurement
from comotion.sim.mujoco import MujocoPlant

pytestmark = pytest.mark.network

LIMITS = SafetyLimits(max_angular_velocity=1.0, max_angular_acceleration=20.0, watchdog_s=0.05)
DT = 0.005


class PoseRecordingPlant:
    """Forwards pose targets to a MuJoCo plant and records every orientation applied."""

    def __init__(self, plant: MujocoPlant) -> None:
        self.plant = plant
        self.dt, self.n_agents, self.n_dims = plant.dt, plant.n_agents, plant.n_dims
        self.n_joints = plant.n_joints
        self.workspace = plant.workspace
        self.applied: list[np.ndarray] = []

    def check_command(self, command: np.ndarray, **pose: np.ndarray | None) -> np.ndarray:
        return self.plant.check_command(command, **pose)

    def reset(self, position: np.ndarray, orientations: np.ndarray | None = None) -> Measurement:
        measurement = self.plant.reset(position, orientations)
        self.applied = [np.array(measurement.extra["target_orientation"])]
        return measurement

    def step(self, command: np.ndarray, orientations: np.ndarray | None = None,
             joints: np.ndarray | None = None) -> Measurement:
        measurement = self.plant.step(command, orientations, joints)
        self.applied.append(np.array(orientations))
        return measurement


def _yawed(plant: MujocoPlant, degrees: float) -> np.ndarray:
    turn = Rotation.from_euler("z", degrees, degrees=True)
    return (turn * Rotation.from_matrix(plant.scene.rotation())).as_quat(scalar_first=True)[None]


def _speeds(applied: list[np.ndarray]) -> np.ndarray:
    q = np.array(applied)[:, 0]
    return np.array([quaternion_log(quaternion_multiply(b[None], quaternion_conjugate(a[None])))
                     for a, b in itertools.pairwise(q)])[:, 0] / DT


def assert_braked(plant: PoseRecordingPlant) -> None:
    omega = _speeds(plant.applied)
    speed = np.linalg.norm(omega, axis=1)
    assert np.max(speed) == pytest.approx(1.0, rel=1e-3)  # it was turning at full speed
    alpha = np.linalg.norm(np.diff(omega, axis=0), axis=1) / DT
    assert np.max(alpha) <= LIMITS.max_angular_acceleration * 1.05, np.max(alpha)
    assert speed[-1] < 1e-9  # at rest at the end


def stream(client: UdpPlant, plant: MujocoPlant, periods: int) -> None:
    """Command a yaw turning at 2 rad/s (above the limit): the filter turns at 1 rad/s."""
    for k in range(periods):
        client.step([plant.scene.home[0]], _yawed(plant, -np.degrees(2.0 * DT * (k + 1))))


@pytest.fixture
def plant() -> PoseRecordingPlant:
    return PoseRecordingPlant(MujocoPlant("table-contact"))


def _client(server: RobotServer) -> UdpPlant:
    return UdpPlant(server.address[1], n_agents=1, n_dims=3, mode="realtime", version=2,
                    state_timeout_s=3.0)  # a loaded CI machine may stall the loop for a while


def test_the_watchdog_hold_brakes_the_turn(plant: PoseRecordingPlant) -> None:
    with RobotServer(plant, limits=LIMITS, mode="realtime") as server, _client(server) as client:
        client.reset([plant.plant.scene.home[0]], _yawed(plant.plant, 0.0))
        stream(client, plant.plant, 30)  # the client vanishes while turning
        time.sleep(0.3)
        # at least the hold for the vanished client; a stream delayed past the 50 ms watchdog
        # on a loaded machine holds once more, and every hold must brake
        assert server.stats["holds"] >= 1
    assert_braked(plant)


def test_a_refused_pose_brakes_the_turn(plant: PoseRecordingPlant) -> None:
    with RobotServer(plant, limits=LIMITS, mode="realtime") as server, _client(server) as client:
        client.reset([plant.plant.scene.home[0]], _yawed(plant.plant, 0.0))
        stream(client, plant.plant, 30)
        with pytest.raises(InvalidInputError, match=r"^robot server: command refused, the arms "
                                                    r"hold: command for arm '\w+' is outside"):
            client.step([np.add(plant.plant.scene.home[0], [5.0, 0.0, 0.0])])
        time.sleep(0.2)
    assert server.stats["unsafe_command"] == 1
    assert_braked(plant)


def test_shutdown_brakes_the_turn(plant: PoseRecordingPlant) -> None:
    server = RobotServer(plant, limits=LIMITS, mode="realtime").start()
    with _client(server) as client:
        client.reset([plant.plant.scene.home[0]], _yawed(plant.plant, 0.0))
        stream(client, plant.plant, 30)
        server.stop()
        with pytest.raises(RobotConnectionError, match="the server is shutting down"):
            for _ in range(20):
                client.step([plant.plant.scene.home[0]])
    assert_braked(plant)

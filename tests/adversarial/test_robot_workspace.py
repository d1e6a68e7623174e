"""The filtered target never leaves the workspace; it brakes in time for a wall.

A target moving at 0.4 m/s that stops exactly at the wall y = 0.3 m of the table-contact scene
used to be overshot by 3 mm (the plant refused it, the server counted internal errors).
"""

from __future__ import annotations

import numpy as np
import pytest
from _robot_helpers import RecordingPlant, accelerations
from hypothesis import given, settings
from hypothesis import strategies as st

from comotion.robot import RobotServer, SafetyFilter, SafetyLimits, UdpPlant
from comotion.sim.mujoco import MujocoPlant

DT = 0.005
LIMITS = SafetyLimits(max_velocity=0.5, max_acceleration=20.0)


@pytest.mark.network
@pytest.mark.parametrize("mode", ["lockstep", "realtime"])
def test_a_target_stopping_at_the_wall_is_not_overshot(mode: str) -> None:
    plant = RecordingPlant(MujocoPlant("table-contact", axes="y"))
    wall = float(plant.workspace[1][0])
    assert wall == 0.3
    targets = np.concatenate([np.arange(0.1, wall, 0.4 * DT), np.full(60, wall)])
    with RobotServer(plant, limits=LIMITS, mode=mode) as server, \
            UdpPlant(server.address[1], n_agents=1, n_dims=1, mode=mode) as client:
        client.reset([[0.1]])
        for y in targets:
            last = client.step([[y]])
    applied = np.array(plant.applied)[:, 0, 0]
    assert plant.refused == [] and server.stats["plant_refused"] == 0
    assert server.stats["internal_errors"] == 0
    assert np.max(applied) <= wall
    assert wall - applied[-1] < 1e-3  # it still gets to the wall
    assert last.position[0, 0] == pytest.approx(wall, abs=3e-3)
    assert np.max(accelerations(plant.applied, DT)) <= LIMITS.max_acceleration * (1 + 1e-6)


BOX = (np.array([-0.3, -0.2, 0.0]), np.array([0.3, 0.25, 0.4]))
coordinate = st.floats(-0.6, 0.7, allow_nan=False)


@settings(max_examples=80, deadline=None)
@given(
    start=st.tuples(st.floats(-0.29, 0.29), st.floats(-0.19, 0.24), st.floats(0.01, 0.39)),
    targets=st.lists(st.tuples(coordinate, coordinate, coordinate), min_size=1, max_size=12),
    repeats=st.integers(1, 30),
    n_dims=st.integers(1, 3),
)
def test_filtered_positions_stay_in_the_box_within_the_limits(start, targets, repeats,
                                                              n_dims) -> None:
    low, high = BOX[0][:n_dims], BOX[1][:n_dims]
    safety = SafetyFilter(LIMITS, DT, (low, high))
    safety.reset(np.array([start[:n_dims]]))
    trace = [safety.position]
    for target in targets:  # targets far outside the box included
        for _ in range(repeats):
            applied, _ = safety.filter(np.array([target[:n_dims]]))
            trace.append(applied)
    for _ in range(40):  # and a hold after them
        trace.append(safety.hold())
    positions = np.array(trace)[:, 0, :]
    assert np.all(positions >= low) and np.all(positions <= high)
    velocity = np.diff(positions, axis=0) / DT
    assert np.max(np.linalg.norm(velocity, axis=1)) <= LIMITS.max_velocity * (1 + 1e-9)
    acceleration = np.diff(np.vstack([np.zeros(n_dims), velocity]), axis=0) / DT
    assert np.max(np.linalg.norm(acceleration, axis=1)) <= LIMITS.max_acceleration * (1 + 1e-9)
    assert np.linalg.norm(velocity[-1]) < 1e-12  # the hold came to rest


class _NoBoxPlant(RecordingPlant):
    """The same plant, but it does not say what its workspace is (served with workspace=None,
    said explicitly: the plant's own refusals are all that keeps it in its box)."""

    def __init__(self, plant: MujocoPlant) -> None:
        super().__init__(plant)
        del self.workspace


@pytest.mark.network
def test_a_plant_that_hides_its_workspace_is_stopped_without_internal_errors() -> None:
    plant = _NoBoxPlant(MujocoPlant("table-contact", axes="y"))
    targets = np.concatenate([np.arange(0.1, 0.3, 0.4 * DT), np.full(20, 0.3)])
    with RobotServer(plant, limits=LIMITS, mode="lockstep", workspace=None) as server, \
            UdpPlant(server.address[1], n_agents=1, n_dims=1, mode="lockstep") as client:
        client.reset([[0.1]])
        for y in targets:
            client.step([[y]])
    assert server.stats["plant_refused"] >= 1 and server.stats["internal_errors"] == 0
    assert np.max(np.array(plant.applied)) <= 0.3

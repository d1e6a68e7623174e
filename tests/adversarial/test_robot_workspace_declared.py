"""A plant that declares no workspace is not served silently without workspace braking.

The safety filter learned the workspace by probing ``getattr(plant, "workspace", None)``; a
plant without the attribute (a user's driver, any wrapper around ``MujocoPlant``) ran with no
workspace braking at all. The server and ``SafePlant`` now refuse it unless told
``workspace=None`` or given a box. (This file imports only what existed before, so it fails on
the old code by behaviour, not by an import.)
"""

from __future__ import annotations

import pytest
from _robot_helpers import Forwarding

from comotion import InvalidInputError
from comotion.robot import RobotServer, SafePlant, SafetyLimits
from comotion.sim.mujoco import MujocoPlant

NO_BOX = ("plant Forwarding declares no workspace, so no wall would be braked for: give "
          "workspace=(low, high) in m, or workspace=None to run without workspace limits")


@pytest.fixture(scope="module")
def table() -> MujocoPlant:
    return MujocoPlant("table-contact", axes="y")


def test_a_server_refuses_a_plant_that_declares_no_workspace(table: MujocoPlant) -> None:
    with pytest.raises(InvalidInputError) as info:
        RobotServer(Forwarding(table), mode="lockstep")
    assert str(info.value) == NO_BOX


def test_safe_plant_refuses_a_plant_that_declares_no_workspace(table: MujocoPlant) -> None:
    with pytest.raises(InvalidInputError) as info:
        SafePlant(Forwarding(table))
    assert str(info.value) == NO_BOX


def test_no_workspace_must_be_said_and_a_given_box_is_braked_for(table: MujocoPlant) -> None:
    server = RobotServer(Forwarding(table), mode="lockstep", workspace=None)
    assert server.filter.workspace is None
    server.stop()
    safe = SafePlant(Forwarding(table), SafetyLimits(), workspace=([0.0], [0.2]))
    safe.reset([[0.1]])
    positions = [safe.step([[0.3]]).extra["target_3d"][0, 1] for _ in range(100)]
    assert max(positions) <= 0.2  # the given box's wall, not the scene's (0.3 m)
    assert safe.workspace is not None and safe.workspace[1].tolist() == [0.2]

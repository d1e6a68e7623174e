"""Safety must not depend on an attribute being present: the Plant contract is explicit.

The safety filter learns the workspace from the plant. A plant that does not declare one (a
user's driver, any wrapper around ``MujocoPlant``) used to be served with no workspace braking
at all, silently; the server and ``SafePlant`` now refuse it unless told ``workspace=None`` (or
given a box), and ``check_plant`` names the first way a plant breaks the contract.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from _robot_helpers import Forwarding

from comotion import InvalidInputError
from comotion.coupling import PoseSpring
from comotion.plant import BoundedPlant, PosePlant
from comotion.robot import RobotServer, SafePlant, UdpPlant
from comotion.sim import Measurement, PlantContractError, check_plant
from comotion.sim.ideal import IdealPlant, IdealPosePlant
from comotion.sim.mujoco import MujocoPlant

DT = 0.005


@pytest.fixture(scope="module")
def table() -> MujocoPlant:
    return MujocoPlant("table-contact", axes="y")


def test_a_safe_plant_declares_the_box_it_enforces(table: MujocoPlant) -> None:
    safe = SafePlant(table)
    assert isinstance(safe, BoundedPlant)
    low, high = safe.workspace
    np.testing.assert_array_equal(low, table.workspace[0])
    server = RobotServer(safe, mode="lockstep")  # a wrapper of a wrapper keeps the walls
    np.testing.assert_array_equal(server.filter.workspace[1], table.workspace[1])
    server.stop()


def test_a_malformed_workspace_is_refused_not_ignored(table: MujocoPlant) -> None:
    plant = Forwarding(table)
    plant.workspace = ([0.3], [0.1])  # type: ignore[attr-defined]
    with pytest.raises(InvalidInputError) as info:
        RobotServer(plant, mode="lockstep")
    assert str(info.value) == "Forwarding.workspace must have low < high, got [0.3] and [0.1]"


# -- check_plant on every built-in plant ---------------------------------------------------------
def test_check_plant_passes_the_ideal_plants() -> None:
    check_plant(IdealPlant(1, 1))
    check_plant(IdealPlant(2, 3, dt=0.01))
    poses = np.array([[0.5, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0], [0.9, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0]])
    spring = PoseSpring(100.0, 5.0, [-0.4, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0])
    check_plant(IdealPosePlant(spring), poses)


@pytest.mark.parametrize(("scene", "axes"), [("table-contact", "z"), ("stick", "xyz")])
def test_check_plant_passes_mujoco_plants_and_their_safe_wrapper(scene: str, axes: str) -> None:
    plant = MujocoPlant(scene, axes=axes)
    home = np.array(plant.scene.home)[:, ["xyz".index(a) for a in axes]]
    assert isinstance(plant, BoundedPlant) and isinstance(plant, PosePlant)
    check_plant(plant, home)
    check_plant(SafePlant(plant), home)


@pytest.mark.network
def test_check_plant_passes_the_udp_client(table: MujocoPlant) -> None:
    home = np.array(table.scene.home)[:, 1:2]
    with RobotServer(table, mode="lockstep") as server, \
            UdpPlant(server.address[1], n_agents=1, n_dims=1, mode="lockstep") as client:
        check_plant(client, home)


# -- check_plant on deliberately broken plants ---------------------------------------------------
class Good:
    """A 1-D plant that keeps the contract: tracks perfectly inside [0, 1] m."""

    dt = DT
    n_agents = 1
    n_dims = 1
    workspace = (np.array([0.0]), np.array([1.0]))

    def __init__(self) -> None:
        self.t = 0.0

    def _check(self, command: Any) -> np.ndarray:
        array = np.asarray(command, dtype=float)
        if array.shape != (1, 1) or not np.all(np.isfinite(array)):
            raise InvalidInputError("command must be finite, shape (1, 1)")
        if np.any(array < 0.0) or np.any(array > 1.0):
            raise InvalidInputError("command is outside the workspace")
        return array

    def reset(self, position: Any) -> Measurement:
        self.t = 0.0
        return Measurement(self.t, self._check(position), np.zeros((1, 1)))

    def step(self, command: Any) -> Measurement:
        array = self._check(command)
        self.t += self.dt
        return Measurement(self.t, array, np.zeros((1, 1)))


class NoDt(Good):
    dt = None  # type: ignore[assignment]


class NoAgents(Good):
    n_agents = 0


class TimeStands(Good):
    def step(self, command: Any) -> Measurement:
        return Measurement(0.0, self._check(command), np.zeros((1, 1)))


class ResetKeepsTime(Good):
    def reset(self, position: Any) -> Measurement:
        return Measurement(self.t, self._check(position), np.zeros((1, 1)))


class WrongShape(Good):
    def step(self, command: Any) -> Measurement:
        super().step(command)
        return Measurement(self.t, np.zeros(1), np.zeros((1, 1)))


class NanForce(Good):
    def step(self, command: Any) -> Measurement:
        measurement = super().step(command)
        return Measurement(measurement.t, measurement.position, np.full((1, 1), np.nan))


class TakesNan(Good):
    def _check(self, command: Any) -> np.ndarray:
        return np.asarray(command, dtype=float).reshape(1, 1) if np.size(command) == 1 \
            else super()._check(command)


class TypeErrorOnNan(Good):
    def step(self, command: Any) -> Measurement:
        if np.isnan(np.asarray(command, dtype=float)).any():
            raise TypeError("cannot move to NaN")
        return super().step(command)


class RefusalMoves(Good):
    def step(self, command: Any) -> Measurement:
        self.t += self.dt  # time passes before the command is checked
        array = self._check(command)
        return Measurement(self.t, array, np.zeros((1, 1)))


class NoWalls(Good):
    def _check(self, command: Any) -> np.ndarray:
        array = np.asarray(command, dtype=float)
        if array.shape != (1, 1) or not np.all(np.isfinite(array)):
            raise InvalidInputError("command must be finite, shape (1, 1)")
        return array


class UpsideDownBox(Good):
    workspace = (np.array([1.0]), np.array([0.0]))


class PosesWithoutKeywords(Good):
    n_joints = 7


class ReturnsTuple(Good):
    def reset(self, position: Any) -> Any:  # type: ignore[override]
        super().reset(position)
        return (0.0, position)


class DtDrifts(Good):
    def step(self, command: Any) -> Measurement:
        measurement = super().step(command)
        if self.t > 5.5 * DT:  # after the last step
            self.dt = 2 * DT
        return measurement


BROKEN = [
    (NoDt, "dt must be a finite number > 0 (the control period, s), got None"),
    (NoAgents, "n_agents must be an int >= 1, got 0"),
    (UpsideDownBox, "UpsideDownBox.workspace must have low < high, got [1.0] and [0.0]"),
    (PosesWithoutKeywords, "it declares n_joints (pose targets), but reset takes no "
                           "orientations"),
    (ReturnsTuple, "reset(position) returned tuple, not a Measurement"),
    (ResetKeepsTime, "a second reset(position) measured t = 0.03 s, expected 0 s (t restarts "
                     "at 0 on reset and advances by dt each step)"),
    (TimeStands, "step(command) measured t = 0 s, expected 0.005 s (t restarts at 0 on "
                 "reset and advances by dt each step)"),
    (WrongShape, "step(command) measured position of shape (1,), expected (1, 1)"),
    (NanForce, "step(command) measured a non-finite force"),
    (TakesNan, "step accepted a non-finite command (NaN): [[nan]]"),
    (TypeErrorOnNan, "step refused a non-finite command (NaN) with TypeError, not a ValueError "
                     "(such as comotion.InvalidInputError): cannot move to NaN"),
    (RefusalMoves, "step(command) after the refused non-finite command (NaN) measured "
                   "t = 0.025 s, expected 0.02 s (t restarts at 0 on reset and advances by dt "
                   "each step)"),
    (NoWalls, "step accepted a command outside the workspace: [[2.0]]"),
    (DtDrifts, "dt changed from 0.005 s to 0.01 while running"),
]


def test_check_plant_passes_the_good_plant() -> None:
    check_plant(Good())
    check_plant(Good(), [[0.25]], n_steps=10)


@pytest.mark.parametrize(("plant", "violation"), BROKEN, ids=[b[0].__name__ for b in BROKEN])
def test_check_plant_names_the_first_violation(plant: type, violation: str) -> None:
    with pytest.raises(PlantContractError) as info:
        check_plant(plant())
    assert str(info.value) == f"plant {plant.__name__} violates the Plant contract: {violation}"


def test_check_plant_checks_its_own_arguments() -> None:
    with pytest.raises(InvalidInputError) as info:
        check_plant(Good(), [[1.5]])
    assert str(info.value) == ("position must be inside the plant's workspace [[0.0], [1.0]] m, "
                               "got [[1.5]]")

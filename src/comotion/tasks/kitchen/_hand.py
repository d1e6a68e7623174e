"""The milk's pickup and putdown by physics: the robot's right arm in the scene ``kitchen-hand``.

The kitchen's arms stand at fixed mounts and reach about 0.8 m from the shoulder, so the fridge
(1.3 m in front of them) and the far half of the table are out of their reach; the robot's
platform drives to where it can reach. The drive is not simulated, only where it ends: the
scene's furniture is one mocap body (``kitchen``), and a drive by ``d`` in the x-y plane moves
it by ``-d``, which is the same physics as the robot moving by ``+d`` (a horizontal translation
changes nothing under gravity). Each skill drives so that the point it aims at lies at
:data:`REACH_POINT` in front of the arm, and maps positions between the kitchen frame and the
scene frame by ``d``.

- :meth:`KitchenHand.pick`: the milk stands where the kitchen says (its true pose), the arm
  moves its tool horizontally from :data:`APPROACH` m behind the aimed point (the stereo
  estimate) onto it, tracking it within the impedance controller's few millimetres, and
  :meth:`MujocoPlant.grasp` closes or refuses the grasp on the TRUE distance of the tool tip
  from the milk's centre; a held milk is lifted :data:`LIFT` m.
- :meth:`KitchenHand.place`: the platform drives to the target with the milk held; the scene
  restarts where the drive ends, the arm :data:`APPROACH` m before the target and the milk in
  the tool at the relative pose it was held in (measured at the end of the pickup). The tool
  moves in at :data:`CLEARANCE` m above the target and lowers at :data:`DESCENT_SPEED` until
  the support takes half the milk's weight off the wrist (or :data:`MAX_DESCENT` m), releases
  it and backs off; the milk's resting pose after :data:`SETTLE_S` s is the physics' (a target
  over no shelf lets it fall to the shelf below or the floor).

The arm's links do not collide with the furniture (its collision class; the milk does), so the
arm reaches into the fridge without modelling its own contacts there.
Chosen, not given: the reach point, the approach (15 cm in 0.5 s), the lift (3 cm), the
clearance (2 cm), the descent (10 cm/s, at most 6 cm), the contact threshold (half the milk's
weight) and the settling time (1 s, enough for a fall from the top shelf to the floor and the
bounce to die out).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from ..._errors import InvalidInputError
from ...sim import Measurement
from ...sim.mujoco import MujocoPlant
from ...validation import check_array

__all__ = ["APPROACH", "HAND_SCENE", "REACH_POINT", "KitchenHand", "PickResult"]

HAND_SCENE = "kitchen-hand"
"""The MuJoCo scene of the milk's skills (``comotion sim inspect kitchen-hand``)."""
GRASP = "milk"  # the scene's grasp of the milk
REACH_POINT = np.array([0.8, -0.4])
"""Where (x, y, m, scene frame) the platform brings the point a skill aims at."""
APPROACH = 0.15  # m behind the aimed point the tool starts
APPROACH_PERIODS = 100  # 0.5 s at 200 Hz
LIFT = 0.03  # m
CLEARANCE = 0.02  # m above the target the milk is carried in
DESCENT_SPEED = 0.1  # m/s
MAX_DESCENT = 0.06  # m below the carrying height
SETTLE_S = 1.0
FRAME_PERIODS = 8  # control periods per recorded state: 25 frames per second of simulated time
SEAT_SLACK = 1e-3  # m: the re-seated milk is where it was held (up to rounding)
CONTROL_DT = 0.005  # s


@dataclass(frozen=True)
class PickResult:
    """What a pickup did.

    Attributes
    ----------
    grasped : bool
        Whether the grasp closed.
    error : float
        TRUE distance of the tool tip from the milk's centre when the grasp closed or was
        refused, m.
    message : str
        The plant's refusal, or "".
    """

    grasped: bool
    error: float
    message: str = ""


class KitchenHand:
    """The milk's skills in the scene ``kitchen-hand`` (what they do: the module docs).

    Parameters
    ----------
    plant : MujocoPlant, optional
        A plant of the scene ``kitchen-hand`` (default: a new one).
    """

    def __init__(self, plant: MujocoPlant | None = None) -> None:
        self.plant = MujocoPlant(HAND_SCENE) if plant is None else plant
        if self.plant.scene.name != HAND_SCENE:
            raise InvalidInputError(
                f"plant must run the scene {HAND_SCENE!r}, got {self.plant.scene.name!r}")
        model = self.plant.model
        self._mocap = int(model.body_mocapid[model.body("kitchen").id])
        self._drive = np.zeros(3)
        self._upright = model.body("milk").quat.copy()
        self._weight = float(model.body_subtreemass[model.body("milk").id]
                             * np.linalg.norm(model.opt.gravity))
        self._held: tuple[NDArray[np.float64], NDArray[np.float64]] | None = None
        self._periods = 0
        self.states: list[NDArray[np.float64]] = []
        """The scene's state (joint positions, then the furniture's position) every
        :data:`FRAME_PERIODS` control periods since :meth:`start_recording`, for pictures."""

    def start_recording(self) -> None:
        """Forget the recorded states (an episode starts)."""
        self.states = []
        self._periods = 0

    def restore(self, state: NDArray[np.float64]) -> None:
        """Put the scene in a recorded state (kinematics only), e.g. to draw it."""
        nq = self.plant.model.nq
        state = check_array("state", state, shape=(nq + 3,))
        self.plant.data.qpos[:] = state[:nq]
        self.plant.data.mocap_pos[self._mocap] = state[nq:nq + 3]
        mujoco.mj_forward(self.plant.model, self.plant.data)

    @property
    def drive(self) -> NDArray[np.float64]:
        """Where the platform stands now (its displacement in the kitchen frame, m): a scene
        position plus this is a kitchen position."""
        return self._drive.copy()

    @property
    def holding(self) -> bool:
        """Whether the hand holds the milk (from a pickup until the putdown)."""
        return self._held is not None

    def pick(self, true: NDArray[np.float64], aim: NDArray[np.float64],
             tolerance: float) -> PickResult:
        """The milk standing at ``true`` (kitchen frame, m) is grasped by a tool sent to
        ``aim``: the grasp closes only within ``tolerance`` (m) of the milk's centre."""
        drive = np.r_[aim[:2] - REACH_POINT, 0.0]
        goal = aim - drive
        self.plant.reset([goal - [APPROACH, 0.0, 0.0]])
        self._held = None
        self._drive_to(drive)
        self.plant.place_object(GRASP, true - drive, self._upright)
        self._move(goal, APPROACH_PERIODS)
        self._hold(20)
        error = float(np.linalg.norm(self._tip() - self.plant.object_pose(GRASP)[0]))
        try:
            self.plant.grasp(GRASP, tolerance)
        except InvalidInputError as refused:
            return PickResult(False, error, str(refused))
        self._move(goal + [0.0, 0.0, LIFT], 60)
        self._held = self._relative_pose()
        return PickResult(True, error)

    def place(self, target: NDArray[np.float64]) -> NDArray[np.float64]:
        """Put the held milk down at ``target`` (kitchen frame, m); where it rests, m."""
        if self._held is None:
            raise InvalidInputError("the hand holds no milk to put down")
        drive = np.r_[target[:2] - REACH_POINT, 0.0]
        goal = target - drive + [0.0, 0.0, CLEARANCE]
        self.plant.reset([goal - [APPROACH, 0.0, 0.0]])  # where the drive ends
        self._drive_to(drive)
        self._seat(*self._held)
        self._move(goal, APPROACH_PERIODS)
        self._lower(goal)
        self.plant.release(GRASP)
        self._held = None
        self._move(self.plant.target[0] - [APPROACH, 0.0, 0.0], APPROACH_PERIODS)
        self._hold(int(round(SETTLE_S / CONTROL_DT)) - APPROACH_PERIODS)
        return self.plant.object_pose(GRASP)[0] + self._drive

    # -- internals -------------------------------------------------------------------------
    def _tip(self) -> NDArray[np.float64]:
        return self.plant.measure().extra["position_3d"][0].copy()

    def _tool(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The tool tip's position (m) and rotation matrix (3, 3), scene frame."""
        site = self.plant.arms[0].site
        return (self.plant.data.site_xpos[site].copy(),
                self.plant.data.site_xmat[site].reshape(3, 3).copy())

    def _relative_pose(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The milk's position (m) and rotation matrix in the tool frame now."""
        tip, rotation = self._tool()
        position, quat = self.plant.object_pose(GRASP)
        matrix = np.empty(9)
        mujoco.mju_quat2Mat(matrix, quat)
        return rotation.T @ (position - tip), rotation.T @ matrix.reshape(3, 3)

    def _seat(self, offset: NDArray[np.float64], relative: NDArray[np.float64]) -> None:
        """Put the milk in the tool at the relative pose it was held in and grasp it."""
        tip, rotation = self._tool()
        quat = np.empty(4)
        mujoco.mju_mat2Quat(quat, (rotation @ relative).ravel())
        self.plant.place_object(GRASP, tip + rotation @ offset, quat)
        self.plant.grasp(GRASP, float(np.linalg.norm(offset)) + SEAT_SLACK)

    def _drive_to(self, drive: NDArray[np.float64]) -> None:
        """The platform at ``drive`` (kitchen frame): the furniture at ``-drive``."""
        self.plant.data.mocap_pos[self._mocap] = -drive
        self._drive = drive.copy()
        mujoco.mj_forward(self.plant.model, self.plant.data)

    def _move(self, goal: NDArray[np.float64], periods: int) -> None:
        """To ``goal`` along a minimum-jerk profile (a linear one stops abruptly, and the
        impedance-controlled tool then overshoots by millimetres)."""
        start = self.plant.target[0]
        for s in np.linspace(0.0, 1.0, periods + 1)[1:]:
            self._step(start + (10 * s**3 - 15 * s**4 + 6 * s**5) * (np.asarray(goal) - start))

    def _hold(self, periods: int) -> None:
        target = self.plant.target[0]
        for _ in range(max(periods, 0)):
            self._step(target)

    def _lower(self, goal: NDArray[np.float64]) -> None:
        """Down at the descent speed until the support takes half the weight off the wrist
        (the tool's external force z rises from -m g past -m g / 2)."""
        step = DESCENT_SPEED * CONTROL_DT
        for k in range(1, int(round(MAX_DESCENT / step)) + 1):
            measurement = self._step(goal - [0.0, 0.0, k * step])
            if measurement.extra["force_3d"][0, 2] > -0.5 * self._weight:
                return

    def _step(self, command: NDArray[np.float64]) -> Measurement:
        measurement = self.plant.step([command])
        if self._periods % FRAME_PERIODS == 0:
            self.states.append(np.r_[self.plant.data.qpos, self.plant.data.mocap_pos[self._mocap]])
        self._periods += 1
        return measurement

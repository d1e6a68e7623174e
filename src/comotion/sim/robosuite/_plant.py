"""A robosuite two-arm task as a :class:`comotion.sim.PosePlant`: absolute tool-pose commands."""

from __future__ import annotations

import importlib
import importlib.util
import logging
from types import MappingProxyType
from typing import Any

import numpy as np
import pytransform3d.rotations as pr
from numpy.typing import ArrayLike, NDArray

from ..._errors import ComotionError, ConvergenceError, InvalidInputError, UnknownNameError
from ...plant import Measurement
from ...validation import check_array, check_int, check_number

__all__ = ["CONFIGURATIONS", "ROBOTS", "TASKS", "UNAVAILABLE_MESSAGE", "RobosuitePlant",
           "RobosuiteUnavailableError", "robosuite_available"]

#: The two-arm tasks the plant runs, with the task objects whose poses it measures (the
#: attributes of robosuite's environment holding them, in order: the first is "the object").
TASKS: dict[str, tuple[str, ...]] = {
    "TwoArmLift": ("pot",),
    "TwoArmPegInHole": ("peg", "hole"),
    "TwoArmHandover": ("hammer",),
}
ROBOTS = ("Panda", "Sawyer", "IIWA", "UR5e", "Kinova3", "Jaco")
CONFIGURATIONS = ("parallel", "opposed")
UNAVAILABLE_MESSAGE = (
    "robosuite is not installed in this environment: run `make .venv-robosuite` and use "
    ".venv-robosuite/bin/comotion (docs/robosuite.md)")

_UNIT_TOLERANCE = 1e-3  # accepted deviation of a quaternion's norm from 1 (renormalised)
# Arm 0 stands at negative y and arm 1 at positive y in both configurations; each arm's box
# reaches past the middle so the arms meet over the object (m, around the task's work height).
_BOX_X = (-0.5, 0.5)
_BOX_Y = ((-0.75, 0.15), (-0.15, 0.75))
_BOX_HEIGHT = 0.7
_NO_TABLE_HEIGHT = 0.8  # the work height of a task without a table (TwoArmPegInHole), m
# The move to a reset pose: the target travels at this speed, then holds until the tool is
# within the tolerances (or the time runs out).
_RESET_SPEED_M_S = 0.3
_RESET_TURN_RAD_S = 1.5
_RESET_HOLD_S = 3.0
_RESET_POSITION_TOL_M = 0.015
_RESET_ANGLE_TOL_RAD = np.radians(5.0)


class RobosuiteUnavailableError(ComotionError, ImportError):
    """robosuite cannot be imported here (it lives in ``.venv-robosuite``)."""


def robosuite_available() -> bool:
    """Whether robosuite is installed in this environment (found, not imported)."""
    return importlib.util.find_spec("robosuite") is not None


def _import_robosuite() -> Any:
    if not robosuite_available():
        raise RobosuiteUnavailableError(UNAVAILABLE_MESSAGE)
    # robosuite's import warns of optional parts (a private macro file, robosuite_models, a
    # humanoid's IK) and its arms of every controller part a fixed-base arm lacks: keep errors
    logging.disable(logging.WARNING)
    try:
        robosuite = importlib.import_module("robosuite")
    finally:
        logging.disable(logging.NOTSET)
    logging.getLogger("robosuite_logs").setLevel(logging.ERROR)
    for handler in logging.getLogger("robosuite_logs").handlers:
        handler.setLevel(logging.ERROR)
    return robosuite


def _controller_config(robosuite: Any, robot: str) -> dict[str, Any]:
    """robosuite's BASIC composite controller of ``robot`` with its arm's OSC taking absolute
    world-frame poses (position, rotation vector)."""
    config = robosuite.load_composite_controller_config(controller="BASIC", robot=robot)
    for part in config["body_parts"].values():
        if str(part.get("type", "")).startswith("OSC"):
            part["input_type"] = "absolute"
            part["input_ref_frame"] = "world"
    return config


_DIVERGENCE_WORDS = ("acceleration", "velocity", "position")


class RobosuitePlant:
    """A robosuite two-arm task behind comotion's :class:`~comotion.sim.PosePlant` contract.

    Commands are absolute tool poses in the world frame: positions (n_agents, 3), m, and
    ``orientations`` (n_agents, 4), unit quaternions (qw, qx, qy, qz), tracked by robosuite's
    operational-space controller (the BASIC composite controller with ``input_type="absolute"``
    and ``input_ref_frame="world"``) at ``control_freq``. The tool is each gripper's grip site.
    Measured forces are the wrist force/torque sensors (between flange and gripper) turned into
    the world frame and tared for the gripper's weight, i.e. the external wrench on the gripper
    (N, N m about the sensor site); the gripper's own inertia under acceleration is not tared.
    Grippers open and close with :meth:`grip`, held over the following steps.

    ``extra`` of every measurement holds ``orientation`` (n_agents, 4), ``force_3d``,
    ``torque_3d``, ``position_3d``, ``target_3d``, ``target_orientation``, ``gripper_closed``
    (n_agents,) bool, ``joint_position`` (a tuple of one array per arm, rad), ``objects`` (name
    -> pose (7,)), ``sites`` (``"object/site"`` -> pose (7,)), ``object_position`` and
    ``object_orientation`` (the task's first object), ``reward`` (robosuite's reward of the
    last step, 0 after a reset) and ``success`` (the task's ``_check_success()``).

    Parameters
    ----------
    task : str
        One of :data:`TASKS`.
    robots : pair of str
        The arms, each one of :data:`ROBOTS`.
    configuration : str
        ``"parallel"`` (side by side) or ``"opposed"`` (facing each other).
    control_freq : float
        Control rate, Hz (the period ``dt = 1 / control_freq``).
    seed : int, optional
        Seed of robosuite's placement randomisation (object poses at each new episode).
    grippers : pair of str, optional
        Each arm's gripper, one of robosuite's gripper classes (e.g. ``"Robotiq140Gripper"``)
        or ``"default"`` (the arm's own); None: both the arms' own.

    Attributes
    ----------
    dt : float
        Control period, s.
    n_agents, n_dims : int
        2 arms; 3 commanded position axes (orientations ride along, see :meth:`step`).
    env : robosuite environment
        The wrapped environment (its ``sim`` is robosuite's MuJoCo binding).
    """

    n_agents = 2
    n_dims = 3

    def __init__(self, task: str = "TwoArmLift", robots: tuple[str, str] | list[str] = (
            "Panda", "Panda"), *, configuration: str = "parallel", control_freq: float = 20.0,
            seed: int | None = None, grippers: tuple[str, str] | list[str] | None = None
            ) -> None:
        self.task = _check_name("task", task, tuple(TASKS))
        if isinstance(robots, str) or len(robots) != 2:
            raise InvalidInputError(f"robots must be two robot names, got {robots!r}")
        self.robots = tuple(_check_name("robot", r, ROBOTS) for r in robots)
        self.configuration = _check_name("configuration", configuration, CONFIGURATIONS)
        self.control_freq = check_number("control_freq", control_freq, minimum=1.0,
                                         maximum=500.0)
        self.seed = None if seed is None else check_int("seed", seed, minimum=0)
        if grippers is not None and (isinstance(grippers, str) or len(grippers) != 2):
            raise InvalidInputError(f"grippers must be two gripper names, got {grippers!r}")
        if grippers is not None and self.task == "TwoArmPegInHole":
            raise InvalidInputError("TwoArmPegInHole takes no grippers (robosuite fixes the peg "
                                    f"and the plate to the hands), got {list(grippers)!r}")
        robosuite = _import_robosuite()
        valid = ("default", *sorted(str(g) for g in robosuite.ALL_GRIPPERS if g is not None))
        self.grippers = (None if grippers is None
                         else tuple(_check_name("gripper", g, valid) for g in grippers))
        choice = {} if self.grippers is None else {"gripper_types": list(self.grippers)}
        import mujoco  # robosuite's own (a MuJoCo 3 release, see docs/robosuite.md)

        self._mujoco = mujoco
        self.env = robosuite.make(
            self.task, robots=list(self.robots), env_configuration=self.configuration,
            controller_configs=[_controller_config(robosuite, r) for r in self.robots],
            has_renderer=False, has_offscreen_renderer=False, use_camera_obs=False,
            control_freq=self.control_freq, ignore_done=True, hard_reset=False,
            seed=self.seed, **choice)
        self.dt = 1.0 / self.control_freq
        self._gripper_closed = np.zeros(self.n_agents, dtype=bool)
        self._bind()
        self._t = 0.0
        self._ready = False
        self._reward = 0.0

    def __repr__(self) -> str:
        state = f"t = {self._t:.3f} s" if self._ready else "not reset"
        return (f"<RobosuitePlant {self.task} with {self.robots[0]} and {self.robots[1]} "
                f"({self.configuration}), {self.control_freq:g} Hz; {state}>")

    def _bind(self) -> None:
        """Look up the ids of the tool sites, F/T sensors and grippers in the live model."""
        model = self.env.sim.model._model
        self._model, self._data = model, self.env.sim.data._data
        self._tool_sites = np.array([r.eef_site_id["right"] for r in self.env.robots])
        self._ft_sites, self._ft_bodies, self._force_adr, self._torque_adr = [], [], [], []
        for robot in self.env.robots:
            sensors = robot.gripper["right"].important_sensors
            force = model.sensor(sensors["force_ee"])
            torque = model.sensor(sensors["torque_ee"])
            site = int(force.objid[0])
            self._ft_sites.append(site)
            self._ft_bodies.append(int(model.site_bodyid[site]))
            self._force_adr.append(np.arange(force.adr[0], force.adr[0] + 3))
            self._torque_adr.append(np.arange(torque.adr[0], torque.adr[0] + 3))
        self._gravity = np.array(model.opt.gravity)
        self._joint_counts = [len(r.robot_joints) for r in self.env.robots]
        self._controllers = [r.composite_controller.part_controllers["right"]
                             for r in self.env.robots]
        self._gripper_dims = [r.gripper["right"].dof for r in self.env.robots]
        self._target = np.zeros((self.n_agents, 3))
        self._target_quat = np.tile([1.0, 0.0, 0.0, 0.0], (self.n_agents, 1))
        self._work_height = float(getattr(self.env, "table_offset", [0, 0, _NO_TABLE_HEIGHT])[2])

    # -- the Plant protocol -------------------------------------------------------------------
    @property
    def n_joints(self) -> int:
        """Joints of the arm with the most (``joints`` targets need arms of equal counts)."""
        return max(self._joint_counts)

    @property
    def workspace(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Each arm's box, (low, high) of shape (2, 3), m: arm 0 on the negative-y side, arm 1
        on the positive, both over the table (or around the work height without one)."""
        z0 = self._work_height
        low = np.array([[_BOX_X[0], _BOX_Y[i][0], z0] for i in range(self.n_agents)])
        high = np.array([[_BOX_X[1], _BOX_Y[i][1], z0 + _BOX_HEIGHT]
                         for i in range(self.n_agents)])
        return low, high

    def new_episode(self) -> Measurement:
        """Start a new episode as robosuite does (its start posture, object poses drawn by its
        placement randomisation, grippers open) and measure at t = 0."""
        self.env.reset()
        self._bind()  # a reset may rebuild the model
        self._mujoco.mj_forward(self._model, self._data)  # the sensors of the new state
        self._gripper_closed[:] = False
        positions, quats = self._tool_poses()
        self._target[:] = positions
        self._target_quat[:] = quats
        self._reward = 0.0
        self._t = 0.0
        self._ready = True
        return self.measure()

    def reset(self, position: ArrayLike, orientations: ArrayLike | None = None) -> Measurement:
        """A new episode (:meth:`new_episode`), then the tools driven to ``position`` (n_agents,
        3), m, with ``orientations`` (n_agents, 4), unit quaternions (qw, qx, qy, qz) (default:
        the start orientations), and held until within 15 mm and 5 degrees (an OSC holds a
        steady error against the imperfectly compensated gravity); time restarts at 0.

        Raises
        ------
        InvalidInputError
            For a misshapen, non-finite or out-of-workspace position or a non-unit quaternion.
        ConvergenceError
            When a tool does not reach its pose within the move and 3 s of holding.
        """
        target = self._check_position("position", position)
        quats = None if orientations is None else self._check_quaternions(orientations)
        start = self.new_episode()
        quats = start.extra["orientation"] if quats is None else quats
        self._drive_to(start.position, start.extra["orientation"], target, quats)
        self._t = 0.0
        self._reward = 0.0
        return self.measure()

    def step(self, command: ArrayLike, orientations: ArrayLike | None = None,
             joints: ArrayLike | None = None) -> Measurement:
        """Track the tool poses for one control period and measure.

        ``command`` (n_agents, 3), m, world frame, inside :attr:`workspace`; ``orientations``
        (n_agents, 4), unit quaternions (qw, qx, qy, qz), world frame (default: keep the last);
        ``joints`` (n_agents, n_joints), rad, within the joint limits: the posture the
        controller's null space pulls to from now on (default: robosuite's start posture).
        Everything is validated before anything moves.
        """
        if not self._ready:
            raise InvalidInputError("reset(position) or new_episode() must be called before "
                                    "step(command)")
        target = self._check_position("command", command)
        quats = None if orientations is None else self._check_quaternions(orientations)
        postures = None if joints is None else self._check_joints(joints)
        if postures is not None:
            for controller, posture in zip(self._controllers, postures, strict=True):
                controller.initial_joint = np.array(posture)
        self._target[:] = target
        if quats is not None:
            self._target_quat[:] = quats
        self._advance()
        return self.measure()

    def grip(self, arm: int, closed: bool) -> None:
        """Close (``closed=True``) or open arm ``arm``'s gripper from the next step on."""
        arm = check_int("arm", arm, minimum=0, maximum=self.n_agents - 1)
        if not isinstance(closed, (bool, np.bool_)):
            raise InvalidInputError(f"closed must be True or False, got {closed!r}")
        self._gripper_closed[arm] = bool(closed)

    # -- measurement ---------------------------------------------------------------------------
    def measure(self) -> Measurement:
        """What the sensors read now (no physics step)."""
        positions, quats = self._tool_poses()
        forces, torques = self.wrist_wrenches()
        objects, sites = self._object_poses()
        first = objects[TASKS[self.task][0]]
        extra: dict[str, Any] = {
            "position_3d": positions,
            "force_3d": forces,
            "torque_3d": torques,
            "orientation": quats,
            "target_3d": self._target.copy(),
            "target_orientation": self._target_quat.copy(),
            "gripper_closed": self._gripper_closed.copy(),
            "joint_position": tuple(np.array(self._data.qpos[r._ref_joint_pos_indexes])
                                    for r in self.env.robots),
            "objects": MappingProxyType(objects),
            "sites": MappingProxyType(sites),
            "object_position": first[:3].copy(),
            "object_orientation": first[3:].copy(),
            "reward": self._reward,
            "success": self.success(),
        }
        return Measurement(t=self._t, position=positions.copy(), force=forces.copy(),
                           extra=MappingProxyType(extra))

    def pad_offsets(self) -> NDArray[np.float64]:
        """Where each gripper's finger pads meet, (n_agents, 3) m in its tool frame: the
        midpoint of its left and right finger pads now (the grip site of some grippers lies
        centimetres from it)."""
        offsets = np.empty((self.n_agents, 3))
        for i, robot in enumerate(self.env.robots):
            geoms = robot.gripper["right"].important_geoms
            pads = [self._data.geom_xpos[self._model.geom(geoms[side][0]).id]
                    for side in ("left_fingerpad", "right_fingerpad")]
            site = self._tool_sites[i]
            rotation = self._data.site_xmat[site].reshape(3, 3)
            offsets[i] = rotation.T @ (0.5 * (pads[0] + pads[1]) - self._data.site_xpos[site])
        return offsets

    def success(self) -> bool:
        """The task's own success check (robosuite's ``_check_success()``)."""
        return bool(self.env._check_success())

    def wrist_wrenches(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """External force (N) and torque (N m, about the sensor site) on each gripper, world
        frame, tared for the gripper's weight (the subtree below the sensor, at its live centre
        of mass)."""
        model, data = self._model, self._data
        forces, torques = np.empty((self.n_agents, 3)), np.empty((self.n_agents, 3))
        for i in range(self.n_agents):
            site, body = self._ft_sites[i], self._ft_bodies[i]
            rotation = data.site_xmat[site].reshape(3, 3)
            weight = model.body_subtreemass[body] * self._gravity
            lever = data.subtree_com[body] - data.site_xpos[site]
            # the sensor reads what the flange exerts on the gripper, which balances the
            # gripper's weight and the external load: external = -(reading + weight)
            forces[i] = -rotation @ data.sensordata[self._force_adr[i]] - weight
            torques[i] = -rotation @ data.sensordata[self._torque_adr[i]] - np.cross(lever,
                                                                                   weight)
        return forces, torques

    def close(self) -> None:
        """Free robosuite's environment."""
        self.env.close()

    @property
    def model(self) -> Any:
        """The live ``mujoco.MjModel`` (for :class:`comotion.render.Renderer`; its cameras
        include robosuite's ``frontview``, ``birdview`` and ``agentview``)."""
        return self._model

    @property
    def data(self) -> Any:
        """The live ``mujoco.MjData``."""
        return self._data

    @property
    def time(self) -> float:
        """Time since the last reset, s."""
        return self._t

    # -- internals -----------------------------------------------------------------------------
    def _advance(self) -> None:
        """One control period of robosuite's env.step towards the current targets."""
        action = []
        rotvecs = _quat_to_rotvec(self._target_quat)
        for i in range(self.n_agents):
            grip = 1.0 if self._gripper_closed[i] else -1.0
            action += [*self._target[i], *rotvecs[i], *([grip] * self._gripper_dims[i])]
        before = self._divergences()
        _, reward, _, _ = self.env.step(np.array(action))
        self._reward = float(reward)
        self._t += self.dt
        grown = [word for word, old, new in zip(_DIVERGENCE_WORDS, before, self._divergences(),
                                                strict=True) if new > old]
        if grown:  # MuJoCo reset its state: the episode cannot go on from there
            self._ready = False
            raise ConvergenceError(
                f"the simulation diverged (bad {', '.join(grown)}; MuJoCo reset its state) at "
                f"t = {self._t:.4g} s; start a new episode")

    def _divergences(self) -> tuple[int, ...]:
        """MuJoCo's counts of bad accelerations, velocities and positions so far."""
        import mujoco

        warnings = (mujoco.mjtWarning.mjWARN_BADQACC, mujoco.mjtWarning.mjWARN_BADQVEL,
                    mujoco.mjtWarning.mjWARN_BADQPOS)
        return tuple(int(self._data.warning[w].number) for w in warnings)

    def _drive_to(self, start: NDArray[np.float64], start_quat: NDArray[np.float64],
                  target: NDArray[np.float64], quats: NDArray[np.float64]) -> None:
        distance = float(np.max(np.linalg.norm(target - start, axis=1)))
        turn = float(np.max(_angles(start_quat, quats)))
        n_move = max(1, int(np.ceil(max(distance / _RESET_SPEED_M_S, turn / _RESET_TURN_RAD_S)
                                    / self.dt)))
        for k in range(1, n_move + 1):
            s = k / n_move
            self._target[:] = start + s * (target - start)
            self._target_quat[:] = _slerp(start_quat, quats, s)
            self._advance()
        for _ in range(int(np.ceil(_RESET_HOLD_S / self.dt))):
            positions, measured = self._tool_poses()
            if (np.all(np.linalg.norm(positions - target, axis=1) < _RESET_POSITION_TOL_M)
                    and np.all(_angles(measured, quats) < _RESET_ANGLE_TOL_RAD)):
                return
            self._advance()
        positions, measured = self._tool_poses()
        self._ready = False
        raise ConvergenceError(
            f"the tools of {self.robots[0]} and {self.robots[1]} did not reach the reset pose "
            f"within {_RESET_HOLD_S:g} s of holding: position errors "
            f"{np.round(np.linalg.norm(positions - target, axis=1), 4).tolist()} m, angle errors "
            f"{np.round(np.degrees(_angles(measured, quats)), 2).tolist()} deg")

    def _tool_poses(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        positions = np.array(self._data.site_xpos[self._tool_sites])
        quats = np.empty((self.n_agents, 4))
        for i, site in enumerate(self._tool_sites):
            self._mujoco.mju_mat2Quat(quats[i], self._data.site_xmat[site])
        return positions, quats

    def _object_poses(self) -> tuple[dict[str, NDArray[np.float64]],
                                     dict[str, NDArray[np.float64]]]:
        model, data = self._model, self._data
        objects, sites = {}, {}
        for name in TASKS[self.task]:
            obj = getattr(self.env, name)
            body = model.body(obj.root_body).id
            objects[name] = np.concatenate([data.xpos[body], data.xquat[body]])
            for site_key, site_name in obj.important_sites.items():
                site = model.site(site_name).id
                quat = np.empty(4)
                self._mujoco.mju_mat2Quat(quat, data.site_xmat[site])
                sites[f"{name}/{site_key}"] = np.concatenate([data.site_xpos[site], quat])
        return objects, sites

    def _check_position(self, name: str, value: ArrayLike) -> NDArray[np.float64]:
        array = check_array(name, value, shape=(self.n_agents, 3))
        low, high = self.workspace
        outside = np.any((array < low) | (array > high), axis=1)
        if np.any(outside):
            arm = int(np.argmax(outside))
            raise InvalidInputError(
                f"{name} for arm {arm} ({self.robots[arm]}) is outside its workspace "
                f"[{low[arm].tolist()}, {high[arm].tolist()}] m, got "
                f"{np.round(array[arm], 4).tolist()}")
        return array

    def _check_quaternions(self, value: ArrayLike) -> NDArray[np.float64]:
        quats = check_array("orientations", value, shape=(self.n_agents, 4))
        norms = np.linalg.norm(quats, axis=1)
        if np.any(np.abs(norms - 1.0) > _UNIT_TOLERANCE):
            arm = int(np.argmax(np.abs(norms - 1.0)))
            raise InvalidInputError(
                f"orientations for arm {arm} ({self.robots[arm]}) must be a unit quaternion "
                f"(qw, qx, qy, qz), got norm {norms[arm]:.4g}")
        return quats / norms[:, None]

    def _check_joints(self, value: ArrayLike) -> NDArray[np.float64]:
        if len(set(self._joint_counts)) != 1:
            raise InvalidInputError(
                f"joints targets need arms with equal joint counts, got {self.robots[0]} "
                f"({self._joint_counts[0]}) and {self.robots[1]} ({self._joint_counts[1]})")
        q = check_array("joints", value, shape=(self.n_agents, self.n_joints))
        for arm in range(self.n_agents):
            low, high = self._limits(arm)
            bad = np.flatnonzero((q[arm] < low) | (q[arm] > high))
            if bad.size:
                j = int(bad[0])
                raise InvalidInputError(
                    f"joints for arm {arm} ({self.robots[arm]}) joint {j} must be within its "
                    f"limits [{low[j]:.4g}, {high[j]:.4g}] rad, got {q[arm, j]:.4g}")
        return q

    def _limits(self, arm: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        robot = self.env.robots[arm]
        ranges = np.array([self._model.jnt_range[self._model.joint(j).id]
                           for j in robot.robot_joints])
        return ranges[:, 0], ranges[:, 1]


def _check_name(kind: str, value: Any, valid: tuple[str, ...]) -> str:
    if not isinstance(value, str) or value not in valid:
        raise UnknownNameError(f"unknown {kind} {value!r}; valid {kind}s: {', '.join(valid)}")
    return value


def _quat_to_rotvec(quats: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rotation vectors (n, 3), rad, of unit quaternions (n, 4) (qw, qx, qy, qz)."""
    return np.array([pr.compact_axis_angle_from_quaternion(q) for q in quats])


def _angles(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rotation angles between unit quaternions row by row, rad."""
    return np.array([pr.quaternion_dist(p, q) for p, q in zip(a, b, strict=True)])


def _slerp(a: NDArray[np.float64], b: NDArray[np.float64], s: float) -> NDArray[np.float64]:
    """Spherical interpolation from ``a`` to ``b`` (n, 4), the shorter way, at ``s`` in [0, 1]."""
    return np.array([pr.quaternion_slerp(p, q, s, shortest_path=True)
                     for p, q in zip(a, b, strict=True)])

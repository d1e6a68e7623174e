"""A MuJoCo scene as a :class:`comotion.sim.Plant`: 2 kHz physics under 200 Hz task commands."""

from __future__ import annotations

import struct
import zlib
from pathlib import Path
from types import MappingProxyType
from typing import Any

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..._errors import ConvergenceError, InvalidInputError
from ...plant import Measurement
from ...validation import check_array, check_int, check_positive
from ._compose import compose
from ._control import (
    ArmHandles,
    ImpedanceGains,
    control_all_arms,
    orientation_error,
    stabilising_armature,
)
from ._grasping import (
    GraspHandles,
    closed_grasps,
    free_joint_of,
    held_by,
    lookup,
    object_pose,
    place_free_body,
    set_weld_relpose,
    tip_distance,
)
from ._ik import solve_ik
from ._person import PersonImpedance
from ._scene import Scene
from ._scene_file import load_scene

__all__ = ["MujocoPlant"]

_AXES = "xyz"
_REACH_MARGIN_M = 0.01
_SETTLE_S = 0.25
_UNIT_TOLERANCE = 1e-3  # accepted deviation of a quaternion's norm from 1 (renormalised)
# MuJoCo's own divergence checks: on a non-finite or huge state it warns, resets the data and
# carries on, so a run would go on measuring from a reset state.
_DIVERGENCE = {mujoco.mjtWarning.mjWARN_BADQACC: "acceleration",
               mujoco.mjtWarning.mjWARN_BADQVEL: "velocity",
               mujoco.mjtWarning.mjWARN_BADQPOS: "position"}


class MujocoPlant:
    """A MuJoCo scene whose arms track task-space position (and optionally pose) commands.

    Physics runs at 2 kHz (``substeps`` steps of 0.5 ms per control period); each arm runs the
    Cartesian impedance controller of :func:`cartesian_impedance`, with commands interpolated
    linearly between control periods; a commanded tool orientation (``step(command,
    orientations)``) is held from the period it arrives in. Measured positions are the tool tips;
    measured forces are the wrist F/T readings turned into the world frame and tared for the
    tool's weight, i.e. the external force on each tool.

    The scene's closed grasps hold from every reset on; :meth:`grasp` closes a grasp at run
    time (the object held where it is, refused when the tool tip is farther than the grasp's
    tolerance from its site) and :meth:`release` opens it (the object then moves by physics
    alone). ``Measurement.extra["grasps_closed"]`` names the grasps closed. In a scene with
    grasps, ``extra["object_name"]``, ``["object_position"]`` (m) and
    ``["object_orientation"]`` (qw, qx, qy, qz) give the world pose of the body that the
    scene's first grasp holds.

    Parameters
    ----------
    scene : str, path or Scene
        Built-in scene name (see :func:`list_scenes`), a scene file (see :func:`load_scene`),
        or a loaded :class:`Scene`.
    axes : str
        Task-space axes the commands drive, a subset of ``"xyz"`` in order; the other
        coordinates are held at the scene's home position.
    gains : ImpedanceGains, optional
        Controller gains of every arm (default: each arm's gains in the scene).
    person : PersonImpedance, optional
        A simulated person acting on the scene (default: the scene's person, if any).
    package_paths : sequence of str or path
        Folders that ``package://`` URIs of the scene's URDFs are resolved against.
    substeps : int
        Physics steps per control period (10 gives 2 kHz physics under 200 Hz commands).
    sensor_cutoff_hz : float or None
        Cut-off of the wrist F/T sensors' first-order low-pass filter, Hz, run at the physics
        rate on the raw sensor-frame readings as a real sensor's filter does (chosen: 25 Hz;
        the LWR's FRI force estimate and strain-gauge sensors are filtered similarly). None
        reads the raw constraint forces, impact spikes of a millisecond included.

    Attributes
    ----------
    dt : float
        Control period, s.
    n_agents, n_dims : int
        Number of arms; number of commanded axes.
    gains : tuple of ImpedanceGains
        Controller gains of each arm.
    added_armature : list of ndarray
        Rotor inertia, kg m^2, given to each arm's joints that had none (see
        :func:`stabilising_armature`; zero where the model has an armature).
    """

    def __init__(
        self,
        scene: str | Path | Scene = "stick",
        *,
        axes: str = "xyz",
        gains: ImpedanceGains | None = None,
        person: PersonImpedance | None = None,
        substeps: int = 10,
        sensor_cutoff_hz: float | None = 25.0,
        package_paths: tuple[str | Path, ...] | list[str | Path] = (),
    ) -> None:
        self.axes = _check_axes(axes)
        if gains is not None and not isinstance(gains, ImpedanceGains):
            raise InvalidInputError("gains must be an ImpedanceGains")
        if person is not None and not isinstance(person, PersonImpedance):
            raise InvalidInputError("person must be a PersonImpedance")
        self.scene: Scene = (scene if isinstance(scene, Scene)
                             else load_scene(scene, package_paths))
        self.gains = tuple(gains or arm.gains for arm in self.scene.arms)
        self.substeps = check_int("substeps", substeps, minimum=1, maximum=100)
        self.sensor_cutoff_hz = None if sensor_cutoff_hz is None else check_positive(
            "sensor_cutoff_hz", sensor_cutoff_hz)
        self.model, layouts = compose(self.scene)
        self.data = mujoco.MjData(self.model)
        self.arms = [ArmHandles.find(self.model, layout) for layout in layouts]
        self.added_armature = [stabilising_armature(self.model, arm, arm_gains)
                               for arm, arm_gains in zip(self.arms, self.gains, strict=True)]
        for arm, added in zip(self.arms, self.added_armature, strict=True):
            self.model.dof_armature[arm.dofs] += added
        if len({len(arm.joints) for arm in self.arms}) != 1:
            raise InvalidInputError(
                f"the arms of scene {self.scene.name!r} must have the same number of joints, "
                f"got {[len(arm.joints) for arm in self.arms]}")
        self.person = person if person is not None else self.scene.make_person()
        if self.person is not None:
            self.person.bind(self.model)
        self.dt = self.substeps * float(self.model.opt.timestep)
        self.n_agents = len(self.arms)
        self.n_dims = len(self.axes)
        self._columns = np.array([_AXES.index(a) for a in self.axes])
        self._home = np.array(self.scene.home, dtype=np.float64)
        # one target orientation per arm (the arm's tool rotation until orientation commands)
        self._rotations = self.scene.rotations()
        self._target_quaternions = np.empty((self.n_agents, 4))
        self._low = np.array(self.scene.workspace_low)
        self._high = np.array(self.scene.workspace_high)
        self._shoulders, self._reach, self._ee_to_wrist = self._arm_geometry()
        self._gain_vector = np.array([g.vector for g in self.gains])
        self._fractions = (np.arange(1, self.substeps + 1) / self.substeps)[:, None, None]
        step = float(self.model.opt.timestep)
        self._sensor_alpha = 1.0 if self.sensor_cutoff_hz is None else 1.0 - np.exp(
            -2.0 * np.pi * self.sensor_cutoff_hz * step)
        self._sensors = np.zeros(self.model.nsensordata)
        self._ee_sites = np.array([a.site for a in self.arms])
        self._ft_sites = np.array([a.ft_site for a in self.arms])
        self._force_adr = np.array([np.arange(a.force_adr, a.force_adr + 3) for a in self.arms])
        self._torque_adr = np.array([np.arange(a.torque_adr, a.torque_adr + 3)
                                     for a in self.arms])
        self._tool_com = np.array([a.tool_com for a in self.arms])
        self._tool_weight = np.array([a.tool_weight for a in self.arms])
        self._arm_qpos = np.array([a.qpos for a in self.arms])
        self._arm_joints = np.array([a.joints for a in self.arms])
        self._arm_dofs = np.array([a.dofs for a in self.arms])
        self._arm_act = np.array([a.actuators for a in self.arms])
        self._torque_limit = np.array([a.torque_limit for a in self.arms])
        self._posture = np.zeros((self.n_agents, len(self.arms[0].joints)))
        self._seeds = [None if cfg.ik_seed is None
                       else _seed(cfg.name, cfg.ik_seed, len(arm.joints))
                       for cfg, arm in zip(self.scene.arms, self.arms, strict=True)]
        data = self.data  # MjData arrays are views of fixed buffers: bind them once
        self._control_args = (
            self._arm_joints, self._arm_dofs, self._arm_qpos, self._ee_sites, self._arm_act,
            data.xanchor, data.xaxis, data.qpos, data.qvel, data.qfrc_bias, data.site_xpos,
            data.site_xmat)
        self._control_tail = (self._rotations, self._posture, self._gain_vector,
                              self._torque_limit, data.ctrl)
        self._joint_low = np.array([a.joint_low for a in self.arms])
        self._joint_high = np.array([a.joint_high for a in self.arms])
        self._set_rotations(self._rotations.copy())
        self._target = self._home.copy()
        self._grasps = GraspHandles.find(self.model, self.scene)
        self._t = 0.0
        self._ready = False
        self._compile_controller()

    def _compile_controller(self) -> None:
        """Run the compiled controller once, so that JIT compilation (seconds on a cold cache)
        happens here and not inside the first control period a server or skill times."""
        control_all_arms(*self._control_args, self._home.copy(), np.zeros_like(self._home),
                         *self._control_tail)
        self.data.ctrl[:] = 0.0
        orientation_error(np.eye(3), np.eye(3))  # solve_ik's (reset), compiled alike

    def __repr__(self) -> str:
        arms = ", ".join(f"{a.name} ({len(h.joints)} joints)"
                         for a, h in zip(self.scene.arms, self.arms, strict=True))
        state = f"t = {self._t:.3f} s" if self._ready else "not reset"
        return (f"<MujocoPlant scene {self.scene.name!r}: arms {arms}; axes {self.axes!r}; "
                f"{1.0 / self.model.opt.timestep:.0f} Hz physics; {state}>")

    def _repr_png_(self) -> bytes | None:
        """A 480x360 frame of the scene as it is now, for Jupyter; None (the text is shown)
        when MuJoCo cannot make a GL context here (set ``MUJOCO_GL=egl`` or ``osmesa``)."""
        try:
            renderer = mujoco.Renderer(self.model, 360, 480)
        except Exception:  # no GL context here (any of several errors): show __repr__
            return None
        try:
            data = self.data
            if not self._ready:  # the zero posture, kinematics only
                data = mujoco.MjData(self.model)
                mujoco.mj_forward(self.model, data)
            renderer.update_scene(data, camera=self._snapshot_camera())
            return _png(renderer.render())
        finally:
            renderer.close()

    def _snapshot_camera(self) -> mujoco.MjvCamera:
        """A free camera in front of the arms looking at their bases and homes."""
        camera = mujoco.MjvCamera()
        bases = np.array([arm.position for arm in self.scene.arms])
        camera.lookat[:] = 0.5 * (bases.mean(axis=0) + self._home.mean(axis=0))
        camera.distance = 2.0
        camera.azimuth = 155.0
        camera.elevation = -20.0
        return camera

    # -- the Plant protocol -------------------------------------------------------------------
    def reset(self, position: ArrayLike, orientations: ArrayLike | None = None) -> Measurement:
        """Place the arms (by IK) with their tools at ``position`` (n_agents, n_dims), m, at rest.

        ``orientations`` (n_agents, 4), unit quaternions (qw, qx, qy, qz) in the world frame,
        are the tool orientations to place and then hold (default: each arm's
        ``tool_rotation`` in the scene). Held objects are re-seated in the tools, the scene's
        person starts a new epoch, and the physics settles for 0.25 s under the controller
        before time restarts at 0.
        """
        rotations = self._target_rotations(orientations)
        targets = self._full_targets(self._check("position", position, rotations))
        scratch = mujoco.MjData(self.model)  # IK may fail: keep the live state until it succeeds
        postures = [solve_ik(self.model, scratch, arm, target, rotation, seed)
                    for arm, target, rotation, seed in zip(
                        self.arms, targets, rotations, self._seeds, strict=True)]
        self._set_rotations(rotations)
        mujoco.mj_resetData(self.model, self.data)
        for arm, posture in zip(self.arms, postures, strict=True):
            self.data.qpos[arm.qpos] = posture
        mujoco.mj_forward(self.model, self.data)
        self._seat_held_object()
        self._sensors[:] = self.data.sensordata
        self._posture[:] = postures  # in place: the control arguments hold this array
        self._target = targets
        if self.person is not None:
            self.person.new_epoch()
        self._t = 0.0
        self._ready = False
        before = self._divergences()
        for _ in range(int(round(_SETTLE_S / self.model.opt.timestep))):
            self._physics_step(targets, np.zeros_like(targets))
        self._check_divergence(before, "while settling after a reset")
        self.data.time = 0.0
        self._t = 0.0
        self._ready = True
        return self.measure()

    def step(self, command: ArrayLike, orientations: ArrayLike | None = None,
             joints: ArrayLike | None = None) -> Measurement:
        """Track ``command`` (n_agents, n_dims), m, for one control period and measure.

        ``orientations`` (n_agents, 4), unit quaternions (qw, qx, qy, qz), world frame, are the
        tool orientations to track from this period on (default: keep the last ones); the
        controller's rotational stiffness pulls each tool along the rotation vector (log map)
        of its orientation error. ``joints`` (n_agents, n_joints), rad, within the joint limits,
        are the posture the null space is pulled to from this period on (default: keep the
        last, the reset's IK solution). Everything is validated before anything moves: a
        non-finite command or one outside the scene's workspace or reach raises
        :class:`InvalidInputError` and the arms stay where they are.
        """
        if not self._ready:
            raise InvalidInputError("reset(position) must be called before step(command)")
        rotations = None if orientations is None else self._target_rotations(orientations)
        postures = None if joints is None else self._check_joints(joints)
        targets = self._full_targets(self._check("command", command, rotations))
        if rotations is not None:
            self._set_rotations(rotations)
        if postures is not None:
            self._posture[:] = postures  # in place: the control arguments hold this array
        start = self._target
        velocity = (targets - start) / self.dt
        before = self._divergences()
        for target in start + (targets - start) * self._fractions:  # linear interpolation
            self._physics_step(target, velocity)
        self._target = targets
        self._t += self.dt
        self._check_divergence(before, f"at t = {self._t:.4g} s")
        return self.measure()

    def _divergences(self) -> tuple[int, ...]:
        return tuple(int(self.data.warning[w].number) for w in _DIVERGENCE)

    def _check_divergence(self, before: tuple[int, ...], when: str) -> None:
        """Raise ConvergenceError (the plant then needs a reset) if MuJoCo found the physics
        diverged since ``before`` (and reset its state)."""
        grown = [word for word, old, new in zip(_DIVERGENCE.values(), before,
                                                self._divergences(), strict=True) if new > old]
        if grown:
            self._ready = False
            raise ConvergenceError(
                f"scene {self.scene.name!r} diverged {when}: MuJoCo found a non-finite or huge "
                f"{' and '.join(grown)} and reset the physics (physics step "
                f"{float(self.model.opt.timestep):g} s); reset the plant")

    # -- measurement ---------------------------------------------------------------------------
    def measure(self) -> Measurement:
        """What the sensors read now (no physics step)."""
        positions = self.data.site_xpos[self._ee_sites]
        forces, torques = self.wrist_wrenches()
        quats = np.empty((self.n_agents, 4))
        for i, site in enumerate(self._ee_sites):
            mujoco.mju_mat2Quat(quats[i], self.data.site_xmat[site])
        extra: dict[str, Any] = {
            "position_3d": positions,
            "force_3d": forces,
            "torque_3d": torques,
            "orientation": quats,
            "joint_position": self.data.qpos[self._arm_qpos],
            "joint_velocity": self.data.qvel[self._arm_dofs],
            "joint_limit_margin": self.joint_limit_margin(),
            "target_3d": self._target.copy(),
            "target_orientation": self._target_quaternions.copy(),
            "grasps_closed": closed_grasps(self._grasps, self.data),
        }
        extra.update(self._object_state())
        return Measurement(
            t=self._t,
            position=positions[:, self._columns].copy(),
            force=forces[:, self._columns].copy(),
            extra=MappingProxyType(extra),
        )

    # -- grasps at run time ---------------------------------------------------------------------
    @property
    def grasp_names(self) -> tuple[str, ...]:
        """Names of the scene's grasps (see :meth:`grasp`)."""
        return tuple(self._grasps)

    def grasp_closed(self, name: str) -> bool:
        """Whether grasp ``name`` holds its object now."""
        return bool(self.data.eq_active[lookup(self._grasps, name, self.scene.name).equality])

    def grasp(self, name: str, tolerance: float | None = None) -> float:
        """Close grasp ``name``: its arm holds the object from now on at the relative pose
        measured now (the object is not moved). Returns the tool tip's distance from the
        grasp site, m.

        Refused (:class:`InvalidInputError`, nothing changes) before a reset, when the grasp is
        closed already, when its arm holds another object, and when the tool tip is farther
        than ``tolerance`` (m; default: the grasp's own in the scene) from the grasp site; an
        unknown name raises :class:`UnknownNameError` listing the scene's grasps.
        """
        handle = lookup(self._grasps, name, self.scene.name)
        tolerance = (handle.grasp.tolerance if tolerance is None
                     else check_positive("tolerance", tolerance))
        if not self._ready:
            raise InvalidInputError("reset(position) must be called before grasp(name)")
        arm = self.scene.arms[handle.arm].name
        if self.data.eq_active[handle.equality]:
            raise InvalidInputError(f"grasp {name!r} is closed already")
        holding = held_by(self._grasps, self.data, handle.arm)
        if holding:
            raise InvalidInputError(
                f"grasp {name!r}: arm {arm!r} holds {self._grasps[holding[0]].grasp.object!r} "
                f"(grasp {holding[0]!r}); release it first")
        distance = tip_distance(self.data, handle, self.arms[handle.arm].site)
        if distance > tolerance:
            raise InvalidInputError(
                f"grasp {name!r}: the tool tip of arm {arm!r} is {1e3 * distance:.1f} mm from "
                f"site {handle.grasp.site!r} of {handle.grasp.object!r}, farther than the "
                f"grasp tolerance {1e3 * tolerance:.1f} mm")
        set_weld_relpose(self.model, self.data, handle.equality)
        self.data.eq_active[handle.equality] = 1
        return distance

    def release(self, name: str) -> None:
        """Open grasp ``name``: the object moves by physics alone from the next step on.

        Refused (:class:`InvalidInputError`) before a reset and when the grasp is open; an
        unknown name raises :class:`UnknownNameError` listing the scene's grasps.
        """
        handle = lookup(self._grasps, name, self.scene.name)
        if not self._ready:
            raise InvalidInputError("reset(position) must be called before release(name)")
        if not self.data.eq_active[handle.equality]:
            raise InvalidInputError(f"grasp {name!r} is open already")
        self.data.eq_active[handle.equality] = 0

    def object_pose(self, name: str) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Position (m) and orientation (w, x, y, z) of the free object ``name`` now."""
        joint = free_joint_of(self.model, name)
        return object_pose(self.data, int(self.model.jnt_bodyid[joint]))

    def place_object(self, name: str, position: ArrayLike,
                     quaternion: ArrayLike | None = None) -> None:
        """Put the free object ``name`` at ``position`` (3,), m, with ``quaternion`` (w, x, y,
        z; default: its orientation now), at rest. Refused while a grasp holds it (release
        it first); reset puts it back at its scene pose."""
        joint = free_joint_of(self.model, name)
        holding = [n for n, h in self._grasps.items()
                   if h.grasp.object == name and self.data.eq_active[h.equality]]
        if holding:
            raise InvalidInputError(
                f"object {name!r} is held (grasp {holding[0]!r}); release it before placing it")
        place_free_body(self.model, self.data, joint, position, quaternion)

    def wrist_wrenches(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """External force (N) and torque (N m) on each tool, world frame, tared for its weight."""
        rotations = self.data.site_xmat[self._ft_sites].reshape(-1, 3, 3)
        reading_f = np.einsum("nij,nj->ni", rotations, self._sensors[self._force_adr])
        reading_t = np.einsum("nij,nj->ni", rotations, self._sensors[self._torque_adr])
        levers = np.einsum("nij,nj->ni", rotations, self._tool_com)
        # The sensor reads what the flange exerts on the tool, which balances the tool's weight
        # and the external load: external = -(reading + weight).
        forces = -reading_f - self._tool_weight
        torques = -reading_t - _cross(levers, self._tool_weight)
        return forces, torques

    def joint_limit_margin(self) -> NDArray[np.float64]:
        """Smallest distance of each arm's joints to their limits, rad."""
        q = self.data.qpos[self._arm_qpos]
        return np.min(np.minimum(q - self._joint_low, self._joint_high - q), axis=1)

    @property
    def time(self) -> float:
        """Time since the last reset, s."""
        return self._t

    @property
    def target(self) -> NDArray[np.float64]:
        """Last applied task-space target of each arm (n_agents, 3), m."""
        return self._target.copy()

    @property
    def workspace(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The box commands must stay in, (low, high) in the commanded axes, m."""
        return self._low[self._columns].copy(), self._high[self._columns].copy()

    @property
    def target_rotation(self) -> NDArray[np.float64]:
        """Tool orientation each arm's controller holds (n_agents, 3, 3), world frame."""
        return self._rotations.copy()

    @property
    def n_joints(self) -> int:
        """Joints of each arm (the width of joint targets and joint states)."""
        return int(self._posture.shape[1])

    @property
    def posture(self) -> NDArray[np.float64]:
        """Joint angles each arm's null space is pulled to (n_agents, n_joints), rad."""
        return self._posture.copy()

    def joint_targets(self, positions: ArrayLike,
                      orientations: ArrayLike | None = None) -> NDArray[np.float64]:
        """Joint angles (n_agents, n_joints), rad, within the limits, that put the tools at the
        given pose: differential IK (:func:`solve_ik`, damped least squares) seeded at the
        current posture, so the solution stays on the arm's current branch.

        ``positions`` (n_agents, n_dims), m; ``orientations`` (n_agents, 4), unit quaternions
        (default: the orientations held now). Nothing moves; pass the result as
        ``step(..., joints=...)`` to command the arms' postures in joint space. Raises
        :class:`ConvergenceError` when a pose is out of reach within the joint limits.
        """
        rotations = (self._rotations.copy() if orientations is None
                     else self._target_rotations(orientations))
        targets = self._full_targets(self._check("positions", positions, rotations))
        scratch = mujoco.MjData(self.model)
        seeds = self.data.qpos[self._arm_qpos]
        return np.array([solve_ik(self.model, scratch, arm, target, rotation, seed)
                         for arm, target, rotation, seed in zip(
                             self.arms, targets, rotations, seeds, strict=True)])

    def full_position(self, partial: ArrayLike) -> NDArray[np.float64]:
        """Complete an (n_agents, n_dims) position with the home coordinates (n_agents, 3)."""
        return self._full_targets(self._check("position", partial))

    def check_command(self, command: ArrayLike, name: str = "command",
                      orientations: ArrayLike | None = None,
                      joints: ArrayLike | None = None) -> NDArray[np.float64]:
        """Validate a command (shape, finite, inside the workspace and reach, the latter with
        the tools at ``orientations`` if given; ``joints`` within the limits) without moving."""
        rotations = None if orientations is None else self._target_rotations(orientations)
        if joints is not None:
            self._check_joints(joints)
        return self._check(name, command, rotations)

    # -- internals -----------------------------------------------------------------------------
    def _target_rotations(self, orientations: ArrayLike | None) -> NDArray[np.float64]:
        """Rotation matrices (n_agents, 3, 3) of unit quaternions; the arms' own if None."""
        if orientations is None:
            return self.scene.rotations()
        quats = check_array("orientations", orientations, shape=(self.n_agents, 4))
        norms = np.linalg.norm(quats, axis=1)
        if np.any(np.abs(norms - 1.0) > _UNIT_TOLERANCE):
            arm = int(np.argmax(np.abs(norms - 1.0)))
            raise InvalidInputError(
                f"orientations for arm {self._arm_name(arm)} must be a unit quaternion (qw, qx, "
                f"qy, qz), got "
                f"norm {norms[arm]:.4g}")
        rotations = np.empty((self.n_agents, 9))
        for i, quat in enumerate(quats / norms[:, None]):
            mujoco.mju_quat2Mat(rotations[i], quat)
        return rotations.reshape(-1, 3, 3)

    def _arm_name(self, index: int) -> str:
        return repr(self.scene.arms[index].name)

    def _set_rotations(self, rotations: NDArray[np.float64]) -> None:
        self._rotations[:] = rotations  # in place: the control arguments hold this array
        for i in range(self.n_agents):
            mujoco.mju_mat2Quat(self._target_quaternions[i], rotations[i].ravel())

    def _check_joints(self, joints: ArrayLike) -> NDArray[np.float64]:
        q = check_array("joints", joints, shape=(self.n_agents, self.n_joints))
        outside = (q < self._joint_low) | (q > self._joint_high)
        if np.any(outside):
            arm, joint = (int(k) for k in np.argwhere(outside)[0])
            raise InvalidInputError(
                f"joints for arm {self._arm_name(arm)} joint "
                f"{self.model.joint(int(self.arms[arm].joints[joint])).name!r} must be within its "
                "limits "
                f"[{self._joint_low[arm, joint]:.4g}, {self._joint_high[arm, joint]:.4g}] rad, "
                f"got {q[arm, joint]:.4g}")
        return q

    def _check(self, name: str, value: ArrayLike,
               rotations: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
        array = check_array(name, value, shape=(self.n_agents, self.n_dims))
        full = self._full_targets(array)
        outside = np.any((full < self._low) | (full > self._high), axis=1)
        if np.any(outside):
            arm = int(np.argmax(outside))
            raise InvalidInputError(
                f"{name} for arm {self._arm_name(arm)} is outside the {self.scene.name} workspace "
                f"[{self._low.tolist()}, {self._high.tolist()}] m, got "
                f"{np.round(full[arm], 4).tolist()}"
            )
        self._check_reach(name, full, self._rotations if rotations is None else rotations)
        return array

    def _check_reach(self, name: str, full: NDArray[np.float64],
                     rotations: NDArray[np.float64]) -> None:
        wrists = full + np.einsum("nij,nj->ni", rotations, self._ee_to_wrist)
        distances = np.linalg.norm(wrists - self._shoulders, axis=1)
        for i, distance in enumerate(distances):
            if distance > self._reach[i] - _REACH_MARGIN_M:
                raise InvalidInputError(
                    f"{name} for arm {self._arm_name(i)} is out of the arm's reach (wrist "
                    f"{distance:.3f} m from "
                    f"the shoulder, at most {self._reach[i] - _REACH_MARGIN_M:.2f} m), got "
                    f"{np.round(full[i], 4).tolist()}"
                )

    def _arm_geometry(self) -> tuple[NDArray[np.float64], NDArray[np.float64],
                                     NDArray[np.float64]]:
        """Each arm's shoulder (its second joint), reach from there to its last joint (the sum
        of the links between, an upper bound), and the last joint seen from the tool tip in the
        tool frame, all at the zero posture."""
        mujoco.mj_kinematics(self.model, self.data)
        shoulders, reaches, offsets = [], [], []
        for arm in self.arms:
            anchors = self.data.xanchor[arm.joints]
            shoulder = min(1, len(anchors) - 1)
            shoulders.append(anchors[shoulder])
            reaches.append(np.sum(np.linalg.norm(np.diff(anchors[shoulder:], axis=0), axis=1)))
            tool = self.data.site_xmat[arm.site].reshape(3, 3)
            offsets.append(tool.T @ (anchors[-1] - self.data.site_xpos[arm.site]))
        return np.array(shoulders), np.array(reaches), np.array(offsets)

    def _full_targets(self, partial: NDArray[np.float64]) -> NDArray[np.float64]:
        full = self._home.copy()
        full[:, self._columns] = partial
        return full

    def _physics_step(self, targets: NDArray[np.float64], velocity: NDArray[np.float64]) -> None:
        """One 0.5 ms physics step: positions and forces first, then control, then integrate."""
        model, data = self.model, self.data
        mujoco.mj_step1(model, data)
        control_all_arms(*self._control_args, targets, velocity, *self._control_tail)
        if self.person is not None:
            self.person.apply(model, data, self._t + float(data.time))
        mujoco.mj_step2(model, data)
        sensors = self._sensors
        sensors += self._sensor_alpha * (data.sensordata - sensors)

    def _seat_held_object(self) -> None:
        """Put each object of a closed grasp in the tools that hold it and set the welds to
        its pose (open grasps leave their objects at their scene poses)."""
        closed = self.scene.closed_grasps
        if not closed:
            return
        tips = {arm.prefix: self.data.site_xpos[arm.site].copy() for arm in self.arms}
        for name in dict.fromkeys(g.object for g in closed):
            grasps = [g for g in closed if g.object == name]
            obj = self.model.body(name).id
            points = np.array([tips[f"{g.arm}/"] for g in grasps])
            offsets = np.array([self.model.site_pos[self.model.site(g.site).id]
                                for g in grasps])
            adr = self.model.jnt_qposadr[self.model.body_jntadr[obj]]
            quat = self.model.qpos0[adr + 3:adr + 7]  # the object keeps its scene orientation
            rotation = np.empty(9)
            mujoco.mju_quat2Mat(rotation, quat)
            centre = rotation.reshape(3, 3) @ offsets.mean(axis=0)
            self.data.qpos[adr:adr + 3] = points.mean(axis=0) - centre
            self.data.qpos[adr + 3:adr + 7] = quat
        mujoco.mj_forward(self.model, self.data)
        for grasp in closed:
            set_weld_relpose(self.model, self.data, self._grasps[grasp.weld].equality)
        mujoco.mj_forward(self.model, self.data)

    def _object_state(self) -> dict[str, Any]:
        if not self.scene.grips:
            return {}
        obj = int(self.model.eq_obj2id[self.model.equality(self.scene.grips[0]).id])
        state: dict[str, Any] = {
            "object_name": self.model.body(obj).name,
            "object_position": self.data.xpos[obj].copy(),
            "object_orientation": self.data.xquat[obj].copy(),
        }
        if self.person is not None:
            state["person_force"] = self.person.last_force.copy()
        return state


def _cross(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    """Row-wise cross products of (n, 3) arrays (np.cross is slow for small arrays)."""
    return np.stack((a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1],
                     a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2],
                     a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]), axis=1)


def _png(image: NDArray[np.uint8]) -> bytes:
    """The PNG file of an RGB image (height, width, 3): one IDAT, no filtering."""
    height, width, _ = image.shape
    rows = b"".join(b"\x00" + image[y].tobytes() for y in range(height))

    def chunk(kind: bytes, body: bytes) -> bytes:
        return (struct.pack(">I", len(body)) + kind + body
                + struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF))

    header = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header)
            + chunk(b"IDAT", zlib.compress(rows, 6)) + chunk(b"IEND", b""))


def _seed(arm: str, seed: tuple[float, ...], n_joints: int) -> NDArray[np.float64]:
    if len(seed) != n_joints:
        raise InvalidInputError(
            f"arm {arm!r} ik_seed must have one angle per joint ({n_joints}), got {len(seed)}")
    return np.array(seed, dtype=np.float64)


def _check_axes(axes: Any) -> str:
    if (not isinstance(axes, str) or not axes or len(set(axes)) != len(axes)
            or any(a not in _AXES for a in axes) or "".join(sorted(axes)) != axes):
        raise InvalidInputError(
            f"axes must be a non-empty subset of 'xyz' in order (e.g. 'z', 'xy'), got {axes!r}"
        )
    return axes

"""Task-space control of one arm: Cartesian impedance with gravity compensation, and IK.

The controller is the Cartesian impedance law the KUKA LWR runs in its own Cartesian-impedance
mode (and that the papers' FRI setup used):

    tau = J^T [K_t (p_d - p) + D_t (v_d - v);  K_r e_R - D_r w] + bias(q, qd) + N (posture)

with ``bias`` the model's gravity and Coriolis torques, ``e_R`` the orientation error and ``N``
a null-space projector that keeps the elbow near its starting posture. It was chosen over
differential IK + joint impedance because it is passive at the contact (the arm behaves as a
spring-damper around the command), so contact and rigid two-arm coupling stay stable, and the
contact force is set directly by the stiffness, as on the real arm.

Inverse kinematics (placing the arms on reset) is in ``_ik.py``.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numba
import numpy as np
from numpy.typing import NDArray

from ...validation import check_positive

__all__ = ["ArmHandles", "ArmLayout", "ImpedanceGains", "arm_jacobian", "cartesian_impedance",
           "control_all_arms", "null_space_projector", "orientation_error",
           "stabilising_armature"]


@dataclass(frozen=True)
class ImpedanceGains:
    """Gains of the Cartesian impedance controller.

    Attributes
    ----------
    stiffness : float
        Translational stiffness, N/m (the LWR allows up to 5000).
    damping : float
        Translational damping, N s/m.
    rot_stiffness : float
        Rotational stiffness, N m/rad (the LWR allows up to 300).
    rot_damping : float
        Rotational damping, N m s/rad.
    null_stiffness : float
        Posture stiffness in the null space, N m/rad.
    null_damping : float
        Joint damping in the null space, N m s/rad.
    """

    stiffness: float = 2000.0
    damping: float = 90.0
    rot_stiffness: float = 150.0
    rot_damping: float = 4.0
    null_stiffness: float = 4.0
    null_damping: float = 0.8

    def __post_init__(self) -> None:
        for name in ("stiffness", "damping", "rot_stiffness", "rot_damping",
                     "null_stiffness", "null_damping"):
            check_positive(f"gains.{name}", getattr(self, name))

    @property
    def vector(self) -> NDArray[np.float64]:
        """The gains as an array, in field order."""
        return np.array([self.stiffness, self.damping, self.rot_stiffness, self.rot_damping,
                         self.null_stiffness, self.null_damping])


@dataclass(frozen=True)
class ArmHandles:
    """Indices of one arm inside a compiled model.

    Attributes
    ----------
    prefix : str
        Name prefix of the arm's elements (``"left/"``).
    joints : ndarray of int
        Ids of the arm's n hinges, base first.
    site : int
        Id of the end-effector site.
    ft_site : int
        Id of the force/torque sensor site.
    qpos : ndarray of int
        Addresses of the n joint angles in ``qpos``.
    dofs : ndarray of int
        Addresses of the n joint velocities in ``qvel``.
    actuators : ndarray of int
        Ids of the n joint motors.
    force_adr, torque_adr : int
        Addresses of the F/T sensor readings in ``sensordata``.
    tool_weight : ndarray, shape (3,)
        Weight of everything below the sensor, N (world frame), subtracted as a real F/T
        sensor is tared.
    tool_com : ndarray, shape (3,)
        Centre of mass of everything below the sensor, in the sensor frame, m.
    torque_limit : ndarray, shape (n,)
        Motor torque limits, N m.
    joint_low, joint_high : ndarray, shape (n,)
        Joint limits, rad (infinite for an unlimited joint).
    keyframes : ndarray, shape (k, n)
        The arm's joint angles in each keyframe of its model, rad (IK starts).
    """

    prefix: str
    joints: NDArray[np.intp]
    site: int
    ft_site: int
    qpos: NDArray[np.intp]
    dofs: NDArray[np.intp]
    actuators: NDArray[np.intp]
    force_adr: int
    torque_adr: int
    tool_weight: NDArray[np.float64]
    tool_com: NDArray[np.float64]
    torque_limit: NDArray[np.float64]
    joint_low: NDArray[np.float64]
    joint_high: NDArray[np.float64]
    keyframes: NDArray[np.float64]

    @classmethod
    def find(cls, model: mujoco.MjModel, layout: ArmLayout) -> ArmHandles:
        """Look up the arm described by ``layout`` in ``model``."""
        joints = [model.joint(name) for name in layout.joints]
        actuators = [model.actuator(name).id for name in layout.actuators]
        ft_site = model.site(layout.ft_site).id
        tool = int(model.site_bodyid[ft_site])
        mass = float(model.body_subtreemass[tool])
        return cls(
            prefix=layout.prefix,
            joints=np.array([j.id for j in joints]),
            site=model.site(layout.site).id,
            ft_site=ft_site,
            qpos=np.array([int(j.qposadr[0]) for j in joints]),
            dofs=np.array([int(j.dofadr[0]) for j in joints]),
            actuators=np.array(actuators),
            force_adr=int(model.sensor(layout.force_sensor).adr[0]),
            torque_adr=int(model.sensor(layout.torque_sensor).adr[0]),
            tool_weight=mass * np.asarray(model.opt.gravity, dtype=np.float64),
            tool_com=_tool_com(model, tool, ft_site),
            torque_limit=np.array([model.actuator_ctrlrange[a, 1] for a in actuators]),
            joint_low=np.array([j.range[0] if model.jnt_limited[j.id] else -np.inf
                                for j in joints]),
            joint_high=np.array([j.range[1] if model.jnt_limited[j.id] else np.inf
                                 for j in joints]),
            keyframes=np.array(layout.keyframes, dtype=np.float64).reshape(-1, len(joints)),
        )


@dataclass(frozen=True)
class ArmLayout:
    """Names, in a composed model, of what the controller needs of one arm.

    Attributes
    ----------
    prefix : str
        Name prefix of the arm's elements (``"left/"``).
    joints, actuators : tuple of str
        The hinges from the base to the end effector, base first, and their motors.
    site : str
        End-effector site.
    ft_site, force_sensor, torque_sensor : str
        Site of the wrist F/T sensor and its force and torque sensors.
    tool_body : str
        Body of the end effector (what grasps weld to objects).
    keyframes : tuple of tuple of float
        The arm's joint angles in each keyframe of its own model, rad.
    wrist_bodies : tuple of str
        The bodies moved by the arm's last three joints (wrist, flange, gripper): an object
        the arm holds never collides with them.
    """

    prefix: str
    joints: tuple[str, ...]
    actuators: tuple[str, ...]
    site: str
    ft_site: str
    force_sensor: str
    torque_sensor: str
    tool_body: str
    keyframes: tuple[tuple[float, ...], ...] = ()
    wrist_bodies: tuple[str, ...] = ()


def _tool_com(model: mujoco.MjModel, tool_body: int, ft_site: int) -> NDArray[np.float64]:
    """Centre of mass of the subtree below the sensor, in the sensor frame, m."""
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    com_world = data.subtree_com[tool_body]
    rotation = data.site_xmat[ft_site].reshape(3, 3)
    return rotation.T @ (com_world - data.site_xpos[ft_site])


def orientation_error(target: NDArray[np.float64], current: NDArray[np.float64]
                      ) -> NDArray[np.float64]:
    """Rotation vector (rad, world frame) that turns ``current`` into ``target`` (3x3 each)."""
    return _rotation_vector(np.ascontiguousarray(target @ current.T))


@numba.njit(cache=True)
def _rotation_vector(error: NDArray[np.float64]) -> NDArray[np.float64]:
    """The axis-angle vector of a rotation matrix (log map), rad."""
    cos_angle = min(1.0, max(-1.0, 0.5 * (error[0, 0] + error[1, 1] + error[2, 2] - 1.0)))
    angle = np.arccos(cos_angle)
    axis = np.array([error[2, 1] - error[1, 2], error[0, 2] - error[2, 0],
                     error[1, 0] - error[0, 1]])
    if angle < 1e-9:
        return 0.5 * axis
    if angle > np.pi - 1e-6:  # half turn: axis from the symmetric part
        k = np.argmax(np.array([error[0, 0], error[1, 1], error[2, 2]]))
        column = 0.5 * (error[:, k] + np.eye(3)[:, k])
        return angle * column / np.linalg.norm(column)
    return angle * axis / (2.0 * np.sin(angle))


@numba.njit(cache=True)
def _impedance_torque(
    jacp: NDArray[np.float64], jacr: NDArray[np.float64], dofs: NDArray[np.intp],
    qpos_adr: NDArray[np.intp], qpos: NDArray[np.float64], qvel: NDArray[np.float64],
    bias: NDArray[np.float64], position: NDArray[np.float64], xmat: NDArray[np.float64],
    target: NDArray[np.float64], target_velocity: NDArray[np.float64],
    target_rotation: NDArray[np.float64], posture: NDArray[np.float64],
    projector: NDArray[np.float64], gains: NDArray[np.float64], limit: NDArray[np.float64],
) -> NDArray[np.float64]:
    n = dofs.shape[0]
    jac = np.empty((6, n))
    qd = np.empty(n)
    q = np.empty(n)
    tau_bias = np.empty(n)
    for j in range(n):
        jac[:3, j] = jacp[:, dofs[j]]
        jac[3:, j] = jacr[:, dofs[j]]
        qd[j] = qvel[dofs[j]]
        q[j] = qpos[qpos_adr[j]]
        tau_bias[j] = bias[dofs[j]]
    twist = jac @ qd
    rotation = xmat.reshape(3, 3)
    wrench = np.empty(6)
    wrench[:3] = gains[0] * (target - position) + gains[1] * (target_velocity - twist[:3])
    wrench[3:] = (gains[2] * _rotation_vector(target_rotation @ rotation.T)
                  - gains[3] * twist[3:])
    tau_posture = -gains[4] * (q - posture) - gains[5] * qd
    tau = jac.T @ wrench + projector @ tau_posture + tau_bias
    return np.minimum(np.maximum(tau, -limit), limit)


@numba.njit(cache=True)
def _hinge_jacobian(anchors: NDArray[np.float64], axes: NDArray[np.float64],
                    point: NDArray[np.float64]) -> NDArray[np.float64]:
    """Tool Jacobian (6, n) of a serial chain of hinges from their world anchors and axes."""
    jac = np.empty((6, anchors.shape[0]))
    for j in range(anchors.shape[0]):
        axis = axes[j]
        lever = point - anchors[j]
        jac[0, j] = axis[1] * lever[2] - axis[2] * lever[1]
        jac[1, j] = axis[2] * lever[0] - axis[0] * lever[2]
        jac[2, j] = axis[0] * lever[1] - axis[1] * lever[0]
        jac[3:, j] = axis
    return jac


@numba.njit(cache=True)
def control_all_arms(
    joints: NDArray[np.intp], dofs: NDArray[np.intp], qpos_adr: NDArray[np.intp],
    sites: NDArray[np.intp], actuators: NDArray[np.intp],
    xanchor: NDArray[np.float64], xaxis: NDArray[np.float64], qpos: NDArray[np.float64],
    qvel: NDArray[np.float64], bias: NDArray[np.float64], site_xpos: NDArray[np.float64],
    site_xmat: NDArray[np.float64], targets: NDArray[np.float64],
    velocities: NDArray[np.float64], target_rotations: NDArray[np.float64],
    postures: NDArray[np.float64], gains: NDArray[np.float64], limits: NDArray[np.float64],
    ctrl: NDArray[np.float64],
) -> None:
    """Cartesian impedance torques of every arm, written into ``ctrl`` (one physics step).

    Same law as :func:`cartesian_impedance`, with the Jacobian built from the joints' world
    anchors and axes (MuJoCo's ``xanchor``/``xaxis``) and a damped null-space projector.
    Index arrays are (n_arms, n_joints); ``target_rotations`` is (n_arms, 3, 3) and ``gains``
    (n_arms, 6), one per arm.
    """
    n = joints.shape[1]
    for i in range(joints.shape[0]):
        jac = _hinge_jacobian(xanchor[joints[i]], xaxis[joints[i]], site_xpos[sites[i]])
        gram = jac @ jac.T + 1e-6 * np.eye(6)
        projector = np.eye(n) - jac.T @ np.linalg.solve(gram, jac)
        qd = np.empty(n)
        q = np.empty(n)
        tau_bias = np.empty(n)
        for j in range(n):
            qd[j] = qvel[dofs[i, j]]
            q[j] = qpos[qpos_adr[i, j]]
            tau_bias[j] = bias[dofs[i, j]]
        twist = jac @ qd
        rotation = site_xmat[sites[i]].reshape(3, 3)
        wrench = np.empty(6)
        g = gains[i]
        wrench[:3] = (g[0] * (targets[i] - site_xpos[sites[i]])
                      + g[1] * (velocities[i] - twist[:3]))
        wrench[3:] = (g[2] * _rotation_vector(target_rotations[i] @ rotation.T)
                      - g[3] * twist[3:])
        tau_posture = -g[4] * (q - postures[i]) - g[5] * qd
        tau = jac.T @ wrench + projector @ tau_posture + tau_bias
        for j in range(n):
            ctrl[actuators[i, j]] = min(max(tau[j], -limits[i, j]), limits[i, j])


def null_space_projector(jac: NDArray[np.float64]) -> NDArray[np.float64]:
    """Projector (n, n) of joint torques into the null space of the task Jacobian (6, n)."""
    gram = jac @ jac.T + 1e-6 * np.eye(jac.shape[0])  # damped: safe near singularities
    return np.eye(jac.shape[1]) - jac.T @ np.linalg.solve(gram, jac)


def arm_jacobian(model: mujoco.MjModel, data: mujoco.MjData, arm: ArmHandles,
                 jacp: NDArray[np.float64], jacr: NDArray[np.float64]) -> NDArray[np.float64]:
    """The arm's (6, n) tool Jacobian (translation rows first); fills ``jacp``, ``jacr``."""
    mujoco.mj_jacSite(model, data, jacp, jacr, arm.site)
    return np.vstack((jacp[:, arm.dofs], jacr[:, arm.dofs]))


def cartesian_impedance(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    arm: ArmHandles,
    gains: ImpedanceGains,
    target: NDArray[np.float64],
    target_velocity: NDArray[np.float64],
    target_rotation: NDArray[np.float64],
    posture: NDArray[np.float64],
    jacp: NDArray[np.float64],
    jacr: NDArray[np.float64],
    projector: NDArray[np.float64] | None = None,
) -> NDArray[np.float64]:
    """Motor torques (n,), N m, clipped to the motor limits, that pull the tool to ``target``.

    ``jacp`` and ``jacr`` are (3, nv) work buffers. ``projector`` (n, n) may be passed in
    when the caller refreshes it less often than every physics step (it changes slowly).
    """
    mujoco.mj_jacSite(model, data, jacp, jacr, arm.site)
    if projector is None:
        projector = null_space_projector(np.vstack((jacp[:, arm.dofs], jacr[:, arm.dofs])))
    return _impedance_torque(
        jacp, jacr, arm.dofs, arm.qpos, data.qpos, data.qvel, data.qfrc_bias,
        data.site_xpos[arm.site], data.site_xmat[arm.site], target, target_velocity,
        target_rotation, posture, projector, gains.vector, arm.torque_limit)


_DAMPING_STEP_RATIO = 0.5  # largest (controller damping x physics step / joint inertia) allowed


def stabilising_armature(model: mujoco.MjModel, arm: ArmHandles,
                         gains: ImpedanceGains) -> NDArray[np.float64]:
    """Rotor inertia (n,), kg m^2, that joints without one need for the controller's damping to
    stay stable at the physics step; zero for joints whose model gives an armature.

    The controller damps each joint explicitly, at most ``D_r + D_t l^2 + D_null`` N m s/rad
    with ``l`` the joint's longest lever to the tool (the sum of the links beyond it, an upper
    bound); a light wrist link with no rotor inertia (URDFs have none) then overshoots every
    physics step and the arm shakes itself apart. With this armature the damping removes at
    most half of a joint's velocity per step, as a real joint's reflected motor inertia allows.
    """
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    points = np.vstack((data.xanchor[arm.joints], data.site_xpos[arm.site][None]))
    links = np.linalg.norm(np.diff(points, axis=0), axis=1)
    levers = np.cumsum(links[::-1])[::-1]  # joint j to the tool along the chain, m
    damping = gains.rot_damping + gains.damping * levers**2 + gains.null_damping
    needed = damping * float(model.opt.timestep) / _DAMPING_STEP_RATIO
    return np.where(model.dof_armature[arm.dofs] > 0.0, 0.0, needed)

"""G-fig15-16-pose-physics: G-fig15-16-physics with coupling in all six task-space DOFs.

The setting of :mod:`comotion.experiments._obstacles_physics` (G6, Figs. 15-16: both arms meet
an obstacle, the left arm leads with l_f = 0, ILC learns F_c over the epochs, Q = 0.99, L = 1)
with each arm's skill a :class:`comotion.dmp.CartesianDMP` (the demonstrated vertical paths at
the scene's fixed tool orientation) and the coupling a :class:`CooperativePoseDMP` on the
measured wrench W_1 - W_2 (wrist force and torque, world frame, F_d = 0): the follower's
position answers the force (c = 0.05 m/N, as the position-only experiment) and its tool
orientation the torque (c_rotation). Commands are full tool poses through the robot loop in
protocol version 2 (the MuJoCo server tracks position and orientation). The paper's Fig. 15
plots the stick's yaw and the torque about z; both are reported here, the torque as the sum of
the arms' moments on the stick about its centre (as G-fig15-16-physics) and the follower's wrist
torque about z, with the follower's tool yaw. G-fig15-16-physics stays as the position-only
comparison.

F_d is 0 for the forces (as G-fig15-16-physics) and, for the torques, the difference T_1 - T_2
measured with the stick held still at the start poses for ``settle_s`` (the weight of the stick
twists the two wrists oppositely about the horizontal axis; with F_d = 0 there the follower
would keep turning against gravity). Chosen, not given: c_rotation = 0.05 rad/(N m), 40 RBFs
for F_c in 6 dims, settle_s; the rest as G-fig15-16-physics. Checks (the same as
G-fig15-16-physics): the stick rotates about world z in the last epoch (peak |yaw| at least
2 deg) and the follower's wobble (command minus its 0.5 s moving average, RMS, position part)
in the last epoch is at most a fifth of the first's. The quick form runs 2 epochs of 8 s.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray
from pytransform3d import rotations as pr

from ..coupling import (
    CouplingILC,
    EpochRecord,
    MeasuredForce,
    ObstacleAvoidance,
)
from ..robot import PosePlant
from ..sim.mujoco import MujocoPlant
from . import Check, ExperimentResult, RunContext, register
from ._common_physics import EpochLog, epoch_media, open_plant, run_epoch
from ._g_common import cooperative_pose_learner, imitated_pose_dmp, rms, stick_yaw_deg
from ._obstacles_physics import (
    LEFT_OBSTACLE,
    OBSTACLE_RADIUS,
    RIGHT_OBSTACLE,
    ObstaclePhysicsParams,
    trajectories,
)
from ._params import param
from ._plotting import new_figure


@dataclass(frozen=True)
class PoseObstacleParams:
    """Parameters of G-fig15-16-pose-physics (see the module docstring)."""

    epochs: int = param(7, ge=1, le=1000, unit="epochs")
    duration: float = param(20.0, gt=0.0, le=600.0, unit="s")
    start_z: float = param(0.7, ge=-10.0, le=10.0, unit="m")
    end_z: float = param(1.3, ge=-10.0, le=10.0, unit="m")
    c: float = param(0.05, ge=0.0, le=10.0, unit="m/N")
    c_rotation: float = param(0.05, ge=0.0, le=10.0, unit="rad/(N m)")
    c2: float = param(0.3, ge=0.0, le=1000.0, unit="s")
    q: float = param(0.99, ge=0.0, le=1.0, unit="1")
    l: float = param(1.0, ge=0.0, le=100.0, unit="1")
    avoidance_strength: float = param(30.0, ge=0.0, le=10000.0, unit="1")
    n_basis: int = param(40, ge=1, le=1000, unit="basis functions")
    n_weights: int = param(30, ge=1, le=1000, unit="basis functions")
    settle_s: float = param(0.5, gt=0.0, le=600.0, unit="s")
    realtime: bool = False


def _learner(params: PoseObstacleParams, dt: float, orientations: NDArray[np.float64],
             desired_wrench: NDArray[np.float64]) -> CouplingILC:
    T, left, right = trajectories(_as_obstacle_params(params), dt)
    dmps = [imitated_pose_dmp(T, np.hstack([Y, np.tile(q, (len(T), 1))]), params.n_weights)
            for Y, q in zip((left, right), orientations, strict=True)]
    strength = params.avoidance_strength
    terms = [[ObstacleAvoidance([LEFT_OBSTACLE], strength)],
             [ObstacleAvoidance([RIGHT_OBSTACLE], strength)]]
    return cooperative_pose_learner(dmps, MeasuredForce(2, 6), params,
                                    c_rotation=params.c_rotation, c2=params.c2,
                                    leader_follower=(0.0, 1.0), desired_force=desired_wrench,
                                    extra_terms=terms)


def _as_obstacle_params(params: PoseObstacleParams) -> ObstaclePhysicsParams:
    return ObstaclePhysicsParams(duration=params.duration, start_z=params.start_z,
                                 end_z=params.end_z)


def _torque_note(measured: dict[str, Any]) -> str:
    difference = measured["rms_torque_difference_z_per_epoch_Nm"]
    note = (" The coupling torque is the difference T_1 - T_2: when the stick turns, both wrists"
            " are twisted the same way and that common torque cancels in it (wrist torques about"
            f" z up to {measured['max_abs_leader_wrist_torque_z_per_epoch_Nm'][-1]:.3g} N m"
            " (leader) and"
            f" {measured['max_abs_follower_wrist_torque_z_per_epoch_Nm'][-1]:.3g} N m"
            " (follower) in the last epoch; RMS of the difference about z"
            f" {difference[0]:.3g} N m in epoch 1, {difference[-1]:.3g} N m in the last).")
    if len(difference) > 1 and difference[-1] > difference[0]:
        note += (" The torque difference grows over the epochs: the rotational part of the"
                 " learned coupling does not settle within the epochs run.")
    return note


def _start_poses(params: PoseObstacleParams, dt: float,
                 orientations: NDArray[np.float64]) -> NDArray[np.float64]:
    _, left, right = trajectories(_as_obstacle_params(params), dt)
    return np.hstack([np.array([left[0], right[0]]), orientations])


def _static_wrench(plant: MujocoPlant, poses: NDArray[np.float64],
                   settle_s: float) -> NDArray[np.float64]:
    """W_1 - W_2 with the stick held still at ``poses`` for ``settle_s``: (0, 0, 0, torque).

    The stick's weight gives the two wrists opposite torques about the horizontal axis (their
    levers to its centre point opposite ways), so the torque difference at rest is twice the
    weight's moment, not 0; F_d takes it as the reference (the forces keep F_d = 0, as in
    G-fig15-16-physics: the weight splits equally and cancels in F_1 - F_2).
    """
    m = plant.reset(poses[:, :3], orientations=poses[:, 3:])
    for _ in range(max(1, int(round(settle_s / plant.dt)))):
        m = plant.step(poses[:, :3], orientations=poses[:, 3:])
    torque = np.asarray(m.extra["torque_3d"])
    return np.concatenate([np.zeros(3), torque[0] - torque[1]])


def _turn_about_z_deg(quaternions: NDArray[np.float64], start: NDArray[np.float64]
                      ) -> NDArray[np.float64]:
    """Rotation about world z (deg) of each orientation relative to ``start``: the z component
    of the rotation vector of q q_start^-1 (no Euler angles: the tool points along x, where
    z-y-x angles are singular)."""
    inverse = pr.q_conj(start)
    return np.degrees([pr.compact_axis_angle_from_quaternion(
        pr.concatenate_quaternions(q, inverse))[2] for q in quaternions])


def _stick_torque_z(record: EpochRecord) -> NDArray[np.float64]:
    """Torque about world z the arms exert on the stick about its centre, N m, per sample."""
    position = record.position[..., :3]
    force = -record.force[..., :3]  # the arms push on the stick with minus what they feel
    lever = position - position.mean(axis=1, keepdims=True)
    moment = lever[..., 0] * force[..., 1] - lever[..., 1] * force[..., 0]
    return moment.sum(axis=1) - record.force[..., 5].sum(axis=1)


def _wobble(record: EpochRecord, window_s: float = 0.5) -> float:
    command = record.command[:, 1, :3]
    n = max(1, int(round(window_s / float(record.t[1] - record.t[0]))))
    kernel = np.ones(n) / n
    smooth = np.column_stack([np.convolve(command[:, k], kernel, mode="same")
                              for k in range(3)])
    inner = slice(n, len(command) - n)
    return rms(np.linalg.norm(command[inner] - smooth[inner], axis=1))


def _clearance(path: NDArray[np.float64], obstacle: tuple[float, float, float]) -> float:
    return float(np.min(np.linalg.norm(path - np.asarray(obstacle), axis=1)) - OBSTACLE_RADIUS)


@register(
    "G-fig15-16-pose-physics",
    title="Two obstacles in full pose: 6-D coupling through the robot loop (protocol v2)",
    source="G6, Figs. 15-16 (G3, G4) with 6-D coupling; MuJoCo obstacles scene",
    params=PoseObstacleParams(),
    quick=replace(PoseObstacleParams(), epochs=2, duration=8.0, avoidance_strength=15.0),
    reported={"rotation": "the stick rotates about world z, no higher-level planner",
              "oscillation": "initial oscillations disappear by the 7th epoch"},
)
def run(params: PoseObstacleParams, ctx: RunContext) -> ExperimentResult:
    plant = MujocoPlant("obstacles")
    orientations = np.array([pr.quaternion_from_matrix(R) for R in plant.target_rotation])
    start = _start_poses(params, plant.dt, orientations)
    desired_wrench = _static_wrench(plant, start, params.settle_s)
    learner = _learner(params, plant.dt, orientations, desired_wrench)
    logs: list[EpochLog] = []
    with open_plant(plant, ctx, realtime=params.realtime, version=2) as (driven, loop):
        pose_plant = PosePlant(driven)
        for epoch in range(params.epochs):
            logs.append(run_epoch(learner, pose_plant))
            ctx.progress(epoch + 1, params.epochs)
    records = [log.record for log in logs]
    stick_yaw = [stick_yaw_deg(r.position[..., :3]) for r in records]
    peak_yaw = [float(np.max(np.abs(y))) for y in stick_yaw]
    wobble = [_wobble(r) for r in records]
    follower_turn = [float(np.max(np.abs(_turn_about_z_deg(r.position[:, 1, 3:],
                                                             orientations[1]))))
                     for r in records]
    measured = {
        "peak_abs_stick_yaw_per_epoch_deg": peak_yaw,
        "peak_abs_follower_tool_yaw_change_per_epoch_deg": follower_turn,
        "follower_wobble_per_epoch_m": wobble,
        "rms_coupling_force_per_epoch_N": [rms(np.linalg.norm(r.coupling_force[:, :3], axis=1))
                                           for r in records],
        "rms_torque_difference_z_per_epoch_Nm": [rms(r.coupling_force[:, 5] - desired_wrench[5])
                                                 for r in records],
        "max_abs_torque_z_per_epoch_Nm": [float(np.max(np.abs(_stick_torque_z(r))))
                                          for r in records],
        "max_abs_leader_wrist_torque_z_per_epoch_Nm": [float(np.max(np.abs(r.force[:, 0, 5])))
                                                       for r in records],
        "max_abs_follower_wrist_torque_z_per_epoch_Nm": [float(np.max(np.abs(r.force[:, 1, 5])))
                                                         for r in records],
        "desired_torque_difference_Nm": desired_wrench[3:].tolist(),
        "leader_clearance_per_epoch_m": [_clearance(r.position[:, 0, :3], LEFT_OBSTACLE)
                                         for r in records],
        "follower_clearance_per_epoch_m": [_clearance(r.position[:, 1, :3], RIGHT_OBSTACLE)
                                           for r in records],
        **loop.summary(),
    }
    checks = [
        Check.at_least("last epoch: peak |stick yaw about z|, deg", peak_yaw[-1], 2.0,
                       reported="the stick rotates about world z"),
        Check.at_most("follower wobble, last / first epoch", wobble[-1] / wobble[0], 0.2,
                      reported="initial oscillations gone by epoch 7"),
    ]
    notes = ("MuJoCo obstacles scene, full tool poses " + (
        "through the UDP robot loop in protocol version 2 (lockstep server)" if loop.network
        else "in-process (--no-network)") + "; coupling in all six DOFs (wrist force and"
        " torque); the right obstacle is modelled 1 cm in +x of the path as in"
        " G-fig15-16-physics.")
    notes += _torque_note(measured)
    for check in checks:
        if not check.holds:
            notes += f" Not met: {check.name} is {check.measured:.3g}."
    media, no_media = epoch_media(lambda: MujocoPlant("obstacles"),
                                  [records[0].command[..., :3], records[-1].command[..., :3]],
                                  [1, len(records)], ctx)
    return ExperimentResult(measured, checks, {"obstacles": _figure(records, stick_yaw)},
                            notes=notes + no_media, media=media)


def _figure(records: list[EpochRecord], stick_yaw: list[NDArray[np.float64]]) -> Any:
    fig, axes = new_figure(3, 1, height_per_row=2.5)
    for i, record in enumerate(records):
        final = i == len(records) - 1
        style = "r-." if final else ("g--" if i == 0 else "b-")
        width = 1.4 if final or i == 0 else 0.4
        label = f"epoch {record.epoch}" if final or i == 0 else None
        for a in range(2):
            axes[0, 0].plot(record.position[:, a, 1], record.position[:, a, 2], style, lw=width)
        axes[1, 0].plot(record.t, stick_yaw[i], style, lw=width, label=label)
        axes[2, 0].plot(record.t, record.coupling_force[:, 5], style, lw=width)
    axes[0, 0].set(xlabel="y [m]", ylabel="z [m]", title="Both arms avoid; 6-D coupling")
    axes[1, 0].set(ylabel="stick yaw [deg]")
    axes[1, 0].legend(fontsize=7)
    axes[2, 0].set(xlabel="t [s]", ylabel="torque z (T_1 - T_2) [N m]")
    return fig

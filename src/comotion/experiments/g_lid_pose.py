"""G-lid-pose: the lid must also be turned to fit; a cooperative full-pose skill removes the yaw.

Full-pose form of the lid task (G-fig10-11; G3, G4 with the 6-D coupling of
:class:`comotion.coupling.CooperativePoseDMP`). Two tools hold a lid 0.4 m apart in y and lower
it (minimum jerk, z 1.0 -> 0.86 m) with the orientation it had in the demonstration, which fits
a box at yaw 0. The box now stands turned by ``box_yaw_deg`` about world z. The leader (agent 1,
l_f = 0: the guide who sees the box) turns its side of the lid to the box's yaw along the descent
(minimum jerk, the same every epoch); the follower (agent 2, l_f = 1) only feels the 6-D virtual
spring through the lid (PoseSpring, k_t = 500 N/m, k_r = 20 N m/rad, desired relative pose the
start one) and learns F_c in all six wrench components by ILC (Q = 0.99, L = 20). The same
epochs are run as a position-only skill (c_rotation = 0) for comparison: its follower never
turns.

This runs on :class:`comotion.sim.ideal.IdealPosePlant` (perfect tracking, no MuJoCo box: the
fit is judged by the follower's yaw, not by contact). The leader turns about its own tool point
(an orientation offset, position unchanged): PoseSpring's desired relative position is in the
world frame, so turning the pair about the lid centre would be read as a position error too.

Chosen, not given: every number above, c = 0.002 m/N, c_rotation = 0.05 rad/(N m), 30 RBFs
for F_c, 20 weights per DMP dimension. Checks (chosen thresholds): in the last epoch the
follower's final yaw is within ``fit_tolerance_deg`` of the box's (the lid "fits"), and the RMS
torque about z on the follower is at most a fifth of the first epoch's.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..coupling import (
    EpochRecord,
    PoseSpring,
    relative_pose,
)
from ..dmp import CartesianDMP
from ..sim.ideal import IdealPosePlant
from . import Check, ExperimentResult, RunContext, register
from ._g_common import (
    cooperative_pose_learner,
    imitated_pose_dmp,
    minimum_jerk,
    rms,
    sample_times,
)
from ._params import param
from ._plotting import new_figure


@dataclass(frozen=True)
class GLidPoseParams:
    """Parameters of G-lid-pose; their meaning and source are in the module docstring."""

    epochs: int = param(10, ge=1, le=1000, unit="epochs")
    duration: float = param(4.0, gt=0.0, le=600.0, unit="s")
    dt: float = param(0.005, gt=0.0, le=0.1, unit="s")
    box_yaw_deg: float = param(8.0, ge=-180.0, le=180.0, unit="deg")
    start_z: float = param(1.0, ge=-10.0, le=10.0, unit="m")
    end_z: float = param(0.86, ge=-10.0, le=10.0, unit="m")
    half_width: float = param(0.2, gt=0.0, le=10.0, unit="m")
    translational_stiffness: float = param(500.0, gt=0.0, le=100000.0, unit="N/m")
    rotational_stiffness: float = param(20.0, gt=0.0, le=10000.0, unit="N m/rad")
    c: float = param(0.002, ge=0.0, le=10.0, unit="m/N")
    c_rotation: float = param(0.05, ge=0.0, le=10.0, unit="rad/(N m)")
    q: float = param(0.99, ge=0.0, le=1.0, unit="1")
    l: float = param(20.0, ge=0.0, le=100.0, unit="1")
    n_basis: int = param(30, ge=1, le=1000, unit="basis functions")
    n_weights: int = param(20, ge=1, le=1000, unit="basis functions")
    fit_tolerance_deg: float = param(0.5, gt=0.0, le=5.0, unit="deg")


def yaw_deg(quaternions: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rotation about world z (deg) of unit quaternions (..., 4) (qw, qx, qy, qz), z-y-x
    Euler angles."""
    w, x, y, z = np.moveaxis(np.asarray(quaternions), -1, 0)
    return np.degrees(np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z)))


class _GuideTurnsLid:
    """The leader's tool turns about world z by ``yaw(t)``, minimum jerk to the box's yaw."""

    def __init__(self, params: GLidPoseParams) -> None:
        self.yaw = np.radians(params.box_yaw_deg)
        self.duration = params.duration

    def __call__(self, t: NDArray[np.float64], epoch: int) -> NDArray[np.float64]:
        offsets = np.zeros((len(t), 2, 6))
        offsets[:, 0, 5] = minimum_jerk(np.concatenate([[0.0], t]), 0.0, self.yaw,
                                        self.duration)[1:]
        return offsets


def _agent(params: GLidPoseParams, y: float) -> CartesianDMP:
    T = sample_times(params.duration, params.dt)
    Y = np.zeros((len(T), 7))
    Y[:, 0] = 0.75
    Y[:, 1] = y
    Y[:, 2] = minimum_jerk(T, params.start_z, params.end_z)
    Y[:, 3] = 1.0
    return imitated_pose_dmp(T, Y, params.n_weights, allow_final_velocity=False)


def _run(params: GLidPoseParams, c_rotation: float) -> list[EpochRecord]:
    leader, follower = _agent(params, params.half_width), _agent(params, -params.half_width)
    spring = PoseSpring(params.translational_stiffness, params.rotational_stiffness,
                        relative_pose(leader.start_y, follower.start_y))
    learner = cooperative_pose_learner([leader, follower], spring, params,
                                       c_rotation=c_rotation, leader_follower=(0.0, 1.0))
    plant = IdealPosePlant(spring, dt=params.dt, offset=_GuideTurnsLid(params))
    return learner.learn(plant, params.epochs)


@register(
    "G-lid-pose",
    title="The lid is also turned to fit: full-pose coupling removes a yaw offset to the box",
    source="G-fig10-11 in full pose (G3, G4; 6-D coupling); ideal pose plant",
    params=GLidPoseParams(),
    quick=replace(GLidPoseParams(), epochs=6, duration=2.0),
    reported={"fit": "the lid is placed on the box (here: also turned to its yaw)",
              "torque": "the coupling torque about z vanishes as F_c is learned"},
)
def run(params: GLidPoseParams, ctx: RunContext) -> ExperimentResult:
    pose_records = _run(params, params.c_rotation)
    ctx.progress(1, 2)
    position_records = _run(params, 0.0)
    ctx.progress(2, 2)
    box = params.box_yaw_deg
    final_error = [float(abs(yaw_deg(r.true_position[-1, 1, 3:]) - box)) for r in pose_records]
    torque = [rms(r.error[:, 5]) for r in pose_records]
    position_only = float(abs(yaw_deg(position_records[-1].true_position[-1, 1, 3:]) - box))
    measured = {
        "follower_final_yaw_error_per_epoch_deg": final_error,
        "rms_torque_z_per_epoch_Nm": torque,
        "position_only_follower_final_yaw_error_last_epoch_deg": position_only,
        "position_only_rms_torque_z_last_epoch_Nm": rms(position_records[-1].error[:, 5]),
        "max_quaternion_norm_deviation": float(max(
            np.abs(np.linalg.norm(r.command[:, :, 3:], axis=2) - 1.0).max()
            for r in pose_records)),
    }
    checks = [
        Check.at_most("last epoch: follower's final yaw error to the box, deg", final_error[-1],
                      params.fit_tolerance_deg, reported="the lid is turned to fit"),
        Check.at_most("RMS torque about z, last / first epoch", torque[-1] / torque[0], 0.2,
                      reported="the coupling torque vanishes as F_c is learned"),
    ]
    notes = ("Ideal pose plant (perfect tracking, the fit judged by the follower's yaw, not by"
             " contact with a MuJoCo box); the leader turns about its own tool point. The"
             f" position-only skill (c_rotation = 0) leaves the follower {position_only:.2f}"
             f" deg off the box's {box:g} deg in the last epoch.")
    for check in checks:
        if not check.holds:
            notes += f" Not met: {check.name} is {check.measured:.3g}."
    figures = {"yaw": _yaw_figure(pose_records, position_records, box),
               "torque": _torque_figure(torque)}
    return ExperimentResult(measured, checks, figures, notes=notes)


def _yaw_figure(pose_records: list[EpochRecord], position_records: list[EpochRecord],
                box: float) -> Any:
    fig, axes = new_figure(1, 1, height_per_row=3.2)
    ax = axes[0, 0]
    first, last = pose_records[0], pose_records[-1]
    ax.plot(last.t, yaw_deg(last.true_position[:, 0, 3:]), "k-.", label="leader (guide)")
    ax.plot(first.t, yaw_deg(first.true_position[:, 1, 3:]), "g--", label="follower, epoch 1")
    ax.plot(last.t, yaw_deg(last.true_position[:, 1, 3:]), "r-",
            label=f"follower, epoch {last.epoch}")
    ax.plot(last.t, yaw_deg(position_records[-1].true_position[:, 1, 3:]), "b:",
            label="follower, position-only skill")
    ax.axhline(box, color="0.5", ls=":", label="box yaw")
    ax.set(xlabel="t [s]", ylabel="tool yaw [deg]")
    ax.legend(fontsize=7)
    return fig


def _torque_figure(torque: list[float]) -> Any:
    fig, axes = new_figure(1, 1, height_per_row=3.0)
    ax = axes[0, 0]
    ax.semilogy(np.arange(1, len(torque) + 1), torque, "o-")
    ax.set(xlabel="epoch", ylabel="RMS torque about z [N m]")
    return fig

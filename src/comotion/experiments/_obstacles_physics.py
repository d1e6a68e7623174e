"""Shared run of G-fig14-physics and G-fig15-16-physics: stick-coupled arms meeting obstacles.

Both arms start with identical vertical trajectories at y = +-0.4 m, x = 0.75 m (the paper's
20 s; the height range 0.7 -> 1.3 m is chosen so that the left arm passes its obstacle at
(0.7, 0.45, 1.0) m half-way). The left arm is the leader (l_f = 0) and runs the obstacle
avoidance term of :class:`comotion.coupling.ObstacleAvoidance`; the right arm follows
(l_f = 1) through the measured stick force F = F_1 - F_2 in all three DOFs (F_d = 0), and
ILC learns F_c over 7 epochs (Q = 0.99, L = 1). In G-fig15-16 the right arm also meets an
obstacle at (0.75, -0.4, 0.9) m, avoided in -x: the obstacle is modelled 1 cm in +x of the
right arm's path (0.76 m), because a point obstacle exactly on a straight path gives the
potential field no sideways gradient at all (the "local minimum" the paper mentions).

Chosen, not given: c = 0.05 m/N, c2 = 0.3 s, avoidance strength 30, 40 RBFs for F_c.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..coupling import (
    CouplingILC,
    LearnedCouplingTerm,
    MeasuredForce,
    ObstacleAvoidance,
)
from ..sim.mujoco import MujocoPlant
from ._common_physics import EpochLog, LoopInfo, epoch_media, open_plant, run_epoch
from ._g_common import cooperative_learner, imitated_dmp, rms, sample_times, stick_yaw_deg
from ._params import param
from ._plotting import new_figure
from ._runner import RunContext

__all__ = ["LEFT_OBSTACLE", "OBSTACLE_RADIUS", "RIGHT_OBSTACLE", "ObstaclePhysicsParams",
           "ObstacleRun", "obstacle_media", "run_obstacle_epochs"]

LEFT_OBSTACLE = (0.7, 0.45, 1.0)
RIGHT_OBSTACLE = (0.76, -0.4, 0.9)  # the paper's (0.75, -0.4, 0.9), 1 cm in +x: see above
OBSTACLE_RADIUS = 0.04

@dataclass(frozen=True)
class ObstaclePhysicsParams:
    """Parameters of G-fig14-physics and G-fig15-16-physics.

    Their meaning and source are in the module docstring.
    """

    epochs: int = param(7, ge=1, le=1000, unit="epochs")
    duration: float = param(20.0, gt=0.0, le=600.0, unit="s")
    start_z: float = param(0.7, ge=-10.0, le=10.0, unit="m")
    end_z: float = param(1.3, ge=-10.0, le=10.0, unit="m")
    c: float = param(0.05, ge=0.0, le=10.0, unit="m/N")
    c2: float = param(0.3, ge=0.0, le=1000.0, unit="s")
    q: float = param(0.99, ge=0.0, le=1.0, unit="1")
    l: float = param(1.0, ge=0.0, le=100.0, unit="1")
    avoidance_strength: float = param(30.0, ge=0.0, le=10000.0, unit="1")
    n_basis: int = param(40, ge=1, le=1000, unit="basis functions")
    n_weights: int = param(30, ge=1, le=1000, unit="basis functions")
    realtime: bool = False


@dataclass(frozen=True)
class ObstacleRun:
    """The epochs of one obstacle experiment and what was measured in them."""

    logs: list[EpochLog]
    loop: LoopInfo
    rms_force: list[float]
    yaw_deg: list[np.ndarray]
    torque_z: list[np.ndarray]
    left_clearance: list[float]
    right_clearance: list[float]


def trajectories(params: ObstaclePhysicsParams, dt: float
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Times and the two original vertical trajectories (n, 3), m."""
    T = sample_times(params.duration, dt)
    z = params.start_z + (params.end_z - params.start_z) * T / T[-1]
    left = np.c_[np.full_like(T, 0.75), np.full_like(T, 0.4), z]
    right = np.c_[np.full_like(T, 0.75), np.full_like(T, -0.4), z]
    return T, left, right


def _learner(params: ObstaclePhysicsParams, dt: float, right_obstacle: bool) -> CouplingILC:
    T, left, right = trajectories(params, dt)
    dmps = [imitated_dmp(T, Y, params.n_weights) for Y in (left, right)]
    strength = params.avoidance_strength
    terms = [[ObstacleAvoidance([LEFT_OBSTACLE], strength)],
             [ObstacleAvoidance([RIGHT_OBSTACLE], strength)] if right_obstacle else []]
    learned = LearnedCouplingTerm(3, params.n_basis, params.duration, dmps[0].alpha_x)
    return cooperative_learner(dmps, MeasuredForce(2, 3), params, learned=learned,
                               leader_follower=(0.0, 1.0), extra_terms=terms)


def run_obstacle_epochs(params: ObstaclePhysicsParams, ctx: RunContext, *,
                        right_obstacle: bool) -> ObstacleRun:
    """Run the epochs against the obstacles scene (UDP loop unless ``ctx.network`` is false)."""
    plant = MujocoPlant("obstacles")
    learner = _learner(params, plant.dt, right_obstacle)
    logs = []
    with open_plant(plant, ctx, realtime=params.realtime) as (driven, loop):
        for epoch in range(params.epochs):
            logs.append(run_epoch(learner, driven, ("torque_3d",)))
            ctx.progress(epoch + 1, params.epochs)
    return ObstacleRun(
        logs=logs,
        loop=loop,
        rms_force=[rms(np.linalg.norm(g.record.coupling_force, axis=1)) for g in logs],
        yaw_deg=[stick_yaw_deg(g.record.position) for g in logs],
        torque_z=[torque_about_z(g) for g in logs],
        left_clearance=[_clearance(g.record.position[:, 0], LEFT_OBSTACLE) for g in logs],
        right_clearance=[_clearance(g.record.position[:, 1], RIGHT_OBSTACLE) for g in logs],
    )


def obstacle_media(result: ObstacleRun, ctx: RunContext) -> tuple[dict[str, bytes], str]:
    """Key frames of the first and last epoch, a video of the last (see ``epoch_media``)."""
    first, last = result.logs[0].record, result.logs[-1].record
    return epoch_media(lambda: MujocoPlant("obstacles"), [first.command, last.command],
                       [1, len(result.logs)], ctx)


def torque_about_z(log: EpochLog) -> np.ndarray:
    """Torque about world z the arms exert on the stick, about its centre, N m, per sample."""
    position = log.record.position
    force = -log.record.force  # the arms push on the stick with minus what they feel
    centre = position.mean(axis=1, keepdims=True)
    lever = position - centre
    moment = lever[..., 0] * force[..., 1] - lever[..., 1] * force[..., 0]
    return moment.sum(axis=1) - log.extra["torque_3d"][:, :, 2].sum(axis=1)


def _clearance(path: np.ndarray, obstacle: tuple[float, float, float]) -> float:
    return float(np.min(np.linalg.norm(path - np.asarray(obstacle), axis=1)) - OBSTACLE_RADIUS)


def oscillation(log: EpochLog, arm: int = 1, window_s: float = 0.5) -> float:
    """RMS of the arm's commanded path minus its 0.5 s moving average (wobble), m."""
    command = log.record.command[:, arm]
    n = max(1, int(round(window_s / float(log.record.t[1] - log.record.t[0]))))
    kernel = np.ones(n) / n
    smooth = np.column_stack([np.convolve(command[:, k], kernel, mode="same")
                              for k in range(3)])
    inner = slice(n, len(command) - n)
    return rms(np.linalg.norm(command[inner] - smooth[inner], axis=1))


def figure(result: ObstacleRun, title: str) -> Any:
    fig, axes = new_figure(3, 1, height_per_row=2.5)
    for i, log in enumerate(result.logs):
        final = i == len(result.logs) - 1
        style = "r-." if final else ("g--" if i == 0 else "b-")
        width = 1.4 if final or i == 0 else 0.4
        label = f"epoch {log.record.epoch}" if final or i == 0 else None
        for a in range(2):
            axes[0, 0].plot(log.record.position[:, a, 1], log.record.position[:, a, 2], style,
                            lw=width)
        axes[1, 0].plot(log.record.t, log.record.coupling_force[:, 1], style, lw=width,
                        label=label)
        axes[2, 0].plot(log.record.t, result.yaw_deg[i], style, lw=width)
    axes[0, 0].set(xlabel="y [m]", ylabel="z [m]", title=title)
    axes[1, 0].set(ylabel="F_y (F_1 - F_2) [N]")
    axes[1, 0].legend(fontsize=7)
    axes[2, 0].set(xlabel="t [s]", ylabel="stick yaw [deg]")
    return fig

"""Helpers shared by the G-fig experiments (no experiment is registered here).

Trajectories are written down as functions of time, sampled at the control period, and
imitated by DMPs (with the final velocity kept: the papers' trajectories end in motion).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from ..coupling import CooperativePoseDMP, CouplingILC, EpochRecord, LearnedCouplingTerm
from ..dmp import DMP, CartesianDMP, minimum_jerk, sample_times
from ._params import param

__all__ = ["CouplingParams", "ObstacleParams", "PoseCouplingParams", "contact_learner",
           "cooperative_learner", "cooperative_pose_learner", "distance_errors", "imitated_dmp",
           "imitated_pose_dmp", "minimum_jerk", "rms", "sample_times", "stick_yaw_deg"]


def imitated_dmp(T: NDArray[np.float64], Y: NDArray[np.float64], n_weights: int,
                 **kwargs: Any) -> DMP:
    """A DMP over ``T[-1]`` s at ``dt = T[1] - T[0]`` imitating ``Y`` (n, n_dims)."""
    Y = np.atleast_2d(Y.T).T if Y.ndim == 1 else Y
    dmp = DMP(Y.shape[1], float(T[-1] - T[0]), float(T[1] - T[0]), n_weights, **kwargs)
    return dmp.imitate(T, Y, allow_final_velocity=True)


def imitated_pose_dmp(T: NDArray[np.float64], poses: NDArray[np.float64], n_weights: int, *,
                      allow_final_velocity: bool = True) -> CartesianDMP:
    """A CartesianDMP over ``T[-1] - T[0]`` s at ``dt = T[1] - T[0]`` imitating ``poses``
    (n, 7): x, y, z (m), qw, qx, qy, qz."""
    dmp = CartesianDMP(float(T[-1] - T[0]), float(T[1] - T[0]), n_weights)
    return dmp.imitate(T, poses, allow_final_velocity=allow_final_velocity)


def distance_errors(record: EpochRecord, desired: Sequence[float]) -> NDArray[np.float64]:
    """|(p_1 - p_2) - d_d| per sample, m, from the true positions."""
    positions = record.true_position
    return np.linalg.norm(positions[:, 0] - positions[:, 1] - np.asarray(desired), axis=1)


class CouplingParams(Protocol):
    """The params every cooperative-skill-plus-ILC set-up reads (G-paper values)."""

    c: float  # velocity-level coupling gain
    c2: float  # acceleration-level coupling gain, s
    q: float  # ILC forgetting factor Q
    l: float  # ILC learning gain L


def cooperative_learner(dmps: Any, coupling: Any, params: CouplingParams, *,
                        learned: Any, **options: Any) -> Any:
    """The G experiments' set-up: a cooperative DMP coupled through ``coupling``, learned by ILC.

    Parameters
    ----------
    dmps : DMP or list of DMP
        The agents' skills.
    coupling : coupling term
        What couples them (a virtual spring, a measured force, ...).
    params : CouplingParams
        Supplies the coupling gains ``c``, ``c2`` (s) and the ILC's ``q`` and ``l``.
    learned : LearnedCouplingTerm
        The coupling term F_c the ILC learns.
    **options
        Further keyword arguments of :class:`~comotion.coupling.CooperativeDMP`
        (``leader_follower``, ``desired_force``, ``extra_terms``, ...).

    Returns
    -------
    CouplingILC
        The learner; ``learner.learn(plant, epochs)`` runs the epochs.
    """
    from ..coupling import CooperativeDMP, CouplingILC

    coupled = CooperativeDMP(dmps, coupling, c=params.c, c2=params.c2, learned=learned,
                             **options)
    return CouplingILC(coupled, q=params.q, l=params.l)


class PoseCouplingParams(Protocol):
    """The params a full-pose cooperative skill plus ILC reads."""

    c: float  # translational coupling gain, m/N
    q: float  # ILC forgetting factor Q
    l: float  # ILC learning gain L
    n_basis: int  # RBFs of F_c
    duration: float  # the epoch (and F_c's phase) length, s


def cooperative_pose_learner(dmps: list[CartesianDMP], coupling: Any,
                             params: PoseCouplingParams, **options: Any) -> CouplingILC:
    """The pose experiments' set-up: a :class:`~comotion.coupling.CooperativePoseDMP` coupled
    through ``coupling`` (a PoseSpring or measured wrenches), its F_c (6 wrench components,
    ``params.n_basis`` RBFs on the first DMP's phase over ``params.duration`` s, zero at
    first) learned by ILC with ``params.q`` and ``params.l``.

    ``**options`` are further keyword arguments of CooperativePoseDMP (``c_rotation``,
    ``c2``, ``leader_follower``, ``desired_force``, ``extra_terms``); ``c`` is ``params.c``.
    """
    learned = LearnedCouplingTerm(6, params.n_basis, params.duration, dmps[0].alpha_x)
    coupled = CooperativePoseDMP(dmps, coupling, c=params.c, learned=learned, **options)
    return CouplingILC(coupled, q=params.q, l=params.l)


def rms(values: NDArray[np.float64]) -> float:
    """Root mean square."""
    return float(np.sqrt(np.mean(np.square(values))))


def contact_learner(params: Any, *, desired_force: float,
                    contact_threshold: float | None) -> tuple[Any, Any]:
    """A 1-D DMP (minimum-jerk ``start`` -> ``goal`` over ``duration``) pressing on a virtual
    surface at ``surface`` (stiffness ``stiffness``), its ILC learner and the ideal plant.

    F_c has its own phase over ``epoch_factor * duration`` with decay ``alpha_fc``.
    """
    from ..coupling import (
        LearnedCouplingTerm,
        MeasuredForce,
        VirtualWall,
    )
    from ..sim.ideal import IdealPlant

    T = sample_times(params.duration, params.dt)
    demo = minimum_jerk(T, params.start, params.goal, params.duration)
    dmp = imitated_dmp(T, demo, params.n_weights)
    epoch = params.epoch_factor * params.duration
    normal = float(np.sign(params.start - params.surface))
    learner = cooperative_learner(
        dmp, MeasuredForce(1, 1, stiffness=params.stiffness), params,
        learned=LearnedCouplingTerm(1, params.n_basis, epoch, params.alpha_fc),
        desired_force=[normal * desired_force], contact_threshold=contact_threshold,
        epoch_time=epoch)
    wall = VirtualWall([params.surface], [normal], params.stiffness)
    return learner, IdealPlant(1, 1, params.dt, walls=[wall])


@dataclass(frozen=True)
class ObstacleParams:
    """Parameters of G-fig14 and G-fig15-16.

    Their meaning and source are in the module docstring.
    """

    epochs: int = param(7, ge=1, le=1000, unit="epochs")
    duration: float = param(20.0, gt=0.0, le=600.0, unit="s")
    dt: float = param(0.005, gt=0.0, le=0.1, unit="s")
    x: float = param(0.7, ge=-10.0, le=10.0, unit="m")
    y: float = param(0.4, ge=-10.0, le=10.0, unit="m")
    z_start: float = param(0.7, ge=-10.0, le=10.0, unit="m")
    z_end: float = param(1.3, ge=-10.0, le=10.0, unit="m")
    leader_obstacle: list[float] = param([0.7, 0.45, 1.0], ge=-10.0, le=10.0, unit="m")
    follower_obstacle: list[float] = param([0.75, -0.4, 0.9], ge=-10.0, le=10.0, unit="m")
    avoidance_strength: float = param(10.0, ge=0.0, le=10000.0, unit="1")
    avoidance_beta: float = param(2.0, ge=0.0, le=100.0, unit="1")
    stick_stiffness: float = param(100.0, gt=0.0, le=100000.0, unit="N/m")
    stick_mode: str = "norm"
    c: float = param(0.5, ge=0.0, le=10.0, unit="m/N")
    c2: float = param(30.0, ge=0.0, le=1000.0, unit="s")
    q: float = param(0.99, ge=0.0, le=1.0, unit="1")
    l: float = param(1.0, ge=0.0, le=100.0, unit="1")
    n_basis: int = param(60, ge=1, le=1000, unit="basis functions")
    n_weights: int = param(30, ge=1, le=1000, unit="basis functions")


def stick_pair(params: ObstacleParams, *, follower_avoids: bool) -> tuple[Any, Any]:
    """Leader (left, y = +y) and follower (right, y = -y) on identical vertical paths, holding
    a stick (a virtual spring link of the plant, measured by both force sensors); the leader
    (l_f = 0) avoids its obstacle by the potential field, the follower (l_f = 1) too if asked.
    Returns the ILC learner and the ideal plant."""
    from ..coupling import (
        LearnedCouplingTerm,
        MeasuredForce,
        ObstacleAvoidance,
        VirtualSpring,
    )
    from ..sim.ideal import IdealPlant

    T = sample_times(params.duration, params.dt)
    z = params.z_start + (params.z_end - params.z_start) * T / params.duration
    paths = [np.c_[np.full_like(T, params.x), np.full_like(T, side * params.y), z]
             for side in (1.0, -1.0)]
    dmps = [imitated_dmp(T, Y, params.n_weights) for Y in paths]

    def avoid(obstacle: list[float]) -> Any:
        return ObstacleAvoidance(obstacle, params.avoidance_strength, params.avoidance_beta)

    extra = [[avoid(params.leader_obstacle)],
             [avoid(params.follower_obstacle)] if follower_avoids else []]
    stick = VirtualSpring(params.stick_stiffness, [0.0, 2.0 * params.y, 0.0],
                          mode=params.stick_mode)
    learner = cooperative_learner(
        dmps, MeasuredForce(2, 3, stiffness=2.0 * params.stick_stiffness), params,
        learned=LearnedCouplingTerm(3, params.n_basis, params.duration, dmps[0].alpha_x),
        leader_follower=(0.0, 1.0), extra_terms=extra)
    return learner, IdealPlant(2, 3, params.dt, link=stick)


def force_norms(record: EpochRecord) -> NDArray[np.float64]:
    """|F| per sample of the coupling force, N."""
    return np.linalg.norm(record.coupling_force, axis=1)


def stick_yaw_deg(position: NDArray[np.float64] | EpochRecord) -> NDArray[np.float64]:
    """Rotation of the stick (p_1 - p_2) about world z from +y, deg, per sample.

    ``position`` is (n, 2, 3) m, or an :class:`EpochRecord` (its true positions are used).
    """
    p = position.true_position if isinstance(position, EpochRecord) else np.asarray(position)
    d = p[:, 0] - p[:, 1]
    return np.degrees(np.arctan2(-d[:, 0], d[:, 1]))


def stick_figure(records: list[EpochRecord], params: ObstacleParams, *, title: str) -> Any:
    """y-z paths of every epoch with the stick every 5 s, and |F| and the stick's yaw."""
    from ._plotting import new_figure

    fig, axes = new_figure(2, 1, height_per_row=3.2)
    top, bottom = axes[:, 0]
    first, last = records[0], records[-1]
    for r in records:
        final = r is last
        for a in range(2):
            top.plot(r.command[:, a, 1], r.command[:, a, 2], color="r" if final else "0.7",
                     ls="-." if final else "-", lw=1.2 if final else 0.6)
    every = int(round(5.0 / params.dt))
    for j in range(0, last.n_samples, every):
        top.plot(last.command[j, :, 1], last.command[j, :, 2], "k-", lw=0.8)
    for a in range(2):
        top.plot(first.command[:, a, 1] * 0 + (1 - 2 * a) * params.y, first.command[:, a, 2],
                 "g--", lw=0.8)
    top.plot(*params.leader_obstacle[1:], "o", color="orange")
    top.set(xlabel="y [m]", ylabel="z [m]", title=title)
    for r in (first, last):
        bottom.plot(r.t, force_norms(r), label=f"|F| epoch {r.epoch}")
        bottom.plot(r.t, stick_yaw_deg(r) / 20.0, ls="--", label=f"yaw/20 [deg] epoch {r.epoch}")
    bottom.set(xlabel="t [s]", ylabel="|F| [N]")
    bottom.legend(fontsize=7)
    return fig

"""Run a saved skill in a MuJoCo scene through the robot loop, epoch by epoch.

:func:`run_skill` starts an in-process :class:`RobotServer` (lockstep, 127.0.0.1) that owns the
scene, drives it from a :class:`UdpPlant` client, and records every control period. A DMP is
followed by the first arm (the others hold their home positions) and repeated each epoch; a
:class:`~comotion.dmp.CartesianDMP` the same in full poses over protocol version 2; a
:class:`~comotion.coupling.CouplingILC` runs its cooperative skill (positions, or poses over
version 2 for a :class:`~comotion.coupling.CooperativePoseDMP`) and learns the coupling term
from every epoch. A DMP or CartesianDMP can first be moved into the scene's workspace: into
another frame (:func:`comotion.dmp.transform`) and to a new start and goal
(:func:`comotion.dmp.retarget`). With a key, the loop's datagrams are authenticated
(HMAC-SHA256) like those of a server on the network.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._errors import InvalidInputError
from ..coupling import CooperativePoseDMP, CouplingILC, EpochRecord
from ..dmp import DMP, CartesianDMP, retarget, transform
from ..validation import check_int, check_number
from ._client import UdpPlant
from ._pose_plant import PosePlant
from ._recorder import SessionRecorder
from ._server import RobotServer

__all__ = ["MAX_TRACKING_ERROR", "EpochSummary", "SkillRun", "moved_skill", "run_skill"]

# The default bound on an epoch's RMS tracking error, m. The built-in scenes' impedance
# controller follows a smooth reach inside the workspace to 1-3 mm RMS; tens of mm mean the
# safety filter clamped the motion (too fast, or braked at the workspace's edge) or the arm
# could not follow it, so the run is not the skill.
MAX_TRACKING_ERROR = 0.01


@dataclass(frozen=True)
class EpochSummary:
    """How one epoch went.

    Attributes
    ----------
    epoch : int
        1 for the first.
    tracking_error_m : float
        RMS over samples of |measured - commanded| tool position (all arms), m.
    force_rms_N : float
        RMS over samples of the measured wrist force magnitude (all arms), N.
    tracking_bound_m : float
        The bound the tracking error was held to, m (:data:`MAX_TRACKING_ERROR` by default).
    """

    epoch: int
    tracking_error_m: float
    force_rms_N: float
    tracking_bound_m: float = MAX_TRACKING_ERROR

    @property
    def tracking_exceeded(self) -> bool:
        """Whether the tracking error is above its bound: the arm did not follow the skill."""
        return self.tracking_error_m > self.tracking_bound_m

    def warning(self) -> str:
        """One line saying that (and by how much) the tracking error exceeds its bound."""
        return (f"epoch {self.epoch}: tracking error {1e3 * self.tracking_error_m:.1f} mm RMS"
                f" exceeds the bound of {1e3 * self.tracking_bound_m:.3g} mm: the arm did not"
                " follow the skill (clamped by the safety limits or the workspace, or out of"
                " reach); move the skill into the workspace (start, goal, frame)")


@dataclass(frozen=True)
class SkillRun:
    """The outcome of :func:`run_skill`.

    Attributes
    ----------
    epochs : list of EpochSummary
    commands : list of ndarray, each (n_samples, n_agents, n_dims)
        What was commanded in each epoch (row 0: the reset position), m.
    records : list of EpochRecord
        The ILC's records (empty for a DMP).
    loop : dict
        Every control period of the robot loop (see :func:`comotion.data.loop_run`).
    axes : str
        The commanded axes.
    server_stats : dict
        The server's counters.
    """

    epochs: list[EpochSummary]
    commands: list[NDArray[np.float64]]
    records: list[EpochRecord]
    loop: dict[str, tuple[NDArray[np.float64], NDArray[np.float64], str]]
    axes: str
    server_stats: dict[str, int]


def _learner_or_dmp(skill: Any) -> tuple[CouplingILC | None, DMP | CartesianDMP | None]:
    if isinstance(skill, Mapping):
        found = [v for v in skill.values() if isinstance(v, (CouplingILC, DMP, CartesianDMP))]
        learners = [v for v in found if isinstance(v, CouplingILC)]
        if learners or len(found) == 1:
            skill = (learners or found)[0]
    if isinstance(skill, CouplingILC):
        return skill, None
    if isinstance(skill, (DMP, CartesianDMP)):
        return None, skill
    raise InvalidInputError(
        f"skill must be a DMP, a CartesianDMP or a CouplingILC (or a bundle holding one), got "
        f"{type(skill).__name__}")


def _default_axes(axes: str | None, n_dims: int, poses: bool) -> str:
    if poses:
        if axes not in (None, "xyz"):
            raise InvalidInputError(f"axes must be 'xyz' for a pose skill, got {axes!r}")
        return "xyz"
    if axes is not None:
        return axes
    if n_dims in (1, 3):
        return "z" if n_dims == 1 else "xyz"
    raise InvalidInputError(f"axes must be given for a skill of {n_dims} dimensions (e.g. 'xy')")


def moved_skill(dmp: DMP | CartesianDMP, *, start: ArrayLike | None = None,
                goal: ArrayLike | None = None, frame: ArrayLike | None = None,
                scaling: str = "shape") -> DMP | CartesianDMP:
    """``dmp`` placed into ``frame`` (:func:`comotion.dmp.transform`), then moved to
    ``start`` and ``goal`` (:func:`comotion.dmp.retarget` with ``scaling``); ``dmp`` itself
    is unchanged."""
    if frame is not None:
        dmp = transform(dmp, frame)
    if start is not None or goal is not None:
        dmp = retarget(dmp, start_y=start, goal_y=goal, scaling=scaling)
    return dmp


def _summary(epoch: int, commands: NDArray[np.float64], positions: NDArray[np.float64],
             forces: NDArray[np.float64], bound: float) -> EpochSummary:
    tracking = np.linalg.norm(positions[..., :3] - commands[..., :3], axis=2)
    force = np.linalg.norm(forces[..., :3], axis=2)
    return EpochSummary(epoch, float(np.sqrt(np.mean(tracking ** 2))),
                        float(np.sqrt(np.mean(force ** 2))), bound)


def _dmp_epoch(plant: Any, commands: NDArray[np.float64]
               ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    measurements = [plant.reset(commands[0])]
    measurements += [plant.step(command) for command in commands[1:]]
    return (np.array([m.position for m in measurements]),
            np.array([m.force for m in measurements]))


def _pose_commands(plant: Any, dmp: CartesianDMP) -> NDArray[np.float64]:
    """Poses (n_samples, n_agents, 7) at the plant's period: the first arm follows the
    CartesianDMP for its execution time, the others hold their home poses."""
    from pytransform3d.rotations import quaternion_from_matrix

    rollout = type(dmp).from_dict(dmp.to_dict())
    rollout.dt_ = plant.dt
    _, poses = rollout.open_loop()
    home = np.array(plant.scene.home, dtype=np.float64)
    orientations = np.array([quaternion_from_matrix(R) for R in plant.target_rotation])
    commands = np.repeat(np.hstack([home, orientations])[None], len(poses), axis=0)
    commands[:, 0] = poses
    return commands


def _ilc_epoch(learner: CouplingILC, plant: Any) -> EpochRecord:
    measurement = plant.reset(learner.begin_epoch())
    while not learner.epoch_done:
        measurement = plant.step(learner.step(measurement))
    return learner.finish_epoch(measurement)


def run_skill(
    skill: Any,
    scene: str | os.PathLike[str],
    *,
    epochs: int = 1,
    axes: str | None = None,
    package_paths: Sequence[str | os.PathLike[str]] = (),
    on_epoch: Callable[[EpochSummary], None] | None = None,
    start: ArrayLike | None = None,
    goal: ArrayLike | None = None,
    frame: ArrayLike | None = None,
    scaling: str = "shape",
    max_tracking_error: float = MAX_TRACKING_ERROR,
    key: bytes | None = None,
) -> SkillRun:
    """Run ``skill`` for ``epochs`` epochs in ``scene`` through the UDP robot loop (lockstep).

    Parameters
    ----------
    skill : DMP, CartesianDMP, CouplingILC or mapping
        What :func:`comotion.io.load_skill` returned: a DMP (the first arm follows it for its
        ``execution_time_``), a CartesianDMP (the same in full poses, protocol version 2), a
        CouplingILC (its cooperative skill runs on all arms and learns the coupling; a
        CooperativePoseDMP's over version 2), or a bundle holding one of them.
    scene : str or path-like
        Built-in scene name or scene ``.toml`` file.
    epochs : int
        Epochs to run, 1 .. 1000.
    axes : str, optional
        Commanded axes (default "z" for a 1-D skill, "xyz" for a 3-D one and for poses).
    package_paths : sequence of path-like
        Folders ``package://`` URIs of a scene file are resolved against.
    on_epoch : callable, optional
        Called with each epoch's :class:`EpochSummary` as soon as it is done.
    start, goal : array-like, optional
        A new start and goal of a DMP or CartesianDMP (positions, or poses), applied after
        ``frame``: :func:`comotion.dmp.retarget` with ``scaling``.
    frame : array-like, shape (7,), optional
        Where the skill's demonstration frame lies in the scene (x, y, z, qw, qx, qy, qz):
        :func:`comotion.dmp.transform`.
    scaling : {"shape", "none"}, default="shape"
        How a new start and goal move the skill (see :func:`comotion.dmp.retarget`).
    max_tracking_error : float, default=MAX_TRACKING_ERROR (0.01 m)
        Bound on each epoch's RMS tracking error, m; :attr:`EpochSummary.tracking_exceeded`
        says when an epoch is above it (``comotion skill run`` warns).
    key : bytes, optional
        A shared key (:func:`read_key`) for the in-process server and its client: every
        datagram of the loop is then HMAC-SHA256 authenticated, so no other process on the
        machine can inject into it. ``comotion skill run --key-file`` passes the key the skill
        file's signature was checked with (:func:`comotion.io.load_skill` with ``key=``).

    Returns
    -------
    SkillRun
    """
    from ..render import skill_commands
    from ..sim.mujoco import MujocoPlant

    learner, dmp = _learner_or_dmp(skill)
    epochs = check_int("epochs", epochs, minimum=1, maximum=1000)
    bound = check_number("max_tracking_error", max_tracking_error, minimum=0.0,
                         exclusive_minimum=True)
    if on_epoch is not None and not callable(on_epoch):
        raise InvalidInputError("on_epoch must be callable")
    if learner is not None and (start, goal, frame) != (None, None, None):
        raise InvalidInputError(
            "start, goal and frame move a DMP or CartesianDMP skill; move the agents' skills"
            " of a CouplingILC before coupling them (comotion skill couple)")
    if dmp is not None:
        dmp = moved_skill(dmp, start=start, goal=goal, frame=frame, scaling=scaling)
    poses = isinstance(dmp, CartesianDMP) or (
        learner is not None and isinstance(learner.coupled, CooperativePoseDMP))
    n_dims = learner.coupled.n_dims if learner is not None else dmp.n_dims  # type: ignore[union-attr]
    axes = _default_axes(axes, n_dims, poses)
    plant = MujocoPlant(scene, axes=axes, package_paths=tuple(package_paths))
    if learner is not None:
        wanted = (learner.coupled.n_agents, 3 if poses else n_dims)
        if wanted != (plant.n_agents, plant.n_dims):
            raise InvalidInputError(
                f"skill has {learner.coupled.n_agents} agent(s) x {n_dims} dim(s), the scene "
                f"{plant.scene.name!r} with axes {axes!r} has {plant.n_agents} x"
                f" {plant.n_dims}")
    if dmp is None:
        planned = None
    elif isinstance(dmp, CartesianDMP):
        planned = _pose_commands(plant, dmp)
    else:
        planned = skill_commands(plant, dmp, dmp.execution_time_)
    recorder = SessionRecorder(None, dt=plant.dt, axes=plant.axes)
    server = RobotServer(plant, mode="lockstep", key=key, record=recorder).start()
    client = UdpPlant(server.address[1], n_agents=plant.n_agents, n_dims=plant.n_dims,
                      dt=plant.dt, mode="lockstep", state_timeout_s=2.0,
                      version=2 if poses else 1, key=key)
    driven: Any = PosePlant(client) if poses else client
    summaries, commands, records = [], [], []
    try:
        for epoch in range(1, epochs + 1):
            if learner is None:
                positions, forces = _dmp_epoch(driven, planned)
                commands.append(planned)
            else:
                records.append(_ilc_epoch(learner, driven))
                positions, forces = records[-1].position, records[-1].force
                commands.append(records[-1].command)
            summaries.append(_summary(epoch, commands[-1], positions, forces, bound))
            if on_epoch is not None:
                on_epoch(summaries[-1])
    finally:
        client.close()
        server.stop()
    return SkillRun(summaries, commands, records, recorder.run(), axes, dict(server.stats))

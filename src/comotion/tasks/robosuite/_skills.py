"""Parts shared by the two-arm skills: demonstrated DMPs generalised to new poses, a phase
sequencer that records what the episode measured, and the object frame the coupling lives in."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

import numpy as np
import pytransform3d.rotations as pr
from numpy.typing import ArrayLike, NDArray

from ..._errors import InvalidInputError
from ...dmp import CartesianDMP, retarget, transform
from ...plant import Measurement
from ...validation import check_array, check_choice, check_number
from ._scoring import EpisodeTrace

__all__ = [
    "LEARNERS",
    "DemonstratedMove",
    "ObjectFrame",
    "Phase",
    "PhaseSequencer",
    "check_period",
    "check_skill",
    "minimum_jerk",
    "pose_measurement",
]

#: A phase's command for the next period from the measurement now: poses (2, 7).
CommandFn = Callable[[int, Measurement], NDArray[np.float64]]


def minimum_jerk(n_samples: int) -> NDArray[np.float64]:
    """The minimum-jerk profile s(t) in [0, 1] at ``n_samples`` evenly spaced times."""
    tau = np.linspace(0.0, 1.0, n_samples)
    return tau ** 3 * (10.0 - 15.0 * tau + 6.0 * tau ** 2)


class DemonstratedMove:
    """A move demonstrated once as a pose path (n, 7), imitated by a :class:`CartesianDMP`
    and generalised to new start and goal poses.

    The skill is moved rigidly (:func:`comotion.dmp.transform`) by the rotation that turns the
    demonstration's start-to-goal line onto the new one, then retargeted with the forcing term
    scaled by the lengths' ratio (:func:`comotion.dmp.retarget`, ``scaling="shape"``): the DMP's
    dynamics do not change under either, so the generalised move has the demonstrated shape.
    Orientations go from the new start's to the new goal's.
    """

    def __init__(self, path: ArrayLike, duration: float, dt: float,
                 n_weights_per_dim: int = 10) -> None:
        poses = check_array("path", path, shape=(None, 7), min_length=3)
        self._line = poses[-1, :3] - poses[0, :3]
        if np.linalg.norm(self._line) < 1e-6:
            raise InvalidInputError("path must end away from where it starts (a move)")
        self._origin = poses[0, :3].copy()
        self.dmp = CartesianDMP(execution_time=duration, dt=dt,
                                n_weights_per_dim=n_weights_per_dim)
        self.dmp.imitate(np.linspace(0.0, duration, len(poses)), poses)

    def generalise(self, start: ArrayLike, goal: ArrayLike) -> NDArray[np.float64]:
        """The demonstrated move from ``start`` to ``goal`` poses (7,): poses (n_steps + 1,
        7), open loop."""
        start = check_array("start", start, shape=(7,))
        goal = check_array("goal", goal, shape=(7,))
        line = goal[:3] - start[:3]
        turn = (_rotation_between(self._line, line) if np.linalg.norm(line) > 1e-9
                else np.eye(3))
        frame = np.concatenate([start[:3] - turn @ self._origin,
                                pr.quaternion_from_matrix(turn)])
        moved = retarget(transform(self.dmp, frame), start_y=start, goal_y=goal,
                         scaling="shape")
        return moved.open_loop()[1]


def _rotation_between(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    """The smallest rotation taking direction ``a`` onto direction ``b``."""
    a = a / np.linalg.norm(a)
    b = b / np.linalg.norm(b)
    axis = np.cross(a, b)
    sine, cosine = float(np.linalg.norm(axis)), float(np.dot(a, b))
    if sine < 1e-9:
        if cosine > 0.0:
            return np.eye(3)
        normal = np.cross(a, [1.0, 0.0, 0.0] if abs(a[0]) < 0.9 else [0.0, 1.0, 0.0])
        return pr.matrix_from_axis_angle(np.concatenate([normal / np.linalg.norm(normal),
                                                         [np.pi]]))
    return pr.matrix_from_axis_angle(np.concatenate([axis / sine, [np.arctan2(sine, cosine)]]))


def pose_measurement(measurement: Measurement) -> Measurement:
    """A plant's measurement in poses (2, 7) and wrenches (2, 6), as the pose DMPs step on."""
    extra = measurement.extra
    return Measurement(measurement.t, np.hstack([measurement.position, extra["orientation"]]),
                       np.hstack([measurement.force, extra["torque_3d"]]),
                       MappingProxyType(dict(extra)))


@dataclass(frozen=True)
class ObjectFrame:
    """A frame fixed at an object's pose (origin m, rotation), poses and wrenches moved in and
    out of it: a skill demonstrated in it generalises to the object's placement."""

    origin: NDArray[np.float64]
    rotation: NDArray[np.float64]

    @classmethod
    def from_pose(cls, pose: ArrayLike) -> ObjectFrame:
        """The frame of a pose (x, y, z, qw, qx, qy, qz)."""
        pose = check_array("pose", pose, shape=(7,))
        return cls(pose[:3].copy(), pr.matrix_from_quaternion(pose[3:]))

    def poses_in(self, poses: ArrayLike) -> NDArray[np.float64]:
        """World poses (n, 7) in this frame."""
        return self._moved(poses, self.rotation.T, -self.rotation.T @ self.origin)

    def poses_out(self, poses: ArrayLike) -> NDArray[np.float64]:
        """Poses (n, 7) in this frame in the world."""
        return self._moved(poses, self.rotation, self.origin)

    def wrenches_in(self, wrenches: ArrayLike) -> NDArray[np.float64]:
        """World wrenches (n, 6) in this frame's axes (torques keep their reference points)."""
        w = np.asarray(wrenches, dtype=np.float64)
        return np.hstack([w[:, :3] @ self.rotation, w[:, 3:] @ self.rotation])

    def measurement_in(self, measurement: Measurement) -> Measurement:
        """A pose measurement (:func:`pose_measurement`) in this frame."""
        return Measurement(measurement.t, self.poses_in(measurement.position),
                           self.wrenches_in(measurement.force), measurement.extra)

    @staticmethod
    def _moved(poses: ArrayLike, rotation: NDArray[np.float64],
               offset: NDArray[np.float64]) -> NDArray[np.float64]:
        p = check_array("poses", poses, shape=(None, 7))
        q_frame = pr.quaternion_from_matrix(rotation)
        out = np.empty_like(p)
        out[:, :3] = p[:, :3] @ rotation.T + offset
        out[:, 3:] = [pr.concatenate_quaternions(q_frame, q) for q in p[:, 3:]]
        return out


@dataclass(frozen=True)
class Phase:
    """One phase of a skill: ``n_steps`` periods commanded by ``command`` (2, 7) poses, the
    grippers set to ``grip`` (closed per arm) at its start (None keeps them), ``held`` when
    both arms hold the object (the samples the coordination scores read); ``until`` (step k,
    the measurement after it) ends the phase early once it is true, ``n_steps`` its bound."""

    name: str
    n_steps: int
    command: CommandFn
    grip: tuple[bool, bool] | None = None
    held: bool = False
    until: Callable[[int, Measurement], bool] | None = None


class PhaseSequencer:
    """Runs phases one after the other on a plant and records the episode."""

    def __init__(self, plant: object, on_step: Callable[[Measurement], None] | None = None
                 ) -> None:
        self.plant = plant
        self.on_step = on_step
        self._rows: list[tuple[float, NDArray[np.float64], NDArray[np.float64],
                               NDArray[np.float64], bool, float]] = []
        self.phase_starts: dict[str, int] = {}
        self.last_phase = ""

    def start(self, measurement: Measurement) -> Measurement:
        """Record the episode's first measurement (after ``new_episode``)."""
        self._record(measurement, False)
        return measurement

    def run(self, phase: Phase, measurement: Measurement) -> Measurement:
        """Run ``phase`` from ``measurement`` on; returns the last measurement."""
        if phase.n_steps < 1:
            raise InvalidInputError(f"phase {phase.name!r} must have n_steps >= 1, got "
                                    f"{phase.n_steps}")
        self.phase_starts[phase.name] = len(self._rows)
        self.last_phase = phase.name
        if phase.grip is not None:
            for arm, closed in enumerate(phase.grip):
                self.plant.grip(arm, closed)
        for k in range(phase.n_steps):
            poses = phase.command(k, measurement)
            measurement = self.plant.step(poses[:, :3], orientations=poses[:, 3:])
            self._record(measurement, phase.held)
            if phase.until is not None and phase.until(k, measurement):
                break
        return measurement

    def _record(self, m: Measurement, held: bool) -> None:
        pose = np.hstack([m.position, m.extra["orientation"]])
        wrench = np.hstack([m.force, m.extra["torque_3d"]])
        obj = np.concatenate([m.extra["object_position"], m.extra["object_orientation"]])
        self._rows.append((m.t, pose, wrench, obj, held, float(m.extra["reward"])))
        if self.on_step is not None:
            self.on_step(m)

    def trace(self, success: bool, grasp_points: Sequence[ArrayLike] | None = None,
              task_measures: Mapping[str, float] | None = None) -> EpisodeTrace:
        """The recorded episode, ending in the last phase begun, with the task's own
        end-of-episode ``task_measures``."""
        t, poses, wrenches, objects, held, reward = (np.array(c) for c in zip(*self._rows,
                                                                               strict=True))
        points = None if grasp_points is None else np.asarray(grasp_points, dtype=np.float64)
        return EpisodeTrace(t=t, tool_poses=poses, wrenches=wrenches, object_poses=objects,
                            held=held.astype(bool), reward=reward, success=bool(success),
                            grasp_points=points, last_phase=self.last_phase,
                            task_measures=MappingProxyType(dict(task_measures or {})))


#: What couples the arms: ``none`` (each arm follows its own DMP), ``coupled`` (through the
#: measured wrenches, nothing learned), ``ilc`` (coupled, the coupling term learned by
#: iterative learning control across episodes).
LEARNERS = ("none", "coupled", "ilc")


def check_skill(learner: str, dt: float) -> tuple[str, float]:
    """A skill's learner (one of :data:`LEARNERS`) and control period (s, > 0), checked."""
    return (check_choice("learner", learner, LEARNERS),
            check_number("dt", dt, minimum=0.0, exclusive_minimum=True))


def check_period(skill_dt: float, plant: object) -> None:
    """Refuse a plant whose control period is not the one the skill's DMPs were built for."""
    plant_dt = float(plant.dt)  # type: ignore[attr-defined]
    if abs(plant_dt - skill_dt) > 1e-9 * skill_dt:
        raise InvalidInputError(f"the skill was built for a control period of {skill_dt:g} s, "
                                f"the plant steps {plant_dt:g} s")


def steps_in(duration: float, dt: float) -> int:
    """Control periods of ``dt`` s in a phase of ``duration`` s (at least one)."""
    return max(1, int(round(duration / dt)))


def follow(path: NDArray[np.float64]) -> Callable[[int, Measurement], NDArray[np.float64]]:
    """A phase's goal function that steps along ``path`` (its row k + 1 at step k)."""
    return lambda k, _: path[k + 1]


def hold(poses: NDArray[np.float64]) -> Callable[[int, Measurement], NDArray[np.float64]]:
    """A phase's goal function that holds ``poses``."""
    return lambda k, _: poses


def demo_line(length: float, n: int) -> NDArray[np.float64]:
    """The demonstration of a move: a minimum-jerk straight line of ``length`` m along x, ``n``
    poses (x, y, z, qw, qx, qy, qz)."""
    poses = np.tile([0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0], (n, 1))
    poses[:, 0] = length * minimum_jerk(n)
    return poses


def run_coupled_epoch(sequencer: PhaseSequencer, name: str, coupled: Any, ilc: Any,
                      local: Callable[[Measurement], Measurement],
                      out: Callable[[NDArray[np.float64]], NDArray[np.float64]],
                      m: Measurement) -> Measurement:
    """One epoch of the cooperative DMP ``coupled`` as the held phase ``name``, through its
    coupling-term ILC ``ilc`` when it learns (None: the coupling as it is): each measurement
    mapped by ``local`` into the DMP's frame, each commanded pose by ``out`` back to the
    plant's. Returns the phase's last measurement."""
    stepper = coupled if ilc is None else ilc
    if ilc is None:
        coupled.reset()
    else:
        ilc.begin_epoch()
    m = sequencer.run(Phase(name, coupled.n_steps,
                            lambda _, measurement: out(stepper.step(local(measurement))),
                            held=True), m)
    if ilc is None:
        coupled.finish(local(m))
    else:
        ilc.finish_epoch(local(m))
    return m

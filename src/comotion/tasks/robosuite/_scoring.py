"""Coordination-aware scores of two-arm episodes (numpy only).

An episode is scored by robosuite's own verdict (success, reward) and by how the two arms
shared the object while both held it:

internal force
    The squeeze through the object: with ``f1``, ``f2`` the external forces on the two grippers
    (world frame, N) and ``u`` the unit vector from grasp point 1 to grasp point 2,
    ``f_int = (f2 - f1) . u / 2``. The load both arms share (the object's weight) is the common
    part ``(f1 + f2) / 2`` and cancels; ``f_int > 0`` squeezes the object, ``< 0`` pulls it
    apart. Reported as the RMS and the peak of ``|f_int|`` over the held samples.
tilt
    The angle between the object's z axis and the world's vertical, degrees.
relative-pose error
    How far the tools' relative pose (tool 2 in tool 1's frame) drifted from the one at the
    first held sample: position (m) and angle (degrees).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, fields
from types import MappingProxyType
from typing import Any

import numpy as np
import pytransform3d.batch_rotations as pbr
from numpy.typing import ArrayLike, NDArray

from ..._errors import InvalidInputError
from ...validation import check_array, check_number

__all__ = ["EpisodeScore", "EpisodeTrace", "LearningCurve", "internal_force", "learning_curve",
           "relative_pose_error", "score_episode", "tilt_deg"]


@dataclass(frozen=True)
class EpisodeTrace:
    """What one episode measured at each control sample.

    Attributes
    ----------
    t : ndarray, shape (n,)
        Time, s.
    tool_poses : ndarray, shape (n, 2, 7)
        Tool poses (x, y, z in m; qw, qx, qy, qz), world frame.
    wrenches : ndarray, shape (n, 2, 6)
        External wrench on each gripper (force N, torque N m), world frame.
    object_poses : ndarray, shape (n, 7)
        The object's pose.
    held : ndarray of bool, shape (n,)
        Samples during which both arms hold the object (the double hold).
    reward : ndarray, shape (n,)
        robosuite's reward at each sample.
    success : bool
        The task's own success check at the episode's end.
    grasp_points : ndarray, shape (n, 2, 3), optional
        Where each gripper holds the object, m (default: the tool positions).
    last_phase : str
        The name of the last phase the skill began ("" when none): where a failed episode
        stopped.
    task_measures : mapping of str to float
        The task's own quantities at the episode's end (e.g. the peg's depth in the hole, m),
        by name.
    """

    t: NDArray[np.float64]
    tool_poses: NDArray[np.float64]
    wrenches: NDArray[np.float64]
    object_poses: NDArray[np.float64]
    held: NDArray[np.bool_]
    reward: NDArray[np.float64]
    success: bool
    grasp_points: NDArray[np.float64] | None = None
    last_phase: str = ""
    task_measures: Mapping[str, float] = field(default_factory=lambda: MappingProxyType({}))

    def __post_init__(self) -> None:
        n = len(check_array("t", self.t, ndim=1))
        if not isinstance(self.last_phase, str):
            raise InvalidInputError(f"last_phase must be a str, got "
                                    f"{type(self.last_phase).__name__}")
        measures = {str(k): float(check_number(f"task_measures[{k!r}]", v))
                    for k, v in dict(self.task_measures).items()}
        object.__setattr__(self, "task_measures", MappingProxyType(measures))
        for name, shape in (("tool_poses", (n, 2, 7)), ("wrenches", (n, 2, 6)),
                            ("object_poses", (n, 7)), ("reward", (n,))):
            check_array(name, getattr(self, name), shape=shape)
        if self.grasp_points is not None:
            check_array("grasp_points", self.grasp_points, shape=(n, 2, 3))
        held = np.asarray(self.held)
        if held.shape != (n,) or held.dtype != np.bool_:
            raise InvalidInputError(f"held must be a bool array of shape ({n},), got "
                                    f"{held.dtype} of shape {held.shape}")


@dataclass(frozen=True)
class EpisodeScore:
    """One episode's scores (see the module's definitions).

    Attributes
    ----------
    success : bool
    reward : float
        robosuite's reward summed over the episode.
    held_s : float
        Time both arms held the object, s.
    internal_force_rms_N, internal_force_peak_N : float
        RMS and peak of ``|f_int|`` over the held samples, N (0 without any).
    tilt_deg_max : float
        Largest tilt of the object over the held samples, degrees.
    relative_position_error_m, relative_angle_error_deg : float
        Largest drift of the tools' relative pose from the first held sample's.
    last_phase : str
        The last phase the skill began.
    task_measures : dict of str to float
        The task's own quantities at the episode's end.
    """

    success: bool
    reward: float
    held_s: float
    internal_force_rms_N: float
    internal_force_peak_N: float
    tilt_deg_max: float
    relative_position_error_m: float
    relative_angle_error_deg: float
    last_phase: str = ""
    task_measures: Mapping[str, float] = field(default_factory=lambda: MappingProxyType({}))

    def to_dict(self) -> dict[str, Any]:
        """The scores by name (JSON-ready)."""
        scores = {f.name: getattr(self, f.name) for f in fields(self)}
        return {**scores, "task_measures": dict(self.task_measures)}


def internal_force(forces: ArrayLike, grasp_points: ArrayLike) -> NDArray[np.float64]:
    """The squeeze ``f_int = (f2 - f1) . u / 2`` through the object at each sample, N.

    Parameters
    ----------
    forces : array_like, shape (n, 2, 3)
        External forces on the two grippers, N, world frame.
    grasp_points : array_like, shape (n, 2, 3)
        Where the grippers hold the object, m; ``u`` points from the first to the second.

    Returns
    -------
    ndarray, shape (n,)
        Positive when the arms squeeze the object, negative when they pull it apart.
    """
    f = check_array("forces", forces, shape=(None, 2, 3))
    p = check_array("grasp_points", grasp_points, shape=(len(f), 2, 3))
    line = p[:, 1] - p[:, 0]
    length = np.linalg.norm(line, axis=1)
    if np.any(length <= 1e-9):
        raise InvalidInputError("grasp_points must be apart at every sample (the internal "
                                "force acts along the line between them)")
    u = line / length[:, None]
    return 0.5 * np.einsum("ni,ni->n", f[:, 1] - f[:, 0], u)


def tilt_deg(quaternions: ArrayLike) -> NDArray[np.float64]:
    """Angle between the body z axis of unit quaternions (n, 4) (qw, qx, qy, qz) and the world
    vertical, degrees."""
    q = check_array("quaternions", quaternions, shape=(None, 4))
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    x, y = q[:, 1], q[:, 2]
    r22 = 1.0 - 2.0 * (x * x + y * y)  # the z component of the rotated z axis
    return np.degrees(np.arccos(np.clip(r22, -1.0, 1.0)))


def relative_pose_error(tool_poses: ArrayLike, reference: int = 0
                        ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Drift of tool 2's pose in tool 1's frame from its value at sample ``reference``.

    Parameters
    ----------
    tool_poses : array_like, shape (n, 2, 7)
        Tool poses (position m, unit quaternion qw, qx, qy, qz), world frame.
    reference : int
        The sample whose relative pose is the reference (the grasp).

    Returns
    -------
    position_error : ndarray, shape (n,)
        m.
    angle_error : ndarray, shape (n,)
        degrees.
    """
    poses = check_array("tool_poses", tool_poses, shape=(None, 2, 7))
    if not 0 <= reference < len(poses):
        raise InvalidInputError(f"reference must be a sample index in [0, {len(poses) - 1}], "
                                f"got {reference}")
    r1, r2 = (pbr.matrices_from_quaternions(poses[:, i, 3:], normalize_quaternions=True)
              for i in (0, 1))
    position = np.einsum("nji,nj->ni", r1, poses[:, 1, :3] - poses[:, 0, :3])
    rotation = np.einsum("nji,njk->nik", r1, r2)
    position_error = np.linalg.norm(position - position[reference], axis=1)
    change = np.einsum("ji,njk->nik", rotation[reference], rotation)
    cosine = np.clip((np.trace(change, axis1=1, axis2=2) - 1.0) / 2.0, -1.0, 1.0)
    return position_error, np.degrees(np.arccos(cosine))


def score_episode(trace: EpisodeTrace) -> EpisodeScore:
    """The scores of one episode (see the module's definitions)."""
    if not isinstance(trace, EpisodeTrace):
        raise InvalidInputError(f"trace must be an EpisodeTrace, got {type(trace).__name__}")
    held = np.flatnonzero(trace.held)
    dt = float(np.median(np.diff(trace.t))) if len(trace.t) > 1 else 0.0
    reward = float(np.sum(trace.reward))
    ending = {"last_phase": trace.last_phase, "task_measures": trace.task_measures}
    if held.size == 0:
        return EpisodeScore(bool(trace.success), reward, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
                            **ending)
    points = (trace.tool_poses[:, :, :3] if trace.grasp_points is None
              else trace.grasp_points)[held]
    squeeze = np.abs(internal_force(trace.wrenches[held, :, :3], points))
    position, angle = relative_pose_error(trace.tool_poses[held])
    return EpisodeScore(
        success=bool(trace.success), reward=reward, held_s=held.size * dt,
        internal_force_rms_N=float(np.sqrt(np.mean(squeeze ** 2))),
        internal_force_peak_N=float(np.max(squeeze)),
        tilt_deg_max=float(np.max(tilt_deg(trace.object_poses[held, 3:]))),
        relative_position_error_m=float(np.max(position)),
        relative_angle_error_deg=float(np.max(angle)), **ending)


@dataclass(frozen=True)
class LearningCurve:
    """A run's scores episode by episode, and their summary.

    Attributes
    ----------
    success : ndarray of bool, shape (n_episodes,)
    internal_force_rms_N : ndarray, shape (n_episodes,)
    tilt_deg_max : ndarray, shape (n_episodes,)
    success_rate : float
        Fraction of successful episodes.
    first_rms_N, last_rms_N : float
        Mean internal-force RMS of the first and of the last ``window`` episodes, N.
    window : int
        Episodes averaged at each end (``min(5, n_episodes)``).
    """

    success: NDArray[np.bool_]
    internal_force_rms_N: NDArray[np.float64]
    tilt_deg_max: NDArray[np.float64]
    success_rate: float
    first_rms_N: float
    last_rms_N: float
    window: int


def learning_curve(scores: Sequence[EpisodeScore], window: int = 5) -> LearningCurve:
    """The run's curve from its episodes' scores, in order."""
    if not scores or not all(isinstance(s, EpisodeScore) for s in scores):
        raise InvalidInputError("scores must be a non-empty sequence of EpisodeScore")
    success = np.array([s.success for s in scores], dtype=bool)
    rms = np.array([s.internal_force_rms_N for s in scores])
    w = min(int(window), len(scores))
    if w < 1:
        raise InvalidInputError(f"window must be an integer >= 1, got {window}")
    return LearningCurve(
        success=success, internal_force_rms_N=rms,
        tilt_deg_max=np.array([s.tilt_deg_max for s in scores]),
        success_rate=float(np.mean(success)), first_rms_N=float(np.mean(rms[:w])),
        last_rms_N=float(np.mean(rms[-w:])), window=w)

"""Move a skill to another start and goal, or into another frame, keeping its shape.

:meth:`DMP.configure <comotion.dmp.DMP.configure>` with a new start and goal keeps the forcing
term as it was learned (G1's form, what the reproductions use): the same accelerations are
added whatever the new start and goal, so a movement to a goal on the other side of the start
first follows the old shape the wrong way. :func:`retarget` offers the scaled forcing term of
Ijspeert, Nakanishi, Hoffmann, Pastor and Schaal (2013, Neural Computation 25(2), eq. 2.2):
the forcing term of each DOF multiplied by ``(g - y0) / (g_demo - y0_demo)``. The
transformation system is linear in ``y - g`` and the forcing term, so the new rollout is the
old one scaled per DOF about its start, ``y(t) = y0 + s (y_demo(t) - y0_demo)``. Scaling the
weights is the same as scaling the forcing term, so the retargeted skill is an ordinary DMP.
:func:`transform` rotates and translates a whole skill (its demonstration frame).
"""

from __future__ import annotations

from typing import Any, TypeVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._errors import InvalidInputError
from ..validation import check_array, check_choice, check_number
from . import kernels as K
from ._cartesian import CartesianDMP, check_pose
from ._dmp import DMP

__all__ = ["FORCING_SCALINGS", "forcing_scales", "retarget", "transform"]

FORCING_SCALINGS = ("shape", "none")
# A DOF whose demonstration moved less than this fraction of the largest DOF's start-to-goal
# distance has no meaningful (g - y0) / (g_demo - y0_demo): it keeps its forcing term as is.
DEGENERATE_FRACTION = 1e-3
_SkillT = TypeVar("_SkillT", DMP, CartesianDMP)


def forcing_scales(
    demo_start: ArrayLike, demo_goal: ArrayLike, start: ArrayLike, goal: ArrayLike, *,
    degenerate_fraction: float = DEGENERATE_FRACTION,
) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """The factors ``(g - y0) / (g_demo - y0_demo)`` per DOF, and which DOFs are degenerate.

    A DOF is degenerate when ``|g_demo - y0_demo|`` is at most ``degenerate_fraction`` times
    the largest over the DOFs (or zero): its demonstration ends where it began (a loop, a
    DOF that only moves in between), the ratio is undefined or amplifies noise, so its factor
    is 1 (the forcing term as learned, the shape kept in absolute terms).

    Returns
    -------
    scales : ndarray, shape (n_dims,)
    degenerate : ndarray of bool, shape (n_dims,)
    """
    demo_start = check_array("demo_start", demo_start, ndim=1)
    shape = demo_start.shape
    demo_goal = check_array("demo_goal", demo_goal, shape=shape)
    start = check_array("start", start, shape=shape)
    goal = check_array("goal", goal, shape=shape)
    fraction = check_number("degenerate_fraction", degenerate_fraction, minimum=0.0,
                            maximum=1.0, exclusive_maximum=True)
    demo_range = demo_goal - demo_start
    largest = float(np.max(np.abs(demo_range)))
    degenerate = np.abs(demo_range) <= fraction * largest
    degenerate |= demo_range == 0.0
    scales = np.ones(shape)
    moving = ~degenerate
    scales[moving] = (goal - start)[moving] / demo_range[moving]
    return scales, degenerate


def _copy(skill: Any) -> Any:
    if not isinstance(skill, (DMP, CartesianDMP)):
        raise InvalidInputError(
            f"skill must be a DMP or a CartesianDMP, got {type(skill).__name__}")
    return type(skill).from_dict(skill.to_dict())


def retarget(skill: _SkillT, *, start_y: ArrayLike | None = None,
             goal_y: ArrayLike | None = None, scaling: str = "shape",
             degenerate_fraction: float = DEGENERATE_FRACTION) -> _SkillT:
    """A copy of ``skill`` moved to a new start and/or goal.

    Parameters
    ----------
    skill : DMP or CartesianDMP
        Left unchanged. Its current ``start_y`` and ``goal_y`` are the reference (after
        ``imitate``: the demonstration's).
    start_y, goal_y : array-like, optional
        The new start and goal (default: the skill's), as ``configure`` takes them (a
        CartesianDMP's are poses; either quaternion sign is the same orientation).
    scaling : {"shape", "none"}, default="shape"
        ``"shape"``: the forcing term of each position DOF scaled by ``(g - y0) / (g_demo -
        y0_demo)`` (Ijspeert et al. 2013), and so is its start velocity; a degenerate DOF
        (see :func:`forcing_scales`) keeps its forcing term. A CartesianDMP's orientation
        part is not scaled (a rotation has no per-axis ratio); the new start and goal
        orientations move it as ``configure`` does. ``"none"``: exactly
        ``configure(start_y=..., goal_y=...)`` (G1's form).
    degenerate_fraction : float
        See :func:`forcing_scales`.

    Returns
    -------
    DMP or CartesianDMP
        A new skill of the same class, reset to its new start.
    """
    scaling = check_choice("scaling", scaling, FORCING_SCALINGS)
    moved = _copy(skill)
    check = moved._check_position
    start = moved.start_y.copy() if start_y is None else check("start_y", start_y)
    goal = moved.goal_y.copy() if goal_y is None else check("goal_y", goal_y)
    if scaling == "shape":
        n = moved._n_position_dims
        scales, _ = forcing_scales(moved.start_y[:n], moved.goal_y[:n], start[:n], goal[:n],
                                   degenerate_fraction=degenerate_fraction)
        weights = moved.weights.copy()
        weights[:n] *= scales[:, np.newaxis]
        moved.weights = weights
        start_yd = moved.start_yd.copy()
        start_yd[:n] *= scales
        moved.configure(start_yd=start_yd)
    moved.configure(start_y=start, goal_y=goal)
    moved.reset()
    return moved


def _rotation_matrix(q: NDArray[np.float64]) -> NDArray[np.float64]:
    w, x, y, z = q
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def _rotate_pose(pose: NDArray[np.float64], R: NDArray[np.float64], q: NDArray[np.float64],
                 translation: NDArray[np.float64]) -> NDArray[np.float64]:
    out = np.empty(7)
    out[:3] = R @ pose[:3] + translation
    K.quaternion_multiply(q, np.ascontiguousarray(pose[3:]), out[3:])
    return out


def transform(skill: _SkillT, frame: ArrayLike) -> _SkillT:
    """A copy of ``skill`` whose demonstration frame is placed at the pose ``frame``.

    ``frame`` is (x, y, z, qw, qx, qy, qz): where the frame the skill was demonstrated in lies
    in the new frame (translation m, unit quaternion). Every position p becomes ``R p + t``,
    every velocity and forcing direction ``R v``; a CartesianDMP's orientations q become
    ``r q`` and its angular velocities and orientation forcing ``R w``. The transformation
    system is invariant under rotations (the same gains on every axis), so the new rollout is
    the old one moved rigidly (to rounding).

    Parameters
    ----------
    skill : DMP of 3 DOFs (x, y, z) or CartesianDMP
        Left unchanged.
    frame : array-like, shape (7,)

    Returns
    -------
    DMP or CartesianDMP
        A new skill of the same class, reset to its new start.
    """
    pose = check_pose("frame", frame)
    moved = _copy(skill)
    if isinstance(moved, DMP) and moved.n_dims != 3:
        raise InvalidInputError(
            f"skill must move positions (x, y, z) to be transformed, got a DMP of"
            f" {moved.n_dims} DOFs")
    R, q, translation = _rotation_matrix(pose[3:]), pose[3:], pose[:3]
    weights = moved.weights.copy()
    start_yd = moved.start_yd.copy()
    for rows in range(0, weights.shape[0], 3):
        weights[rows:rows + 3] = R @ weights[rows:rows + 3]
        start_yd[rows:rows + 3] = R @ start_yd[rows:rows + 3]
    if isinstance(moved, CartesianDMP):
        start = _rotate_pose(moved.start_y, R, q, translation)
        goal = _rotate_pose(moved.goal_y, R, q, translation)
    else:
        start = R @ moved.start_y + translation
        goal = R @ moved.goal_y + translation
    moved.weights = weights
    moved.configure(start_y=start, goal_y=goal, start_yd=start_yd)
    moved.reset()
    return moved

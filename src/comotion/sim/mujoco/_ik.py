"""Inverse kinematics of one arm in a composed model: multi-start damped least squares.

A single damped-least-squares descent finds the pose only from a start in the right basin: from
a stretched, singular zero posture (a UR arm's) or against a joint limit (an xArm's) it stalls
short of a reachable target. :func:`solve_ik` therefore descends from several starts in a fixed
order (the caller's seed, the arm model's keyframes, its zero posture, the middle of its joint
ranges and seeded random postures within the limits) and calls a target unreachable only when
none of them reaches it. Each descent is Levenberg-Marquardt on the 6-D pose error (position
in m, rotation vector in rad) with the joints that sit on a limit and push outwards frozen, so
a limit does not swallow the step. mink (a QP per step) was measured beside it
(``benchmarks/bench_ik.py``): it is a local solver as well, needs the same starts, and is not
faster per solve.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from ..._errors import ConvergenceError, InvalidInputError
from ._control import ArmHandles, orientation_error

__all__ = ["IKSolution", "ik_solution", "solve_ik"]

_UNLIMITED_RANGE = np.pi  # random starts of an unlimited joint: within +-pi rad
_MAX_STEP_RAD = 0.5  # largest joint step of one iteration (the model is linearised)
_GOOD_MARGIN_RAD = 0.05  # a solution this far from every limit is taken at once
_GOOD_SIGMA = 0.01  # ... and this far from a singularity (smallest singular value of J)
_MAX_DAMPING = 1e3  # LM damping past which a descent is stuck in a local minimum


@dataclass(frozen=True)
class IKSolution:
    """What :func:`ik_solution` found.

    Attributes
    ----------
    joints : ndarray, shape (n,)
        Joint angles, rad, within the limits: the solution, or the nearest pose found.
    converged : bool
        Whether the pose error fell below the tolerance.
    error : float
        Norm of the final 6-D pose error (position in m, rotation vector in rad).
    position_error, rotation_error : float
        Its position part, m, and rotation part, rad.
    position : ndarray, shape (3,)
        Tool position at ``joints``, m (the nearest reachable point when not converged).
    starts : int
        Starts descended from, the successful one included.
    iterations : int
        Iterations over all starts.
    margin : float
        Smallest distance of a joint to its limits at ``joints``, rad.
    """

    joints: NDArray[np.float64]
    converged: bool
    error: float
    position_error: float
    rotation_error: float
    position: NDArray[np.float64]
    starts: int
    iterations: int
    margin: float


def solve_ik(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    arm: ArmHandles,
    target: NDArray[np.float64],
    target_rotation: NDArray[np.float64],
    seed: NDArray[np.float64] | None = None,
    *,
    tolerance: float = 1e-5,
    max_iterations: int = 300,
    damping: float = 1e-2,
    n_random: int = 32,
    rng: np.random.Generator | None = None,
) -> NDArray[np.float64]:
    """Joint angles (n,), rad, within limits, that put the arm's tool at the target pose.

    Descends from ``seed`` (if given) and, while no start has reached the pose, from the arm
    model's keyframes, its zero posture, the middle of its joint ranges (when that differs) and
    ``n_random`` postures drawn uniformly within the joint limits from ``rng`` (default:
    ``np.random.default_rng(0)``, so the result is deterministic); see :func:`ik_solution`.
    Writes the solution into ``data.qpos`` (the caller owns ``data``).

    Raises
    ------
    ConvergenceError
        When no start reaches the pose: the target is out of reach within the joint limits. The
        message gives the smallest residual and the nearest tool position found.
    """
    solution = ik_solution(model, data, arm, target, target_rotation, seed,
                           tolerance=tolerance, max_iterations=max_iterations, damping=damping,
                           n_random=n_random, rng=rng)
    if not solution.converged:
        name = arm.prefix.rstrip("/")
        raise ConvergenceError(
            f"target {np.round(target, 4).tolist()} of arm {name!r} is out of reach within the "
            f"joint limits: none of {solution.starts} IK starts reached it (smallest pose error "
            f"{solution.error:.3g}: {solution.position_error:.3g} m, "
            f"{solution.rotation_error:.3g} rad; nearest tool position found "
            f"{np.round(solution.position, 4).tolist()} m)")
    return solution.joints


def ik_solution(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    arm: ArmHandles,
    target: NDArray[np.float64],
    target_rotation: NDArray[np.float64],
    seed: NDArray[np.float64] | None = None,
    *,
    tolerance: float = 1e-5,
    max_iterations: int = 300,
    damping: float = 1e-2,
    n_random: int = 32,
    rng: np.random.Generator | None = None,
) -> IKSolution:
    """Multi-start IK; the solution, or the nearest pose found, without raising.

    A converged descent from ``seed`` is taken as it is (the caller asked for its branch).
    Otherwise the first converged start whose solution keeps every joint 0.05 rad from its
    limits and stays off singularities is taken; failing that, the converged one with the
    largest limit margin; failing that, the smallest residual (``converged`` False).
    ``max_iterations`` bounds each start's descent.
    """
    target, target_rotation, seed = _checked(arm, target, target_rotation, seed)
    if n_random < 0:
        raise InvalidInputError(f"n_random must be >= 0, got {n_random}")
    rng = np.random.default_rng(0) if rng is None else rng
    work = _Work(model, data, arm, target, target_rotation)
    best: IKSolution | None = None
    starts = iterations = 0
    for kind, start in _starts(arm, seed, n_random, rng):
        q, error, used = (_plain_descent if kind == "seed" else _lm_descent)(
            work, start, tolerance, max_iterations, damping)
        starts += 1
        iterations += used
        candidate = work.solution(q, error <= tolerance, starts, iterations)
        if candidate.converged and (kind == "seed" or _good(work, candidate)):
            best = candidate
            break
        if best is None or _better(candidate, best):
            best = candidate
    assert best is not None  # the zero posture is always a start
    best = IKSolution(**{**best.__dict__, "starts": starts, "iterations": iterations})
    data.qpos[arm.qpos] = best.joints
    mujoco.mj_kinematics(model, data)
    return best


class _Work:
    """Buffers and the pose error of one IK problem."""

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, arm: ArmHandles,
                 target: NDArray[np.float64], rotation: NDArray[np.float64]) -> None:
        self.model, self.data, self.arm = model, data, arm
        self.target, self.rotation = target, rotation
        self.jacp = np.zeros((3, model.nv))
        self.jacr = np.zeros((3, model.nv))

    def error(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        """The 6-D pose error at ``q`` (kinematics left at ``q``)."""
        self.data.qpos[self.arm.qpos] = q
        mujoco.mj_kinematics(self.model, self.data)
        site = self.arm.site
        return np.concatenate((
            self.target - self.data.site_xpos[site],
            orientation_error(self.rotation, self.data.site_xmat[site].reshape(3, 3))))

    def jacobian(self) -> NDArray[np.float64]:
        """The (6, n) tool Jacobian at the posture of the last :meth:`error`."""
        mujoco.mj_comPos(self.model, self.data)
        mujoco.mj_jacSite(self.model, self.data, self.jacp, self.jacr, self.arm.site)
        return np.vstack((self.jacp[:, self.arm.dofs], self.jacr[:, self.arm.dofs]))

    def solution(self, q: NDArray[np.float64], converged: bool, starts: int,
                 iterations: int) -> IKSolution:
        error = self.error(q)
        return IKSolution(
            joints=q.copy(), converged=converged, error=float(np.linalg.norm(error)),
            position_error=float(np.linalg.norm(error[:3])),
            rotation_error=float(np.linalg.norm(error[3:])),
            position=self.data.site_xpos[self.arm.site].copy(), starts=starts,
            iterations=iterations,
            margin=float(np.min(np.minimum(q - self.arm.joint_low, self.arm.joint_high - q))))


def _checked(arm: ArmHandles, target: NDArray[np.float64], rotation: NDArray[np.float64],
             seed: NDArray[np.float64] | None
             ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64] | None]:
    target = np.asarray(target, dtype=np.float64)
    rotation = np.asarray(rotation, dtype=np.float64)
    if target.shape != (3,) or rotation.shape != (3, 3):
        raise InvalidInputError(f"IK target must be a position (3,) and a rotation (3, 3), got "
                                f"shapes {target.shape} and {rotation.shape}")
    if seed is not None:
        seed = np.asarray(seed, dtype=np.float64)
        if seed.shape != (len(arm.joints),):
            raise InvalidInputError(f"IK seed of arm {arm.prefix.rstrip('/')!r} must have one "
                                    f"angle per joint ({len(arm.joints)}), got {seed.shape}")
    return target, rotation, seed


def _starts(arm: ArmHandles, seed: NDArray[np.float64] | None, n_random: int,
            rng: np.random.Generator) -> Iterator[tuple[str, NDArray[np.float64]]]:
    """Start postures in order, clipped to the limits; random ones drawn only when needed."""
    def clip(q: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.clip(q, arm.joint_low, arm.joint_high)

    if seed is not None:
        yield "seed", clip(seed)
    for key in arm.keyframes:
        yield "keyframe", clip(key)
    zero = clip(np.zeros(len(arm.joints)))
    yield "zero", zero
    low = np.where(np.isfinite(arm.joint_low), arm.joint_low, -_UNLIMITED_RANGE)
    high = np.where(np.isfinite(arm.joint_high), arm.joint_high, _UNLIMITED_RANGE)
    middle = 0.5 * (low + high)  # a ready posture of arms whose zero is on a limit
    if not np.allclose(middle, zero):
        yield "middle", middle
    for _ in range(n_random):
        yield "random", rng.uniform(low, high)


def _plain_descent(work: _Work, q: NDArray[np.float64], tolerance: float, max_iterations: int,
                   damping: float) -> tuple[NDArray[np.float64], float, int]:
    """Damped least squares with a fixed damping from the caller's seed: the solution found
    from a seed stays the one it always was."""
    arm = work.arm
    for iteration in range(max_iterations):
        error = work.error(q)
        norm = float(np.linalg.norm(error))
        if norm < tolerance:
            return q, norm, iteration
        jac = work.jacobian()
        step = jac.T @ np.linalg.solve(jac @ jac.T + damping**2 * np.eye(6), error)
        q = np.clip(q + step, arm.joint_low, arm.joint_high)
    return q, float(np.linalg.norm(work.error(q))), max_iterations


def _lm_descent(work: _Work, q: NDArray[np.float64], tolerance: float, max_iterations: int,
                damping: float) -> tuple[NDArray[np.float64], float, int]:
    """Levenberg-Marquardt with an adaptive damping; joints on a limit that the step pushes
    further out are frozen for that step."""
    arm = work.arm
    error = work.error(q)
    norm = float(np.linalg.norm(error))
    jac = work.jacobian()
    lam = damping
    for iteration in range(max_iterations):
        if norm < tolerance:
            return q, norm, iteration
        step = _limited_step(jac, error, q, arm, lam)
        trial = np.clip(q + step, arm.joint_low, arm.joint_high)
        trial_error = work.error(trial)
        trial_norm = float(np.linalg.norm(trial_error))
        if trial_norm < norm:
            q, error, norm = trial, trial_error, trial_norm
            jac = work.jacobian()
            lam = max(lam * 0.5, 1e-6)
        else:
            lam *= 4.0
            if lam > _MAX_DAMPING:
                return q, norm, iteration + 1
    return q, norm, max_iterations


def _limited_step(jac: NDArray[np.float64], error: NDArray[np.float64], q: NDArray[np.float64],
                  arm: ArmHandles, lam: float) -> NDArray[np.float64]:
    step = jac.T @ np.linalg.solve(jac @ jac.T + lam**2 * np.eye(6), error)
    blocked = ((q <= arm.joint_low) & (step < 0)) | ((q >= arm.joint_high) & (step > 0))
    if np.any(blocked) and not np.all(blocked):
        free = jac * ~blocked
        step = free.T @ np.linalg.solve(free @ free.T + lam**2 * np.eye(6), error)
    largest = float(np.max(np.abs(step)))
    return step * (_MAX_STEP_RAD / largest) if largest > _MAX_STEP_RAD else step


def _good(work: _Work, solution: IKSolution) -> bool:
    if solution.margin < _GOOD_MARGIN_RAD:
        return False
    work.error(solution.joints)
    return float(np.linalg.svd(work.jacobian(), compute_uv=False)[-1]) >= _GOOD_SIGMA


def _better(candidate: IKSolution, best: IKSolution) -> bool:
    if candidate.converged != best.converged:
        return candidate.converged
    if candidate.converged:
        return candidate.margin > best.margin
    return candidate.error < best.error

"""The Cartesian (full-pose) DMP of Ude, Nemec, Petric and Morimoto (2014) on the G1 phase."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._errors import InvalidInputError
from ..validation import check_array, check_number, check_trajectory
from . import kernels as K
from ._base import PhaseDMPBase
from ._common import check_step_status
from ._coupling import CouplingTerm

__all__ = ["CartesianDMP", "check_pose"]

POSE_DIMS = 7  # x, y, z, qw, qx, qy, qz
TWIST_DIMS = 6  # linear and angular velocity (or force and torque)
_OK = K.Status.OK.value
_NON_UNIT = K.Status.NON_UNIT_QUATERNION.value


def check_pose(name: str, value: ArrayLike) -> NDArray[np.float64]:
    """A pose (x, y, z, qw, qx, qy, qz) with a unit quaternion, normalised exactly.

    The quaternion's norm must be within ``comotion.dmp.kernels.QUATERNION_TOLERANCE`` of 1;
    the returned copy is divided by it, so later integration starts on the unit sphere.
    """
    pose = check_array(name, value, shape=(POSE_DIMS,)).copy()
    norm = float(np.linalg.norm(pose[3:]))
    if abs(norm - 1.0) > K.QUATERNION_TOLERANCE:
        raise InvalidInputError(
            f"{name} must hold a unit quaternion (qw, qx, qy, qz) in entries 3-6, got norm"
            f" {norm:.6g}")
    pose[3:] /= norm
    return pose


def _check_poses(name: str, Y: NDArray[np.float64]) -> NDArray[np.float64]:
    norms = np.linalg.norm(Y[:, 3:], axis=1)
    bad = np.flatnonzero(np.abs(norms - 1.0) > K.QUATERNION_TOLERANCE)
    if bad.size:
        raise InvalidInputError(
            f"{name} must hold unit quaternions (qw, qx, qy, qz) in columns 3-6, row"
            f" {int(bad[0])} has norm {norms[bad[0]]:.6g}")
    poses = Y.copy()
    poses[:, 3:] /= norms[:, np.newaxis]
    return poses


def _same_hemisphere(Q: NDArray[np.float64]) -> NDArray[np.float64]:
    """Flip quaternions so each is on the hemisphere of its predecessor (q and -q are one
    rotation; a demonstration may switch between them)."""
    Q = Q.copy()
    for i in range(1, len(Q)):
        if Q[i] @ Q[i - 1] < 0.0:
            Q[i] = -Q[i]
    return Q


class CartesianDMP(PhaseDMPBase):
    """Full-pose DMP: a phase DMP for the position and a unit-quaternion DMP for the
    orientation (Ude et al. 2014), driven by one phase.

    The system, with the coupling inputs of G2 on both parts::

        tau dz/dt   = alpha_z (beta_z (g_p - p) - z) + f_p(x) + C_a,p
        tau dp/dt   = z + C_p
        tau deta/dt = alpha_z (beta_z 2 log(g_q * q^-1) - eta) + f_q(x) + C_a,q
        tau dq/dt   = 1/2 (eta + C_q) * q
        tau dx/dt   = -alpha_x x

    ``eta`` is ``tau`` times the angular velocity (world frame); the orientation advances by
    the exponential map, so quaternions stay unit (no renormalisation inside the integration)
    and on the hemisphere they start on. ``2 log(g * q^-1)`` is taken the short way.

    Parameters
    ----------
    execution_time : float, default=1.0
        Duration tau of the movement, s.
    dt : float, default=0.01
        Control period of :meth:`step` and :meth:`open_loop`, s.
    n_weights_per_dim : int, default=10
        RBFs per dimension (3 position and 3 rotation-vector dimensions).
    int_dt : float, optional
        Integration step, s, as for :class:`~comotion.dmp.DMP`: ``max(1, round(dt / int_dt))``
        sub-steps, refused when that sub-step is at or above the stability bound; default
        None, the fewest sub-steps that keep ``STABILITY_MARGIN`` below the bound. Either
        plan is remade whenever ``dt_``, ``execution_time_`` or :meth:`imitate` changes the
        period or the execution time.
    alpha_z, beta_z : float, default=48.0 and alpha_z / 4
        Gains of both transformation systems.
    alpha_x : float, default=2.0
        Decay of the phase.
    integrator : {"euler", "rk4"}, default="euler"
        Semi-implicit Euler (velocities first, then the pose with the new velocities) or
        Munthe-Kaas RK4 (classical RK4 in the rotation vector of each sub-step).

    Attributes
    ----------
    execution_time_, dt_ : float
        Settable, s; take effect at the next step.
    n_steps : int
        Control periods of one :meth:`open_loop`.
    weights : ndarray, shape (6, n_weights_per_dim)
        Forcing-term weights: x, y, z (m), then the rotation vector (rad).
    start_y, goal_y : ndarray, shape (7,)
        Poses (x, y, z, qw, qx, qy, qz), m and unit quaternions.
    start_yd : ndarray, shape (6,)
        Start twist: linear (m/s) and angular (rad/s) velocity.

    Notes
    -----
    Poses are written as movement_primitives' ``CartesianDMP`` and pytransform3d write them.
    ``step`` takes and returns the twist (6,) as the velocity; coupling inputs are 6-D:
    linear (m) then angular (rad), e.g. a force gain on a wrench.
    """

    n_dims = POSE_DIMS
    n_velocity_dims = TWIST_DIMS
    _n_position_dims = 3

    def __init__(
        self,
        execution_time: float = 1.0,
        dt: float = 0.01,
        n_weights_per_dim: int = 10,
        int_dt: float | None = None,
        *,
        alpha_z: float = 48.0,
        beta_z: float | None = None,
        alpha_x: float = 2.0,
        integrator: str = "euler",
    ) -> None:
        execution_time, dt = self._check_sizes_and_periods(n_weights_per_dim, execution_time,
                                                           dt, int_dt)
        self._check_gains(alpha_z, beta_z, alpha_x, integrator)
        n_sub = self._plan_sub_steps(dt, execution_time)
        m = self.n_weights_per_dim
        layout = K.cartesian_layout(m)
        self._buffer = np.zeros(layout.size)
        self._params = self._buffer[layout.params]
        self._state = self._buffer[layout.state]
        self._weights = self._buffer[layout.weights].reshape(TWIST_DIMS, m)
        self._basis = self._buffer[layout.basis].reshape(K.N_BASIS_ROWS, m)
        self._pack_parameters(execution_time, dt, n_sub)
        self._y = self._state[K.CartesianSlot.POSE:K.CartesianSlot.POSE + POSE_DIMS]
        self._z = self._state[K.CartesianSlot.Z:K.CartesianSlot.Z + TWIST_DIMS]
        self._goal = self._state[K.CartesianSlot.GOAL:K.CartesianSlot.GOAL + POSE_DIMS]
        self._yd = self._state[K.CartesianSlot.TWIST:K.CartesianSlot.TWIST + TWIST_DIMS]
        self._no_coupling = np.zeros((2, TWIST_DIMS))
        self._coupling_buffer = np.zeros((2, TWIST_DIMS))
        self.start_y = np.array([0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0])
        self.start_yd = np.zeros(TWIST_DIMS)
        self.goal_y = np.array([1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0])
        self.reset()

    @property
    def kernel_buffer(self) -> NDArray[np.float64]:
        """The packed buffer of :func:`comotion.dmp.kernels.cartesian_step` (live)."""
        return self._buffer

    def _check_position(self, name: str, value: ArrayLike) -> NDArray[np.float64]:
        return check_pose(name, value)

    # -- imitation ---------------------------------------------------------------------
    def imitate(
        self,
        T: ArrayLike,
        Y: ArrayLike,
        regularization_coefficient: float = 0.0,
        allow_final_velocity: bool = False,
        end_at_goal: bool = False,
    ) -> CartesianDMP:
        """Fit the weights to a pose demonstration ``Y`` (n_steps, 7) sampled at times ``T``.

        Sets start, goal (last sample) and execution time (``T[-1] - T[0]``). The position
        part is fitted as :meth:`DMP.imitate`; the orientation part on
        ``f_target = tau^2 domega/dt - alpha_z (beta_z 2 log(g q^-1) - tau omega)`` with
        omega from the quaternion log of neighbouring samples. Quaternions are first put on
        one hemisphere (sign flips of the demonstration are removed). Unless
        ``allow_final_velocity``, the demonstration is taken to end at rest. The sub-steps are
        planned for the new execution time at the current ``dt_``, as
        :meth:`DMP.imitate <comotion.dmp.DMP.imitate>` plans them. ``end_at_goal``
        constrains the position part as :meth:`DMP.imitate <comotion.dmp.DMP.imitate>` does
        (the orientation part is fitted as before).

        Returns
        -------
        self : CartesianDMP

        Raises
        ------
        InvalidInputError
            Before any change, for a bad demonstration, a ``dt_`` not below its duration or an
            ``int_dt`` whose sub-step is unstable at that duration.
        """
        T, Y = check_trajectory(T, Y, min_samples=max(3, self.n_weights_per_dim),
                                n_dims=POSE_DIMS)
        regularization_coefficient = check_number(
            "regularization_coefficient", regularization_coefficient, minimum=0.0)
        tau, n_sub = self._demonstration_timing(T)
        poses = _check_poses("Y", Y)
        poses[:, 3:] = _same_hemisphere(poses[:, 3:])
        velocity = np.empty((len(T), TWIST_DIMS))
        velocity[:, :3] = np.gradient(poses[:, :3], T, axis=0, edge_order=2)
        K.angular_velocities(T, np.ascontiguousarray(poses[:, 3:]), velocity[:, 3:])
        if not allow_final_velocity:
            velocity[-1] = 0.0
        acceleration = np.gradient(velocity, T, axis=0, edge_order=2)
        goal = poses[-1]
        error = np.empty((len(T), TWIST_DIMS))
        error[:, :3] = goal[:3] - poses[:, :3]
        K.rotation_errors(np.ascontiguousarray(goal[3:]), np.ascontiguousarray(poses[:, 3:]),
                          error[:, 3:])
        f_target = tau**2 * acceleration - self.alpha_z * (self.beta_z * error - tau * velocity)
        self._adopt_demonstration(T, f_target, regularization_coefficient, (tau, n_sub),
                                  (poses[0], velocity[0]), goal, bool(end_at_goal))
        return self

    # -- execution ---------------------------------------------------------------------
    def step(
        self,
        last_y: ArrayLike,
        last_yd: ArrayLike,
        coupling_term: CouplingTerm | None = None,
        *,
        velocity_coupling: ArrayLike | None = None,
        acceleration_coupling: ArrayLike | None = None,
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Advance one control period from the measured pose and twist.

        Parameters
        ----------
        last_y : array-like, shape (7,)
            Pose (x, y, z, qw, qx, qy, qz): m and a unit quaternion (to 1e-6).
        last_yd : array-like, shape (6,)
            Twist: linear (m/s) and angular (rad/s, world frame) velocity.
        coupling_term : object with ``coupling(y, yd) -> (cd, cdd)``, optional
            Called with the pose (7,) and twist (6,); returns 6-D inputs (m, then rad).
        velocity_coupling, acceleration_coupling : array-like, shape (6,), optional
            Inputs C and C_a added directly (linear, then angular).

        Returns
        -------
        y : ndarray, shape (7,)
            Pose at ``t + dt``.
        yd : ndarray, shape (6,)
            Twist at ``t + dt``.

        Raises
        ------
        InvalidInputError
            For a non-finite input or a quaternion off the unit sphere (nothing is changed).
        ConvergenceError
            When the new pose or twist is not finite although the inputs were (as
            :meth:`open_loop` does for any sample of its rollout).
        """
        y_in = _as_float_vector("last_y", last_y, POSE_DIMS)
        yd_in = _as_float_vector("last_yd", last_yd, TWIST_DIMS)
        coupling = self._no_coupling
        if coupling_term is not None or velocity_coupling is not None or (
            acceleration_coupling is not None
        ):
            coupling = self._gather_coupling(y_in, yd_in, coupling_term, velocity_coupling,
                                             acceleration_coupling)
        status = K.cartesian_step(self._buffer, y_in, yd_in, coupling, self.n_weights_per_dim)
        if status != _OK:
            _raise_step_status(status, y_in)
        return self._y.copy(), self._yd.copy()

    def _gather_coupling(
        self,
        y: NDArray[np.float64],
        yd: NDArray[np.float64],
        coupling_term: CouplingTerm | None,
        velocity_coupling: ArrayLike | None,
        acceleration_coupling: ArrayLike | None,
    ) -> NDArray[np.float64]:
        shape = (TWIST_DIMS,)
        parts = []
        if coupling_term is not None:
            cd, cdd = coupling_term.coupling(y, yd)
            parts.append((check_array("coupling_term velocity input", cd, shape=shape,
                                      finite=False),
                          check_array("coupling_term acceleration input", cdd, shape=shape,
                                      finite=False)))
        if velocity_coupling is not None:
            parts.append((check_array("velocity_coupling", velocity_coupling, shape=shape,
                                      finite=False), np.zeros(shape)))
        if acceleration_coupling is not None:
            parts.append((np.zeros(shape), check_array(
                "acceleration_coupling", acceleration_coupling, shape=shape, finite=False)))
        buffer = self._coupling_buffer
        buffer[...] = 0.0
        for cd, cdd in parts:
            buffer[0] += cd
            buffer[1] += cdd
        return buffer

    def _rollout(self, n_steps: int) -> NDArray[np.float64]:
        Y = np.empty((n_steps + 1, POSE_DIMS))
        YD = np.empty((n_steps + 1, TWIST_DIMS))
        check_step_status(K.cartesian_rollout(self._buffer, self.n_weights_per_dim, n_steps,
                                              Y, YD))
        return Y

    @classmethod
    def _checked_weight_rows(cls, params: dict[str, Any]) -> int:
        return TWIST_DIMS

    def __repr__(self) -> str:
        return (f"CartesianDMP(execution_time={self.execution_time_:g}, dt={self.dt_:g},"
                f" n_weights_per_dim={self.n_weights_per_dim},"
                f" integrator={self.integrator!r})")


def _as_float_vector(name: str, value: Any, length: int) -> NDArray[np.float64]:
    """Fast path for float64 arrays of the right shape (once per control period); finiteness
    and the unit quaternion are checked in the compiled step, which then changes nothing."""
    if type(value) is np.ndarray and value.dtype == np.float64 and value.shape == (length,):
        return value
    return check_array(name, value, shape=(length,), finite=False)


def _raise_step_status(status: int, pose: NDArray[np.float64]) -> None:
    """The error of a step's status: a phase DMP's (non-finite input, diverged state) or
    the measured quaternion's."""
    if status != _NON_UNIT:
        check_step_status(status)
        return
    norm = float(np.linalg.norm(pose[3:]))
    raise InvalidInputError(
        f"last_y must hold a unit quaternion (qw, qx, qy, qz) in entries 3-6, got norm"
        f" {norm:.6g}")

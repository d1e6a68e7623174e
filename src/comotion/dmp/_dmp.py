"""The phase DMP of Gams et al. (G1, G2; docs/papers.md#g1) for any number of DOFs."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._errors import InvalidInputError
from ..validation import check_array, check_int, check_number, check_trajectory
from . import kernels as K
from ._base import PhaseDMPBase
from ._common import check_state_vectors, check_step_status
from ._coupling import CouplingTerm

__all__ = ["DMP"]


class DMP(PhaseDMPBase):
    """Discrete dynamic movement primitive with one phase shared by all DOFs.

    The system (G1, with the coupling inputs of G2)::

        tau dz/dt = alpha_z (beta_z (g - y) - z) + f(x) + C_a
        tau dy/dt = z + C
        tau dx/dt = -alpha_x x,   x(0) = 1
        f(x) = x * sum_i w_i psi_i(x) / sum_i psi_i(x),   psi_i = exp(-h_i (x - c_i)^2)

    ``tau`` is the execution time (s); doubling it traces the same path in twice the time.

    Parameters
    ----------
    n_dims : int
        Number of DOFs.
    execution_time : float, default=1.0
        Duration tau of the movement, s.
    dt : float, default=0.01
        Control period of :meth:`step` and :meth:`open_loop`, s.
    n_weights_per_dim : int, default=10
        RBFs per DOF, centres evenly spaced in time.
    int_dt : float, optional
        Integration step, s; the control period is split into ``max(1, round(dt / int_dt))``
        sub-steps. It is kept when ``dt_`` or ``execution_time_`` is set later, and refused
        (:class:`~comotion.InvalidInputError` naming the bound) when that sub-step is at or
        above the integrator's stability bound (:func:`comotion.dmp.stable_step_bound`).
        Default None: the fewest sub-steps that keep ``STABILITY_MARGIN`` (2) below the bound,
        recomputed whenever ``dt_`` or ``execution_time_`` changes (one sub-step at the default
        gains while ``dt <= 0.0173 execution_time``).
    alpha_z, beta_z : float, default=48.0 and alpha_z / 4
        Gains of the transformation system; ``alpha_z = 4 beta_z`` is critically damped.
    alpha_x : float, default=2.0
        Decay of the phase.
    integrator : {"euler", "rk4"}, default="euler"
        ``"euler"`` is semi-implicit (symplectic) Euler: z first, then y with the new z.
        ``"rk4"`` is classical Runge-Kutta; both hold the coupling inputs constant over a control
        period and advance the phase exactly.

    Attributes
    ----------
    execution_time_ : float
        Duration tau, s (settable; takes effect at the next step).
    dt_ : float
        Control period, s (settable; takes effect at the next step).
    n_steps : int
        Control periods of one :meth:`open_loop`, ``round(execution_time_ / dt_)``.
    weights : ndarray, shape (n_dims, n_weights_per_dim)
        Forcing-term weights (read and write).
    start_y, start_yd, goal_y : ndarray, shape (n_dims,)
    t : float
        Time of the current state, s.

    Notes
    -----
    Names follow movement_primitives' ``DMP`` (``execution_time_``, ``dt_``, ``int_dt``,
    ``imitate``, ``configure``, ``step``, ``open_loop``) except: ``alpha_z``/``beta_z`` are
    the transformation-system gains that movement_primitives calls ``alpha_y``/``beta_y``;
    ``configure`` is keyword-only and has no ``start_ydd``/``goal_yd``/``goal_ydd``;
    ``step`` also takes ``velocity_coupling``/``acceleration_coupling`` directly; ``n_steps``
    is the number of control periods of one rollout. The paper's ``tau`` is
    ``execution_time_``.
    """

    def __init__(
        self,
        n_dims: int,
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
        self.n_dims = check_int("n_dims", n_dims, minimum=1)
        self._n_position_dims = self.n_dims
        execution_time, dt = self._check_sizes_and_periods(n_weights_per_dim, execution_time,
                                                           dt, int_dt)
        self._check_gains(alpha_z, beta_z, alpha_x, integrator)
        n_sub = self._plan_sub_steps(dt, execution_time)
        layout = K.packed_layout(self.n_dims, self.n_weights_per_dim)
        self._buffer = np.zeros(layout.size)
        self._params = self._buffer[layout.params]
        self._state = self._buffer[layout.state].reshape(K.N_STATE_ROWS, self.n_dims)
        self._weights = self._buffer[layout.weights].reshape(self.n_dims, self.n_weights_per_dim)
        self._basis = self._buffer[layout.basis].reshape(K.N_BASIS_ROWS, self.n_weights_per_dim)
        self._pack_parameters(execution_time, dt, n_sub)
        # row views for the step's return values (enum indexing is slow on the Python side)
        self._y = self._state[K.StateRow.Y]
        self._z = self._state[K.StateRow.Z]
        self._yd = self._state[K.StateRow.YD]
        self._goal = self._state[K.StateRow.GOAL]
        self._shape = (self.n_dims,)
        self._no_coupling = np.zeros((2, self.n_dims))
        self._coupling_buffer = np.zeros((2, self.n_dims))
        self.start_y = np.zeros(self.n_dims)
        self.start_yd = np.zeros(self.n_dims)
        self.goal_y = np.ones(self.n_dims)
        self.reset()

    # -- parameters --------------------------------------------------------------------
    @property
    def centers(self) -> NDArray[np.float64]:
        """RBF centres along the phase (read-only view)."""
        view = self._basis[0].view()
        view.flags.writeable = False
        return view

    @property
    def widths(self) -> NDArray[np.float64]:
        """RBF widths h_i (read-only view)."""
        view = self._basis[1].view()
        view.flags.writeable = False
        return view

    @property
    def kernel_buffer(self) -> NDArray[np.float64]:
        """The packed float buffer the compiled step works on (live, not a copy).

        For compiled code that composes :func:`comotion.dmp.kernels.dmp_step` (e.g. the
        cooperative DMPs); its layout is :func:`comotion.dmp.kernels.packed_layout`.
        """
        return self._buffer

    def _check_position(self, name: str, value: ArrayLike) -> NDArray[np.float64]:
        return check_array(name, value, shape=self._shape).copy()

    # -- imitation ---------------------------------------------------------------------
    def imitate(
        self,
        T: ArrayLike,
        Y: ArrayLike,
        regularization_coefficient: float = 0.0,
        allow_final_velocity: bool = False,
        end_at_goal: bool = False,
    ) -> DMP:
        """Fit the weights to a demonstration ``Y`` (n_steps, n_dims) sampled at times ``T``.

        Sets start, goal (last sample) and the execution time (``T[-1] - T[0]``), then solves
        the least-squares problem on ``f_target = tau^2 ydd - alpha_z (beta_z (g - y) - tau yd)``
        with velocities and accelerations by second-order finite differences. Unless
        ``allow_final_velocity``, the demonstration is taken to end at rest.

        With ``end_at_goal`` the fit is constrained so that :meth:`open_loop` ends on the goal
        at the execution time (to rounding; at this ``dt_`` and integrator). Without it the
        rollout ends where the fit leaves it: the phase is still ``exp(-alpha_x)`` at the
        execution time, so the forcing term has not vanished, and the velocity set to zero at
        the last sample gives a target acceleration there that the basis cannot follow (e.g.
        0.6 mm off for the 1.4 s reach of docs/data.md, 1.3 cm for a demonstration that does
        not end at rest). That end error carries over unchanged (or scaled, see
        :func:`comotion.dmp.retarget`) to any new start and goal, because the system is
        linear and the start's transient has decayed by the execution time. Default False:
        the reproductions' DMPs.

        Returns
        -------
        self : DMP
        """
        T, Y = check_trajectory(T, Y, min_samples=self.n_weights_per_dim, n_dims=self.n_dims)
        if len(T) < 3:
            raise InvalidInputError(f"T and Y need at least 3 samples, got {len(T)}")
        regularization_coefficient = check_number(
            "regularization_coefficient", regularization_coefficient, minimum=0.0)
        tau, n_sub = self._demonstration_timing(T)
        yd = np.gradient(Y, T, axis=0, edge_order=2)
        if not allow_final_velocity:
            yd[-1] = 0.0
        ydd = np.gradient(yd, T, axis=0, edge_order=2)
        goal = Y[-1]
        f_target = tau**2 * ydd - self.alpha_z * (self.beta_z * (goal - Y) - tau * yd)
        self._adopt_demonstration(T, f_target, regularization_coefficient, (tau, n_sub),
                                  (Y[0], yd[0]), goal, bool(end_at_goal))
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
        """Advance one control period ``dt`` from the measured state.

        Parameters
        ----------
        last_y, last_yd : array-like, shape (n_dims,)
            Current position (m) and velocity (m/s), e.g. what the last step returned or what the
            robot measured.
        coupling_term : object with ``coupling(y, yd) -> (cd, cdd)``, optional
            Adds ``cd`` at the velocity level and ``cdd`` at the acceleration level.
        velocity_coupling, acceleration_coupling : array-like, shape (n_dims,), optional
            Inputs C and C_a, m, added directly (on top of ``coupling_term``'s).

        Returns
        -------
        y, yd : ndarray, shape (n_dims,)
            Position and velocity at ``t + dt``.
        """
        y_in, yd_in = check_state_vectors(last_y, last_yd, self._shape)
        coupling = self._no_coupling
        if coupling_term is not None or velocity_coupling is not None or (
            acceleration_coupling is not None
        ):
            coupling = self._gather_coupling(
                y_in, yd_in, coupling_term, velocity_coupling, acceleration_coupling
            )
        status = K.dmp_step(self._buffer, y_in, yd_in, coupling, self.n_dims,
                            self.n_weights_per_dim)
        check_step_status(status)
        return self._y.copy(), self._yd.copy()

    def _gather_coupling(
        self,
        y: NDArray[np.float64],
        yd: NDArray[np.float64],
        coupling_term: CouplingTerm | None,
        velocity_coupling: ArrayLike | None,
        acceleration_coupling: ArrayLike | None,
    ) -> NDArray[np.float64]:
        buffer = self._coupling_buffer
        buffer[...] = 0.0
        if coupling_term is not None:
            cd, cdd = coupling_term.coupling(y, yd)
            buffer[0] += cd
            buffer[1] += cdd
        if velocity_coupling is not None:
            buffer[0] += velocity_coupling
        if acceleration_coupling is not None:
            buffer[1] += acceleration_coupling
        return buffer

    def _rollout(self, n_steps: int) -> NDArray[np.float64]:
        Y = np.empty((n_steps + 1, self.n_dims))
        YD = np.empty_like(Y)
        check_step_status(K.dmp_rollout(self._buffer, self.n_dims, self.n_weights_per_dim,
                                         n_steps, Y, YD))
        return Y

    def __repr__(self) -> str:
        return (f"DMP(n_dims={self.n_dims}, execution_time={self.execution_time_:g},"
                f" dt={self.dt_:g}, n_weights_per_dim={self.n_weights_per_dim},"
                f" integrator={self.integrator!r})")


"""The time-based DMP with a moving linear goal and a sigmoidal canonical system (K1)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._errors import InvalidInputError
from ..validation import check_array, check_int, check_number, check_positive, check_trajectory
from . import kernels as K
from ._base import DMPBase, check_execution_time
from ._basis import fit_weights
from ._common import check_run_steps, check_state_vectors, check_step_count, check_step_status
from ._coupling import CouplingTerm
from ._stability import plan_sub_steps, stable_step_bound

__all__ = ["TimeDMP", "sigmoid_phase"]


def sigmoid_phase(t: ArrayLike, execution_time: float, alpha_xi: float
                  ) -> NDArray[np.float64]:
    """Sigmoidal canonical system of K1 in closed form, ``xi(0) = 1``, centred at
    ``execution_time`` T.

    Solves ``dxi/dt = -alpha_xi e^{alpha_xi (T - t)} / (1 + e^{alpha_xi (T - t)})^2``.
    """
    t = check_array("t", t)
    duration = check_execution_time(execution_time)
    alpha_xi = check_number("alpha_xi", alpha_xi, minimum=0.0, exclusive_minimum=True)
    offset = 1.0 - 1.0 / (1.0 + np.exp(-alpha_xi * duration))
    return 1.0 / (1.0 + np.exp(-alpha_xi * (duration - t))) + offset


class TimeDMP(DMPBase):
    """Time-based DMP of Kulvicius et al. (K1)::

        dz/dt = alpha (beta (r - y) - z) + f + C_a
        dy/dt = z
        dr/dt = (g - s) / T  for t <= T, else 0       (r(0) = s)
        f = alpha_w xi(t) sum_i psi_i w_i / sum_i psi_i
        psi_i = exp(-(t/T - c_i)^2 / (2 sigma_i^2))

    Time is in the DMP's own unit: seconds with the defaults, or samples when ``dt = 1`` (the
    K paper's gains are per sample; see :mod:`comotion.experiments.k_dmp`).

    Parameters
    ----------
    n_dims : int
    execution_time : float, default=5.0
        Movement duration T.
    dt : float, default=0.005
        Control period (the paper samples at 200 Hz).
    n_weights_per_dim : int, default=10
        Kernels evenly spaced over normalised time [0, 1].
    int_dt : float, optional
        Integration step, s; the period is split into ``max(1, round(dt / int_dt))``
        sub-steps, also after ``dt_`` is set; refused at or above the stability bound
        :meth:`stable_step_bound`. Default None: the fewest sub-steps that keep
        ``STABILITY_MARGIN`` below the bound.
    alpha, beta : float, default=0.75 and alpha / 4
    alpha_xi : float, default=1.0
        Steepness of the sigmoidal canonical system.
    alpha_w : float, default=1.0
        Scaling of all weights.
    sigma : float, optional
        Kernel width in normalised time; default half the kernel spacing (chosen: the paper does
        not state it).

    Attributes
    ----------
    execution_time_ : float
        Movement duration T (settable; takes effect at the next step).
    dt_ : float
        Control period (settable; takes effect at the next step).
    n_steps : int
        Control periods of one :meth:`open_loop`, ``round(execution_time_ / dt_)``.

    Notes
    -----
    The contract is :class:`comotion.dmp.DMP`'s (``execution_time_``, ``dt_``, ``n_steps``,
    keyword-only ``configure`` that never resets, ``reset``, ``step``, ``open_loop``). K1's
    gains ``alpha``/``beta`` correspond to movement_primitives' ``alpha_y``/``beta_y``; the
    time DMP has no velocity-level coupling input.
    """

    _T = K.TimeParam.T.value
    _TAU = K.TimeParam.EXECUTION_TIME.value
    _DT = K.TimeParam.DT.value
    _N_SUB = K.TimeParam.N_SUB.value
    _STATE_VECTORS = ("start_y", "goal_y")

    def __init__(
        self,
        n_dims: int,
        execution_time: float = 5.0,
        dt: float = 0.005,
        n_weights_per_dim: int = 10,
        int_dt: float | None = None,
        *,
        alpha: float = 0.75,
        beta: float | None = None,
        alpha_xi: float = 1.0,
        alpha_w: float = 1.0,
        sigma: float | None = None,
    ) -> None:
        self.n_dims = check_int("n_dims", n_dims, minimum=1)
        execution_time, dt = self._check_sizes_and_periods(n_weights_per_dim, execution_time,
                                                           dt, int_dt)
        self.alpha = check_positive("alpha", alpha)
        self.beta = self.alpha / 4.0 if beta is None else check_positive("beta", beta)
        n_sub = self._plan_sub_steps(dt, execution_time)
        self.alpha_xi = check_positive("alpha_xi", alpha_xi)
        self.alpha_w = check_number("alpha_w", alpha_w)
        centers = np.linspace(0.0, 1.0, self.n_weights_per_dim)
        spacing = 1.0 / max(1, self.n_weights_per_dim - 1)
        self.sigma = 0.5 * spacing if sigma is None else check_positive("sigma", sigma)
        self._basis = np.vstack([centers, np.full(self.n_weights_per_dim, self.sigma)])
        self._weights = np.zeros((self.n_dims, self.n_weights_per_dim))
        self._params = np.zeros(K.N_TIME_PARAMS)
        self._params[K.TimeParam.ALPHA] = self.alpha
        self._params[K.TimeParam.BETA] = self.beta
        self._params[K.TimeParam.ALPHA_XI] = self.alpha_xi
        self._params[K.TimeParam.ALPHA_W] = self.alpha_w
        self._params[K.TimeParam.EXECUTION_TIME] = execution_time
        self._params[K.TimeParam.DT] = dt
        self._params[K.TimeParam.N_SUB] = n_sub
        self._state = np.zeros((K.N_TIME_STATE_ROWS, self.n_dims))
        # row views for the step's return values (enum indexing is slow on the Python side)
        self._y_row = self._state[K.TimeStateRow.Y]
        self._yd_row = self._state[K.TimeStateRow.Z]
        self._zeros = np.zeros(self.n_dims)
        self._acceleration = np.zeros(self.n_dims)
        self.start_y = np.zeros(self.n_dims)
        self.goal_y = np.zeros(self.n_dims)
        self.reset()

    def stable_step_bound(self) -> float:
        """Largest stable integration sub-step, s (semi-implicit Euler at alpha, beta; the
        time DMP's dynamics do not scale with the execution time)."""
        return stable_step_bound(self.alpha * self.beta, self.alpha, 1.0, "euler")

    def _plan_sub_steps(self, dt: float, execution_time: float) -> int:
        # no dt < execution_time check: the execution time is only the moving goal's ramp
        what = f"semi-implicit Euler at alpha={self.alpha:g}, beta={self.beta:g}"
        n_sub = plan_sub_steps(dt, self.int_dt, None, self.stable_step_bound(), what)
        check_step_count("execution_time", execution_time, dt, n_sub)
        return n_sub

    @property
    def goal_path(self) -> NDArray[np.float64]:
        """Current value of the moving goal r (copy)."""
        return self._state[K.TimeStateRow.GOAL_PATH].copy()

    def kernel_blocks(self) -> tuple[NDArray[np.float64], ...]:
        """Copies of the compiled kernels' blocks ``(params, state, weights, basis)``.

        For compiled code that composes :func:`comotion.dmp.kernels.time_dmp_integrate` (e.g.
        the interaction learner); the layouts are :class:`comotion.dmp.kernels.TimeParam` and
        :class:`comotion.dmp.kernels.TimeStateRow`.
        """
        return self._params.copy(), self._state.copy(), self._weights.copy(), self._basis.copy()

    def configure(
        self,
        *,
        start_y: ArrayLike | None = None,
        goal_y: ArrayLike | None = None,
        execution_time: float | None = None,
    ) -> None:
        """Set start, goal or execution time (all validated before any change).

        Never resets the current state (:meth:`reset` does): a new ``start_y`` applies from
        the next :meth:`reset` (or :meth:`open_loop`), ``goal_y`` and ``execution_time`` from
        the next step.
        """
        n = (self.n_dims,)
        new_start = None if start_y is None else check_array("start_y", start_y, shape=n)
        new_goal = None if goal_y is None else check_array("goal_y", goal_y, shape=n)
        new_time = None if execution_time is None else check_execution_time(execution_time)
        if new_time is not None:
            check_step_count("execution_time", new_time, self.dt_, self.n_sub_steps)
        if new_start is not None:
            self.start_y = new_start.copy()
        if new_goal is not None:
            self.goal_y = new_goal.copy()
            self._state[K.TimeStateRow.GOAL] = self.goal_y
        if new_time is not None:
            self._params[K.TimeParam.EXECUTION_TIME] = new_time

    def reset(self) -> None:
        """t = 0, y = r = s, velocity 0."""
        self._params[K.TimeParam.T] = 0.0
        self._state[...] = 0.0
        self._state[K.TimeStateRow.Y] = self.start_y
        self._state[K.TimeStateRow.GOAL_PATH] = self.start_y
        self._state[K.TimeStateRow.START] = self.start_y
        self._state[K.TimeStateRow.GOAL] = self.goal_y

    def moving_goal(self, T: ArrayLike) -> NDArray[np.float64]:
        """The linear moving goal r(t) at times ``T``, shape (len(T), n_dims)."""
        T = check_array("T", T, ndim=1)
        fraction = np.clip(T / self.execution_time_, 0.0, 1.0)[:, np.newaxis]
        return self.start_y + fraction * (self.goal_y - self.start_y)

    def forcing_features(self, T: ArrayLike) -> NDArray[np.float64]:
        """Features ``alpha_w xi(t) psi_i / sum psi``, shape (len(T), n_weights)."""
        T = check_array("T", T, ndim=1)
        s = T / self.execution_time_
        psi = np.exp(-((s[:, None] - self._basis[0][None, :]) ** 2) / (2.0 * self.sigma**2))
        xi = sigmoid_phase(T, self.execution_time_, self.alpha_xi)
        return self.alpha_w * xi[:, None] * psi / psi.sum(axis=1, keepdims=True)

    def imitate(self, T: ArrayLike, Y: ArrayLike, regularization_coefficient: float = 0.0
                ) -> TimeDMP:
        """Fit weights to a demonstration; sets start, goal and duration from it. Returns self."""
        T, Y = check_trajectory(T, Y, min_samples=max(3, self.n_weights_per_dim),
                                n_dims=self.n_dims)
        regularization_coefficient = check_number(
            "regularization_coefficient", regularization_coefficient, minimum=0.0)
        T = T - T[0]
        execution_time = check_execution_time(T[-1])
        # everything is checked: now the state changes (the moving goal below reads it)
        self._params[K.TimeParam.EXECUTION_TIME] = execution_time
        self.start_y, self.goal_y = Y[0].copy(), Y[-1].copy()
        yd = np.gradient(Y, T, axis=0, edge_order=2)
        ydd = np.gradient(yd, T, axis=0, edge_order=2)
        r = self.moving_goal(T)
        f_target = ydd - self.alpha * (self.beta * (r - Y) - yd)
        self._weights[...] = fit_weights(self.forcing_features(T), f_target,
                                         regularization_coefficient)
        self.reset()
        return self

    def step(
        self,
        last_y: ArrayLike,
        last_yd: ArrayLike,
        coupling_term: CouplingTerm | None = None,
        *,
        acceleration_coupling: ArrayLike | None = None,
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Advance one period from (last_y, last_yd) with an acceleration-level input.

        The time DMP has no velocity-level input: a ``coupling_term`` must return zeros as its
        first element. Returns ``(y, yd)`` at ``t + dt``.
        """
        y_in, yd_in = check_state_vectors(last_y, last_yd, (self.n_dims,))
        acceleration = self._zeros
        if coupling_term is not None or acceleration_coupling is not None:
            acceleration = self._acceleration
            acceleration[...] = 0.0
            if coupling_term is not None:
                cd, cdd = coupling_term.coupling(y_in, yd_in)
                if np.any(np.asarray(cd) != 0.0):
                    raise InvalidInputError(
                        "coupling_term must return zero velocity coupling for a TimeDMP"
                    )
                acceleration += cdd
            if acceleration_coupling is not None:
                acceleration += acceleration_coupling
        status = K.time_dmp_step(self._params, self._state, self._weights, self._basis, y_in,
                                 yd_in, acceleration)
        check_step_status(status)
        return self._y_row.copy(), self._yd_row.copy()

    def open_loop(self, run_t: float | None = None
                  ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Roll out from the start for ``run_t`` (default: the duration). Returns ``(T, Y)``."""
        T, Y, _, _ = self.rollout(run_t)
        return T, Y

    def rollout(self, run_t: float | None = None) -> tuple[NDArray[np.float64], ...]:
        """Like :meth:`open_loop` but also returns velocities and the moving goal: T, Y, YD, R."""
        n_steps = check_run_steps(run_t, self.execution_time_, self.dt_, self.n_sub_steps)
        self.reset()
        Y = np.empty((n_steps + 1, self.n_dims))
        YD = np.empty_like(Y)
        R = np.empty_like(Y)
        check_step_status(K.time_dmp_rollout(self._params, self._state, self._weights,
                                             self._basis, n_steps, Y, YD, R))
        return np.arange(n_steps + 1) * self.dt_, Y, YD, R

    def __repr__(self) -> str:
        return (f"TimeDMP(n_dims={self.n_dims}, execution_time={self.execution_time_:g},"
                f" dt={self.dt_:g}, n_weights_per_dim={self.n_weights_per_dim})")


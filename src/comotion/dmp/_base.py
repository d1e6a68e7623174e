"""What the comotion DMPs share, written once.

:class:`DMPBase` (every DMP: :class:`~comotion.dmp.DMP`, :class:`~comotion.dmp.CartesianDMP`,
:class:`~comotion.dmp.TimeDMP`) holds the settable ``execution_time_`` and ``dt_`` over the
compiled ``params`` block, the sub-step plan, the weights and the persistence (``get_params``,
``to_dict``, ``from_dict``). :class:`PhaseDMPBase` adds what the two DMPs on the G1 phase share:
gains, phase basis, ``configure``, ``reset``, ``forcing_features`` and the coupled rollout.
The step itself stays in each class: it is the hot path, one compiled call each.
"""

from __future__ import annotations

import inspect
import math
from abc import ABC, abstractmethod
from collections.abc import Mapping
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..validation import (
    check_array,
    check_choice,
    check_int,
    check_number,
    check_positive,
    check_state,
)
from . import kernels as K
from ._basis import (
    check_alpha_x,
    exponential_phase_basis,
    fit_weights,
    fit_weights_ending_at,
    normalized_rbf,
)
from ._common import check_run_steps, check_step_count, check_step_status
from ._coupling import CouplingTerm
from ._stability import INTEGRATORS, plan_sub_steps, stable_step_bound

__all__ = ["DMPBase", "PhaseDMPBase", "check_execution_time"]

# get_params' attribute of a constructor argument, where the two names differ
_PARAM_ATTRIBUTES = {"execution_time": "execution_time_", "dt": "dt_"}


def check_execution_time(value: Any) -> float:
    """The execution time (duration) of a DMP, a positive number, s."""
    return check_positive("execution_time", value)


class DMPBase(ABC):
    """Parameters, sub-steps, weights and persistence of a DMP over its compiled blocks.

    A subclass sets the ``params`` indices of its kernels' layout (plain ints: indexing with
    an enum member costs ~0.5 us on the Python side), the start and goal attributes that
    :meth:`to_dict` saves, and ``_plan_sub_steps``; its constructor's arguments are
    :meth:`get_params` (scikit-learn's rule) and must each be an attribute of the same name
    (``execution_time_`` and ``dt_`` for ``execution_time`` and ``dt``). It also provides
    ``configure`` (keyword-only; the setter of ``execution_time_`` calls it, so it is
    abstract here), ``reset`` and ``step`` (:class:`PhaseDMPBase` has the first two for the
    phase DMPs; each concrete DMP its own ``step``, whose signature is its own).
    """

    _T: ClassVar[int]
    _TAU: ClassVar[int]
    _DT: ClassVar[int]
    _N_SUB: ClassVar[int]
    _STATE_VECTORS: ClassVar[tuple[str, ...]]
    _PARAM_NAMES: ClassVar[tuple[str, ...]] = ()

    n_weights_per_dim: int
    int_dt: float | None
    _params: NDArray[np.float64]
    _weights: NDArray[np.float64]

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        cls._PARAM_NAMES = tuple(inspect.signature(cls.__init__).parameters)[1:]

    def _check_sizes_and_periods(
        self, n_weights_per_dim: int, execution_time: float, dt: float, int_dt: float | None
    ) -> tuple[float, float]:
        """Validate and keep ``n_weights_per_dim`` and ``int_dt``; return the checked
        ``execution_time`` and ``dt``, s."""
        self.n_weights_per_dim = check_int("n_weights_per_dim", n_weights_per_dim, minimum=1)
        execution_time = check_execution_time(execution_time)
        dt = check_positive("dt", dt)
        self.int_dt = None if int_dt is None else check_positive("int_dt", int_dt)
        return execution_time, dt

    @abstractmethod
    def configure(self, **changes: Any) -> Any:
        """Change parameters between runs without resetting the state (keyword-only)."""

    @abstractmethod
    def _plan_sub_steps(self, dt: float, execution_time: float) -> int:
        """Integration sub-steps per control period ``dt`` for ``execution_time`` (s)."""

    # -- parameters --------------------------------------------------------------------
    @property
    def execution_time_(self) -> float:
        """Duration of the movement, s; settable, same as ``configure(execution_time=...)``."""
        return float(self._params[self._TAU])

    @execution_time_.setter
    def execution_time_(self, value: float) -> None:
        self.configure(execution_time=value)

    @property
    def dt_(self) -> float:
        """Control period of :meth:`step` and :meth:`open_loop`, s; settable.

        A new ``dt_`` takes effect at the next step. ``int_dt`` is kept: the period is split
        into ``max(1, round(dt_ / int_dt))`` sub-steps of ``dt_ / n_sub`` each.
        """
        return float(self._params[self._DT])

    @dt_.setter
    def dt_(self, value: float) -> None:
        dt = check_positive("dt", value)
        self._params[self._N_SUB] = self._plan_sub_steps(dt, self.execution_time_)
        self._params[self._DT] = dt

    @property
    def n_sub_steps(self) -> int:
        """Integration sub-steps per control period."""
        return int(self._params[self._N_SUB])

    @property
    def n_steps(self) -> int:
        """Number of control periods of one :meth:`open_loop` over the execution time."""
        return int(round(self.execution_time_ / self.dt_))

    @property
    def t(self) -> float:
        """Time of the current state, s."""
        return float(self._params[self._T])

    # -- weights -----------------------------------------------------------------------
    @property
    def weights(self) -> NDArray[np.float64]:
        """Forcing-term weights, shape (n_dims, n_weights_per_dim); (6, n_weights_per_dim)
        for a :class:`~comotion.dmp.CartesianDMP`."""
        return self._weights

    @weights.setter
    def weights(self, value: ArrayLike) -> None:
        self._weights[...] = check_array("weights", value, shape=self._weights.shape)

    def get_weights(self) -> NDArray[np.float64]:
        """Weights flattened to shape (weights.size,) (movement_primitives API)."""
        return self._weights.ravel().copy()

    def set_weights(self, weights: ArrayLike) -> None:
        """Set weights from a flat array of shape (weights.size,)."""
        flat = check_array("weights", weights, shape=(self._weights.size,))
        self._weights[...] = flat.reshape(self._weights.shape)

    # -- persistence -------------------------------------------------------------------
    def get_params(self, deep: bool = True) -> dict[str, Any]:
        """Constructor arguments (scikit-learn's meaning; a DMP holds no sub-estimators)."""
        return {name: getattr(self, _PARAM_ATTRIBUTES.get(name, name))
                for name in self._PARAM_NAMES}

    def to_dict(self) -> dict[str, Any]:
        """Constructor arguments, weights, start and goal: the state :meth:`from_dict` needs."""
        vectors = {name: getattr(self, name).copy() for name in self._STATE_VECTORS}
        return {**self.get_params(), "weights": self._weights.copy(), **vectors}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Any:
        """Rebuild (reset to its start) a DMP from :meth:`to_dict` output, validating it."""
        state = check_state(cls.__name__, data,
                            (*cls._PARAM_NAMES, "weights", *cls._STATE_VECTORS))
        params = {name: state[name] for name in cls._PARAM_NAMES}
        rows = cls._checked_weight_rows(params)
        params["n_weights_per_dim"] = check_int("n_weights_per_dim",
                                                params["n_weights_per_dim"], minimum=1)
        # checked against the stored array before the constructor allocates the weights
        weights = check_array("weights", state["weights"],
                              shape=(rows, params["n_weights_per_dim"]))
        dmp = cls(**params)
        dmp.weights = weights
        dmp.configure(**{name: state[name] for name in cls._STATE_VECTORS})
        dmp.reset()
        return dmp

    @classmethod
    def _checked_weight_rows(cls, params: dict[str, Any]) -> int:
        """Rows of the stored weights: ``n_dims``, validated in ``params``."""
        params["n_dims"] = check_int("n_dims", params["n_dims"], minimum=1)
        return int(params["n_dims"])


class PhaseDMPBase(DMPBase):
    """The parts of :class:`~comotion.dmp.DMP` and :class:`~comotion.dmp.CartesianDMP` that
    do not depend on what is moved (positions, or poses): gains, phase and its basis, the
    execution time's sub-step plan and stability bound, ``configure``, ``reset``, the
    regression features and the coupled rollout.

    A subclass provides the views ``_y``, ``_z`` (tau times the velocity), ``_yd``, ``_goal``
    of its state block, ``_check_position`` (the check of a start or goal) and ``_rollout``
    (the compiled loop).
    """

    _T = K.Param.T.value
    _TAU = K.Param.TAU.value
    _DT = K.Param.DT.value
    _N_SUB = K.Param.N_SUB.value
    _STATE_VECTORS = ("start_y", "start_yd", "goal_y")

    # set by the subclass's constructor: n_dims, start_y, start_yd, goal_y, the blocks
    # _state and _basis, and the views _y, _z, _yd, _goal of _state
    n_dims: int
    _state: NDArray[np.float64]
    _basis: NDArray[np.float64]

    def _check_gains(
        self, alpha_z: float, beta_z: float | None, alpha_x: float, integrator: str
    ) -> None:
        self.alpha_z = check_positive("alpha_z", alpha_z)
        self.beta_z = self.alpha_z / 4.0 if beta_z is None else check_positive("beta_z", beta_z)
        self.alpha_x = check_alpha_x(alpha_x)
        self.integrator = check_choice("integrator", integrator, INTEGRATORS)

    def _pack_parameters(self, execution_time: float, dt: float, n_sub: int) -> None:
        """Write the gains, the timing and the phase basis into the compiled blocks."""
        centers, widths = exponential_phase_basis(self.n_weights_per_dim, self.alpha_x)
        self._basis[K.BasisRow.CENTERS] = centers
        self._basis[K.BasisRow.WIDTHS] = widths
        self._params[K.Param.ALPHA_Z] = self.alpha_z
        self._params[K.Param.BETA_Z] = self.beta_z
        self._params[K.Param.ALPHA_X] = self.alpha_x
        self._params[K.Param.DT] = dt
        self._params[K.Param.N_SUB] = n_sub
        self._params[K.Param.METHOD] = (K.Integrator.EULER if self.integrator == "euler"
                                        else K.Integrator.RK4)
        self._params[K.Param.TAU] = execution_time
        self._params[K.Param.CARRIED_HI] = self._params[K.Param.CARRIED_LO] = 0.0

    def stable_step_bound(self, execution_time: float | None = None) -> float:
        """Largest stable integration sub-step, s, of this DMP's gains and integrator at
        ``execution_time`` (default: the current one); see :mod:`comotion.dmp`. (A
        CartesianDMP's position and orientation share the gains, so one bound holds for
        both.)"""
        tau = (self.execution_time_ if execution_time is None
               else check_execution_time(execution_time))
        return stable_step_bound(self.alpha_z * self.beta_z, self.alpha_z, tau, self.integrator)

    def _plan_sub_steps(self, dt: float, execution_time: float) -> int:
        what = f"{self.integrator!r} at alpha_z={self.alpha_z:g}, beta_z={self.beta_z:g}"
        n_sub = plan_sub_steps(dt, self.int_dt, execution_time,
                               self.stable_step_bound(execution_time), what)
        check_step_count("execution_time", execution_time, dt, n_sub)
        return n_sub

    def _demonstration_timing(self, T: NDArray[np.float64]) -> tuple[float, int]:
        """The execution time ``T[-1] - T[0]`` (s) of a demonstration sampled at times ``T``
        and its sub-steps at the current ``dt_``, refused as ``configure(execution_time=...)``
        refuses it; changes nothing (``imitate`` applies both with
        :meth:`_set_execution_time` once every input is checked)."""
        tau = check_execution_time(T[-1] - T[0])
        return tau, self._plan_sub_steps(self.dt_, tau)

    def _set_execution_time(self, execution_time: float, n_sub: int) -> None:
        """Write a checked execution time (s) and its planned sub-steps."""
        self._params[K.Param.TAU] = execution_time
        self._params[K.Param.N_SUB] = n_sub

    def _adopt_demonstration(self, T: NDArray[np.float64], f_target: NDArray[np.float64],
                             regularization_coefficient: float, timing: tuple[float, int],
                             start: tuple[NDArray[np.float64], NDArray[np.float64]],
                             goal: NDArray[np.float64], end_at_goal: bool = False) -> None:
        """The end of ``imitate``, inputs all checked: the execution time and sub-steps of
        ``timing``, weights fitted to ``f_target`` at times ``T``, the ``start`` (position,
        velocity) and ``goal`` of the demonstration, then a reset.

        With ``end_at_goal`` the position weights (the first ``len(position)`` rows; a
        CartesianDMP's x, y, z) are fitted under the condition that the open-loop rollout
        at the execution time ends on the goal (:meth:`_end_response`)."""
        self._set_execution_time(*timing)
        features = self.forcing_features(T)
        self._weights[...] = fit_weights(features, f_target, regularization_coefficient)
        if end_at_goal:
            n = self._n_position_dims
            sensitivity, free_end = self._end_response(start[0][:n], start[1][:n], goal[:n])
            self._weights[:n] = fit_weights_ending_at(features, f_target[:, :n], sensitivity,
                                                      goal[:n] - free_end,
                                                      regularization_coefficient)
        self.start_y, self.start_yd = start[0].copy(), start[1].copy()
        self.goal_y = goal.copy()
        self.reset()

    _n_position_dims: int  # rows of the weights that act on positions (m)

    def _end_response(self, start: NDArray[np.float64], start_yd: NDArray[np.float64],
                      goal: NDArray[np.float64]) -> tuple[NDArray[np.float64],
                                                          NDArray[np.float64]]:
        """How the final position of an open-loop rollout depends on the weights.

        The position system is linear in the weights: its final position (after
        ``n_steps`` control periods, the same compiled integrator, gains, phase and
        sub-steps) is ``free_end + sensitivity @ w`` per DOF. Both come from two compiled
        rollouts: one of ``n_weights`` probe DOFs at rest at 0 with unit weights (the
        sensitivity), one of the DOFs from ``start`` to ``goal`` without weights (m).
        """
        m = self.n_weights_per_dim
        sensitivity = self._probe_rollout(np.eye(m), np.zeros(m), np.zeros(m), np.zeros(m))
        free_end = self._probe_rollout(np.zeros((len(start), m)), start, start_yd, goal)
        return sensitivity, free_end

    def _probe_rollout(self, weights: NDArray[np.float64], start: NDArray[np.float64],
                       start_yd: NDArray[np.float64], goal: NDArray[np.float64]
                       ) -> NDArray[np.float64]:
        """Final positions of a phase-DMP rollout with this DMP's parameters and basis."""
        n, m = weights.shape
        layout = K.packed_layout(n, m)
        buffer = np.zeros(layout.size)
        buffer[layout.params] = self._params
        buffer[K.Param.T], buffer[K.Param.X] = 0.0, 1.0
        state = buffer[layout.state].reshape(K.N_STATE_ROWS, n)
        state[K.StateRow.Y] = start
        state[K.StateRow.Z] = self.execution_time_ * start_yd
        state[K.StateRow.YD] = start_yd
        state[K.StateRow.GOAL] = goal
        buffer[layout.weights] = weights.ravel()
        basis = buffer[layout.basis].reshape(K.N_BASIS_ROWS, m)
        basis[K.BasisRow.CENTERS] = self._basis[K.BasisRow.CENTERS]
        basis[K.BasisRow.WIDTHS] = self._basis[K.BasisRow.WIDTHS]
        Y = np.empty((self.n_steps + 1, n))
        check_step_status(K.dmp_rollout(buffer, n, m, self.n_steps, Y, np.empty_like(Y)))
        return Y[-1].copy()

    @property
    def phase(self) -> float:
        """Current value of the phase x."""
        return float(self._params[K.Param.X])

    @abstractmethod
    def _check_position(self, name: str, value: ArrayLike) -> NDArray[np.float64]:
        """``value`` checked as one position (or pose) of this DMP, named ``name``."""

    # -- configuration -----------------------------------------------------------------
    def configure(
        self,
        *,
        t: float | None = None,
        start_y: ArrayLike | None = None,
        start_yd: ArrayLike | None = None,
        goal_y: ArrayLike | None = None,
        execution_time: float | None = None,
    ) -> None:
        """Change start, goal or execution time; all inputs are validated before any change.

        Like every comotion DMP, ``configure`` never resets the current state (:meth:`reset`
        does): a new ``start_y``/``start_yd`` applies from the next :meth:`reset` (or
        :meth:`open_loop`), a new ``goal_y`` and ``execution_time`` from the next step. ``t``
        sets the time (and phase) of the current state. Mid-movement a new ``execution_time``
        keeps the phase and continues it at the new rate. A CartesianDMP's poses are (x, y,
        z, qw, qx, qy, qz) with a unit quaternion (to 1e-6; normalised exactly); either sign
        of a goal quaternion is the same goal.
        """
        new_start = None if start_y is None else self._check_position("start_y", start_y)
        new_start_yd = None if start_yd is None else check_array(
            "start_yd", start_yd, shape=self._yd.shape)
        new_goal = None if goal_y is None else self._check_position("goal_y", goal_y)
        new_tau = None if execution_time is None else check_execution_time(execution_time)
        new_t = None if t is None else check_number("t", t, minimum=0.0)
        new_timing = None if new_tau is None else (new_tau,
                                                    self._plan_sub_steps(self.dt_, new_tau))
        if new_start is not None:
            self.start_y = new_start
        if new_start_yd is not None:
            self.start_yd = new_start_yd.copy()
        if new_goal is not None:
            self.goal_y = new_goal
            self._goal[...] = new_goal
        if new_timing is not None:
            self._set_execution_time(*new_timing)
        if new_t is not None:
            self._params[K.Param.T] = new_t
            self._params[K.Param.X] = math.exp(-self.alpha_x * new_t / self.execution_time_)

    def reset(self) -> None:
        """Return to the start state: t = 0, x = 1, y = start_y, dy/dt = start_yd."""
        self._params[K.Param.T] = 0.0
        self._params[K.Param.X] = 1.0
        self._state[...] = 0.0
        self._y[...] = self.start_y
        self._z[...] = self.execution_time_ * self.start_yd
        self._yd[...] = self.start_yd
        self._goal[...] = self.goal_y

    # -- imitation and execution -------------------------------------------------------
    def forcing_features(self, T: ArrayLike) -> NDArray[np.float64]:
        """Regression features ``x(t) psi_i(x(t)) / sum psi(x(t))``, shape (len(T), n_weights)."""
        T = check_array("T", T, ndim=1)
        phase = np.exp(-self.alpha_x * (T - T[0]) / self.execution_time_)
        return phase[:, np.newaxis] * normalized_rbf(phase, self._basis[0], self._basis[1])

    @abstractmethod
    def _rollout(self, n_steps: int) -> NDArray[np.float64]:
        """The open-loop rollout of ``n_steps`` control periods from the current state."""

    def open_loop(
        self, run_t: float | None = None, coupling_term: CouplingTerm | None = None
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Roll out from the start state for ``run_t`` seconds (default: the execution time).

        Without a coupling term the whole rollout runs in one compiled loop. The DMP is reset
        first and left at the final state.

        Returns
        -------
        T : ndarray, shape (n_steps + 1,)
            Times, s, from 0.
        Y : ndarray, shape (n_steps + 1, n_dims)
            Positions, m (a CartesianDMP's: poses (x, y, z, qw, qx, qy, qz)).
        """
        n_steps = check_run_steps(run_t, self.execution_time_, self.dt_, self.n_sub_steps)
        self.reset()
        T = np.arange(n_steps + 1) * self.dt_
        if coupling_term is None:
            return T, self._rollout(n_steps)
        Y = np.empty((n_steps + 1, self.n_dims))
        y, yd = self.start_y.copy(), self.start_yd.copy()
        Y[0] = y
        for k in range(n_steps):
            y, yd = self.step(y, yd, coupling_term)
            Y[k + 1] = y
        return T, Y

"""The learned coupling term F_c encoded on radial basis functions along a phase (G4, eqs 26-29)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._errors import InvalidInputError
from ..dmp import DMP, check_alpha_x, exponential_phase_basis, fit_weights, normalized_rbf
from ..validation import check_array, check_int, check_number, check_state

__all__ = ["LearnedCouplingTerm"]


class LearnedCouplingTerm:
    """F_c(x) = x * sum_j a_j psi_j(x) / sum_j psi_j(x), fitted by least squares (26)-(29).

    The phase is ``x(t) = exp(-alpha_x t / duration)``. With the DMP's own ``alpha_x`` and
    ``duration = tau`` it is the DMP's phase; a smaller ``alpha_x`` or a longer ``duration`` gives
    F_c its own phase variable, which does not vanish when the motion's phase does (G4). When the
    motion is executed with ``tau_new = r * tau`` the phase runs ``r`` times slower: pass
    ``time_scale=r``.

    Parameters
    ----------
    n_dims : int
        Dimensions of the coupling term (task-space DOFs).
    n_basis : int, default=30
        RBFs per dimension, centres evenly spaced in time over ``duration``.
    duration : float, default=1.0
        Time over which the centres are spread, s.
    alpha_x : float, default=2.0
        Decay of the phase over ``duration``.
    multiply_by_phase : bool, default=True
        Multiply by x as in (26); False encodes ``sum a psi / sum psi`` alone.
    regularization : float, default=1e-6
        Ridge coefficient of the least-squares fit (keeps weights bounded where samples are few).

    Attributes
    ----------
    weights_ : ndarray, shape (n_dims, n_basis)
        Weights a_j; zero until fitted (F_c = 0 in epoch 0).
    n_fits_ : int
        Number of successful fits.
    """

    def __init__(
        self,
        n_dims: int,
        n_basis: int = 30,
        duration: float = 1.0,
        alpha_x: float = 2.0,
        *,
        multiply_by_phase: bool = True,
        regularization: float = 1e-6,
    ) -> None:
        self.n_dims = check_int("n_dims", n_dims, minimum=1)
        self.n_basis = check_int("n_basis", n_basis, minimum=1)
        self.duration = check_number("duration", duration, minimum=0.0, exclusive_minimum=True)
        self.alpha_x = check_alpha_x(alpha_x)
        self.multiply_by_phase = bool(multiply_by_phase)
        self.regularization = check_number("regularization", regularization, minimum=0.0)
        self.centers, self.widths = exponential_phase_basis(self.n_basis, self.alpha_x)
        self.weights_ = np.zeros((self.n_dims, self.n_basis))
        self.n_fits_ = 0

    @classmethod
    def on_dmp_phase(cls, dmp: DMP, n_basis: int = 30) -> LearnedCouplingTerm:
        """F_c on the phase of ``dmp`` (its alpha_x over its execution time).

        The term's :meth:`phase` at time t equals the DMP's phase x(t) while the DMP keeps its
        current execution time (after ``dmp.configure(execution_time=r * tau)`` pass
        ``time_scale=r``).

        Parameters
        ----------
        dmp : comotion.dmp.DMP
            The phase-based DMP whose motion F_c couples to.
        n_basis : int, default=30
            RBFs per dimension.
        """
        if not isinstance(dmp, DMP):
            raise InvalidInputError(f"dmp must be a comotion.dmp.DMP, got {type(dmp).__name__}")
        return cls(dmp.n_dims, n_basis, dmp.execution_time_, dmp.alpha_x)

    @classmethod
    def on_own_phase(cls, n_dims: int, duration: float, n_basis: int = 30,
                     alpha_x: float = 1.0) -> LearnedCouplingTerm:
        """F_c on its own, slower phase over ``duration`` (s): it does not vanish with the
        motion's phase (G4)."""
        return cls(n_dims, n_basis, duration, alpha_x)

    def phase(self, t: ArrayLike, time_scale: float = 1.0) -> NDArray[np.float64]:
        """Phase x at times ``t`` (s) of a motion executed ``time_scale`` times slower."""
        t = check_array("t", t)
        time_scale = check_number("time_scale", time_scale, minimum=0.0, exclusive_minimum=True)
        return np.exp(-self.alpha_x * t / (self.duration * time_scale))

    def phase_decay(self, dt: float, time_scale: float = 1.0) -> float:
        """Factor by which x shrinks over one control period ``dt`` (s)."""
        return math.exp(-self.alpha_x * dt / (self.duration * time_scale))

    def features(self, x: ArrayLike) -> NDArray[np.float64]:
        """Regression matrix X of (28), shape (len(x), n_basis)."""
        x = check_array("x", x, ndim=1)
        rbf = normalized_rbf(x, self.centers, self.widths)
        return x[:, np.newaxis] * rbf if self.multiply_by_phase else rbf

    def value(self, x: ArrayLike) -> NDArray[np.float64]:
        """F_c at phases ``x``: shape (n_dims,) for a scalar x, (len(x), n_dims) for an array."""
        x_array = check_array("x", x)
        flat = np.atleast_1d(x_array)
        values = self.features(flat) @ self.weights_.T
        return values[0] if x_array.ndim == 0 else values

    def __call__(self, t: ArrayLike, time_scale: float = 1.0) -> NDArray[np.float64]:
        """F_c at times ``t`` (s); see :meth:`value`."""
        return self.value(self.phase(t, time_scale))

    def fit(self, x: ArrayLike, values: ArrayLike) -> LearnedCouplingTerm:
        """Fit the weights to samples ``values`` (n_samples, n_dims) at phases ``x`` (29).

        Inputs are validated before anything changes: on error the term keeps its weights.

        Returns
        -------
        self : LearnedCouplingTerm
        """
        x = check_array("x", x, ndim=1)
        values = check_array("values", values)
        if values.ndim == 1 and self.n_dims == 1:
            values = values[:, np.newaxis]
        if values.shape != (len(x), self.n_dims):
            raise InvalidInputError(
                f"values must have shape ({len(x)}, {self.n_dims}) to match x, got {values.shape}"
            )
        if np.any(x <= 0.0) or np.any(x > 1.0):
            raise InvalidInputError("x must contain phases in (0, 1]")
        weights = fit_weights(self.features(x), values, self.regularization)
        if not np.all(np.isfinite(weights)):
            raise InvalidInputError("values give a non-finite least-squares fit")
        self.weights_ = weights
        self.n_fits_ += 1
        return self

    def reset(self) -> None:
        """Forget what was learned: F_c = 0."""
        self.weights_ = np.zeros((self.n_dims, self.n_basis))
        self.n_fits_ = 0

    def get_params(self, deep: bool = True) -> dict[str, Any]:
        """Constructor arguments (scikit-learn's meaning; no sub-estimators)."""
        return {
            "n_dims": self.n_dims,
            "n_basis": self.n_basis,
            "duration": self.duration,
            "alpha_x": self.alpha_x,
            "multiply_by_phase": self.multiply_by_phase,
            "regularization": self.regularization,
        }

    def to_dict(self) -> dict[str, Any]:
        """Constructor arguments and the learned weights and fit count, for :meth:`from_dict`."""
        return {**self.get_params(), "weights": self.weights_.copy(), "n_fits": self.n_fits_}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> LearnedCouplingTerm:
        """Rebuild from :meth:`to_dict` output, validating it."""
        state = check_state("LearnedCouplingTerm", data, (
            "n_dims", "n_basis", "duration", "alpha_x", "multiply_by_phase", "regularization",
            "weights", "n_fits"))
        n_dims = check_int("n_dims", state["n_dims"], minimum=1)
        n_basis = check_int("n_basis", state["n_basis"], minimum=1)
        # checked against the stored array before the constructor allocates n_dims x n_basis
        weights = check_array("weights", state["weights"], shape=(n_dims, n_basis))
        if not isinstance(state["multiply_by_phase"], bool):
            raise InvalidInputError(
                f"multiply_by_phase must be a bool, got {state['multiply_by_phase']!r}")
        term = cls(n_dims, n_basis, state["duration"], state["alpha_x"],
                   multiply_by_phase=state["multiply_by_phase"],
                   regularization=state["regularization"])
        term.weights_ = weights.copy()
        term.n_fits_ = check_int("n_fits", state["n_fits"], minimum=0)
        return term

    def __repr__(self) -> str:
        return (f"LearnedCouplingTerm(n_dims={self.n_dims}, n_basis={self.n_basis},"
                f" duration={self.duration:g}, alpha_x={self.alpha_x:g})")

"""Radial basis functions along a phase, and the least-squares fit of weights on them."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.linalg import cho_factor, cho_solve

from .._errors import InvalidInputError
from ..validation import check_array, check_int, check_number

__all__ = ["exponential_phase_basis", "fit_weights", "fit_weights_ending_at", "normalized_rbf"]


#: Largest phase decay rate: the phase ends at exp(-alpha_x) and the RBF widths grow as
#: exp(2 alpha_x); beyond about 350 they overflow, and common choices are 1 to 25.
MAX_ALPHA_X = 100.0


def check_alpha_x(alpha_x: float) -> float:
    """``alpha_x`` as a float in (0, :data:`MAX_ALPHA_X`]; else :class:`InvalidInputError`."""
    return check_number("alpha_x", alpha_x, minimum=0.0, maximum=MAX_ALPHA_X,
                        exclusive_minimum=True)


def exponential_phase_basis(
    n_weights: int, alpha_x: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Centres and widths of RBFs evenly spaced in time along ``x = exp(-alpha_x t / tau)``.

    Centres are ``c_i = exp(-alpha_x t_i / tau)`` for ``t_i`` evenly spaced over the movement;
    widths are ``h_i = 1 / (c_{i+1} - c_i)^2`` from neighbour spacing (the last repeats the one
    before), so neighbouring kernels cross at about ``exp(-1/4)``.

    Returns
    -------
    centers, widths : ndarray, shape (n_weights,)
    """
    n_weights = check_int("n_weights_per_dim", n_weights, minimum=1)
    alpha_x = check_alpha_x(alpha_x)
    centers = np.exp(-alpha_x * np.linspace(0.0, 1.0, n_weights))
    if n_weights == 1:
        return centers, np.ones(1)
    spacing = np.abs(np.diff(centers))
    widths = 1.0 / np.append(spacing, spacing[-1]) ** 2
    return centers, widths


def normalized_rbf(
    phase: NDArray[np.float64], centers: NDArray[np.float64], widths: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Normalised activations ``psi_i(x) / sum_j psi_j(x)`` for each phase value.

    Returns an array of shape ``(len(phase), len(centers))`` whose rows sum to one. Exponents
    are taken relative to each row's smallest, which the normalisation cancels: far from every
    centre the result is the nearest kernel, not an underflowed 0 / 0.
    """
    phase = check_array("phase", phase, ndim=1)
    centers = check_array("centers", centers, ndim=1, min_length=1)
    widths = check_array("widths", widths, shape=centers.shape)
    exponent = widths[np.newaxis, :] * (phase[:, np.newaxis] - centers[np.newaxis, :]) ** 2
    psi = np.exp(-(exponent - exponent.min(axis=1, keepdims=True)))
    return psi / psi.sum(axis=1, keepdims=True)


def fit_weights(
    features: NDArray[np.float64], targets: NDArray[np.float64], regularization: float = 0.0
) -> NDArray[np.float64]:
    """Least-squares weights ``W`` (n_dims, n_features) with ``features @ W.T ~ targets``.

    Solves the normal equations by Cholesky, which is one to two orders of magnitude faster
    than an SVD for these tall, well-conditioned RBF designs. ``regularization`` >= 0 adds ridge
    regularisation ``lambda * |W|^2``; with 0 only a tiny ridge of 1e-12 times the mean of the
    Gram diagonal keeps the factorisation defined. Rank-deficient designs fall back to the
    minimum-norm SVD solution.
    """
    features, targets, gram = _ridge_gram(features, targets, regularization, targets_ndim=None)
    try:
        factor = cho_factor(gram, check_finite=False)
    except np.linalg.LinAlgError:
        solution, *_ = np.linalg.lstsq(features, targets, rcond=None)
        return solution.T
    return cho_solve(factor, features.T @ targets, check_finite=False).T


def _ridge_gram(features: NDArray[np.float64], targets: NDArray[np.float64],
                regularization: float, *, targets_ndim: int | None
                ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """The checked design and targets and the design's Gram matrix with its ridge."""
    regularization = check_number("regularization_coefficient", regularization, minimum=0.0)
    features = check_array("features", features, ndim=2)
    targets = check_array("targets", targets, ndim=targets_ndim)
    if targets.shape[0] != features.shape[0]:
        raise InvalidInputError(
            f"features and targets must have the same number of rows, got {features.shape[0]}"
            f" and {targets.shape[0]}"
        )
    gram = features.T @ features
    ridge = regularization if regularization > 0.0 else 1e-12 * float(np.mean(np.diag(gram)))
    gram[np.diag_indices_from(gram)] += ridge
    return features, targets, gram


def fit_weights_ending_at(
    features: NDArray[np.float64], targets: NDArray[np.float64],
    sensitivity: NDArray[np.float64], end_offsets: NDArray[np.float64],
    regularization: float = 0.0,
) -> NDArray[np.float64]:
    """Least-squares weights as :func:`fit_weights`, subject to one end condition per DOF.

    Minimises ``|features @ w_d - targets[:, d]|^2 + lambda |w_d|^2`` subject to
    ``sensitivity @ w_d = end_offsets[d]`` for every DOF d (the KKT system of equality
    constrained least squares). A DMP's rollout is linear in its weights, so with
    ``sensitivity`` the final position of a rollout per unit weight and ``end_offsets`` what
    the weights must add to the weightless rollout's final position, the fitted rollout ends
    exactly there.

    Parameters
    ----------
    features : ndarray, shape (n_samples, n_weights)
    targets : ndarray, shape (n_samples, n_dims)
    sensitivity : ndarray, shape (n_weights,)
    end_offsets : ndarray, shape (n_dims,)
    regularization : float, default=0.0
        Ridge lambda >= 0 (with 0, the tiny ridge of :func:`fit_weights`).

    Returns
    -------
    weights : ndarray, shape (n_dims, n_weights)
    """
    features, targets, gram = _ridge_gram(features, targets, regularization, targets_ndim=2)
    n_weights = features.shape[1]
    sensitivity = check_array("sensitivity", sensitivity, shape=(n_weights,))
    end_offsets = check_array("end_offsets", end_offsets, shape=(targets.shape[1],))
    system = np.zeros((n_weights + 1, n_weights + 1))
    system[:n_weights, :n_weights] = gram
    system[n_weights, :n_weights] = sensitivity
    system[:n_weights, n_weights] = sensitivity
    rhs = np.vstack([features.T @ targets, end_offsets[np.newaxis, :]])
    solution, *_ = np.linalg.lstsq(system, rhs, rcond=None)
    return solution[:n_weights].T

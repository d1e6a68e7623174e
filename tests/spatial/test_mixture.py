"""Gaussian mixtures: validation, density, sampling, moment-preserving merge, ISE and KL."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import trapezoid

from comotion import InvalidInputError
from comotion.spatial import (
    GaussianMixture,
    gaussian_kl,
    integrated_squared_error,
    kl_divergence,
    moment_merge,
)


def random_mixture(rng, n, d, spread=1.0):
    A = rng.normal(size=(n, d, d)) * 0.3
    cov = A @ A.transpose(0, 2, 1) + 0.05 * np.eye(d)
    return GaussianMixture(rng.uniform(0.2, 2.0, n), rng.normal(0, spread, (n, d)), cov)


@st.composite
def mixtures(draw, max_n=6, max_d=3):
    seed = draw(st.integers(0, 2**31 - 1))
    n = draw(st.integers(1, max_n))
    d = draw(st.integers(1, max_d))
    return random_mixture(np.random.default_rng(seed), n, d)


def test_attributes_keep_their_names_and_are_read_only():
    g = GaussianMixture([1.0, 2.0], [[0.0], [1.0]], [[[1.0]], [[2.0]]])
    assert g.n_components == 2 and g.n_dims == 1 and g.total_weight == 3.0
    with pytest.raises(ValueError, match="read-only"):
        g.weights[0] = 5.0


@pytest.mark.parametrize(
    ("weights", "means", "covs", "message"),
    [
        ([1.0, 0.0], [[0.0], [1.0]], [[[1.0]], [[1.0]]], "weights must all be > 0"),
        ([-1.0], [[0.0]], [[[1.0]]], "weights must all be > 0"),
        ([1.0], [[0.0, 0.0]], [[[1.0, 0.5], [0.0, 1.0]]], "covariances[0] must be symmetric"),
        ([1.0], [[0.0, 0.0]], [[[1.0, 1.0], [1.0, 1.0]]],
         "covariances[0] must be positive definite"),
        ([1.0], [[0.0]], [[[-1.0]]], "covariances[0] must be positive definite"),
        ([1.0, 1.0], [[0.0]], [[[1.0]]], "means must have shape (2, n_dims)"),
        ([1.0], [[0.0]], [[[1.0]], [[1.0]]], "covariances must have shape (1, 1, 1)"),
        ([np.nan], [[0.0]], [[[1.0]]], "weights must contain only finite values"),
    ],
)
def test_invalid_mixtures_are_rejected_with_the_argument_named(weights, means, covs, message):
    with pytest.raises(InvalidInputError) as error:
        GaussianMixture(weights, means, covs)
    assert message in str(error.value)


def test_density_integrates_to_the_total_weight_in_1d():
    g = GaussianMixture([0.5, 1.5], [[-1.0], [2.0]], [[[0.3]], [[1.2]]])
    x = np.linspace(-12, 14, 20001)
    assert trapezoid(g.density(x[:, None]), x) == pytest.approx(2.0, rel=1e-6)


def test_samples_reproduce_mean_and_covariance():
    rng = np.random.default_rng(3)
    g = random_mixture(rng, 3, 2)
    X = g.sample(200000, np.random.default_rng(4))
    total, mean, cov = moment_merge(g.weights, g.means, g.covariances)
    assert np.allclose(X.mean(axis=0), mean, atol=0.02)
    assert np.allclose(np.cov(X.T), cov, atol=0.03)


@given(mixtures())
@settings(max_examples=40, deadline=None)
def test_moment_merge_preserves_weight_mean_and_covariance(g):
    total, mean, cov = moment_merge(g.weights, g.means, g.covariances)
    p = g.weights / g.weights.sum()
    assert total == pytest.approx(g.weights.sum())
    assert np.allclose(mean, p @ g.means)
    second = np.einsum("i,ijk->jk", p, g.covariances + np.einsum("ij,ik->ijk", g.means, g.means))
    assert np.allclose(cov + np.outer(mean, mean), second)


@given(mixtures(), mixtures())
@settings(max_examples=40, deadline=None)
def test_ise_is_never_negative_and_zero_for_the_same_mixture(p, q):
    assert integrated_squared_error(p, p) == pytest.approx(0.0, abs=1e-12)
    if p.n_dims == q.n_dims:
        assert integrated_squared_error(p, q) >= 0.0


def test_ise_matches_numerical_integration_in_1d():
    p = GaussianMixture([1.0, 0.5], [[0.0], [1.5]], [[[0.4]], [[0.2]]])
    q = GaussianMixture([1.2], [[0.6]], [[[0.9]]])
    x = np.linspace(-10, 10, 40001)
    numeric = trapezoid((p.density(x[:, None]) - q.density(x[:, None])) ** 2, x)
    assert integrated_squared_error(p, q) == pytest.approx(numeric, rel=1e-6)


def test_gaussian_kl_closed_form_matches_1d_formula_and_monte_carlo():
    kl = gaussian_kl([0.0], [[1.0]], [1.0], [[2.0]])
    assert kl == pytest.approx(0.5 * (1 / 2 + 1 / 2 - 1 + np.log(2)))
    rng = np.random.default_rng(0)
    p = random_mixture(rng, 2, 2)
    q = random_mixture(rng, 3, 2)
    estimate = kl_divergence(p, q, rng=np.random.default_rng(1), n_samples=100000)
    assert estimate > 0.0
    single = GaussianMixture([1.0], [[0.0, 0.0]], [np.eye(2)])
    assert kl_divergence(single, single) == pytest.approx(0.0, abs=1e-12)


def test_mixture_kl_needs_a_generator():
    rng = np.random.default_rng(0)
    with pytest.raises(InvalidInputError, match="rng must be a numpy.random.Generator"):
        kl_divergence(random_mixture(rng, 2, 1), random_mixture(rng, 2, 1))


def test_dict_round_trip_is_exact():
    g = random_mixture(np.random.default_rng(5), 4, 3)
    back = GaussianMixture.from_dict(g.to_dict())
    for name in ("weights", "means", "covariances"):
        assert np.array_equal(getattr(back, name), getattr(g, name))


def test_ise_matches_numerical_integration_in_2d():
    p = GaussianMixture([1.0, 0.5], [[0.0, 0.0], [1.0, -0.5]],
                        [[[0.4, 0.1], [0.1, 0.3]], [[0.2, 0.0], [0.0, 0.5]]])
    q = GaussianMixture([1.3], [[0.4, -0.1]], [[[0.8, 0.2], [0.2, 0.6]]])
    x = np.linspace(-7, 7, 701)
    X, Y = np.meshgrid(x, x, indexing="ij")
    points = np.column_stack([X.ravel(), Y.ravel()])
    squared = ((p.density(points) - q.density(points)) ** 2).reshape(X.shape)
    numeric = trapezoid(trapezoid(squared, x, axis=1), x)
    assert integrated_squared_error(p, q) == pytest.approx(numeric, rel=1e-6)

"""Mixture reduction: each method's published rule, stop conditions, members, invariants."""

import itertools
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from comotion import InvalidInputError
from comotion.spatial import (
    METHODS,
    GaussianMixture,
    SupportSurfaces,
    cluster_deviation,
    integrated_squared_error,
    moment_merge,
    reduce,
)


def one_d(weights, means, variances):
    return GaussianMixture(weights, [[m] for m in means], [[[v]] for v in variances])


def random_mixture(seed, n, d):
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(n, d, d)) * 0.3
    return GaussianMixture(rng.uniform(0.2, 2.0, n), rng.normal(0, 2, (n, d)),
                           A @ A.transpose(0, 2, 1) + 0.05 * np.eye(d))


def merged_pair(g, i, j):
    keep = [k for k in range(g.n_components) if k not in (i, j)]
    return g.merged([[i, j]] + [[k] for k in keep])


def runnalls_bound(g, i, j):
    w, m, c = moment_merge(g.weights[[i, j]], g.means[[i, j]], g.covariances[[i, j]])
    logdet = [np.linalg.slogdet(x)[1] for x in (c, g.covariances[i], g.covariances[j])]
    return 0.5 * (w * logdet[0] - g.weights[i] * logdet[1] - g.weights[j] * logdet[2])


# A: w=1 at 0, B: w=1 at 2, C: w=0.3 at 6 (unit variances). West takes the least weight (C)
# and its nearest neighbour (B); Runnalls' bound is log 2 = 0.693 for (A, B) but
# 0.65 log(1 + 16 * 0.3 / 1.69) = 0.874 for (B, C), so it merges (A, B).
HAND = one_d([1.0, 1.0, 0.3], [0.0, 2.0, 6.0], [1.0, 1.0, 1.0])


def test_west_merges_least_weight_component_with_its_nearest_neighbour():
    assert set(reduce(HAND, "west", n_components=2).members) == {(0,), (1, 2)}


def test_runnalls_merges_the_pair_with_the_least_kl_bound():
    assert runnalls_bound(HAND, 0, 1) == pytest.approx(np.log(2.0))
    assert runnalls_bound(HAND, 1, 2) == pytest.approx(0.65 * np.log(1 + 16 * 0.3 / 1.69))
    assert set(reduce(HAND, "runnalls", n_components=2).members) == {(0, 1), (2,)}


@pytest.mark.parametrize("seed", range(6))
def test_runnalls_first_merge_is_the_brute_force_minimum(seed):
    g = random_mixture(seed, 7, 3)
    costs = {(i, j): runnalls_bound(g, i, j) for i, j in itertools.combinations(range(7), 2)}
    best = min(costs, key=costs.get)
    assert best in reduce(g, "runnalls", n_components=6).members


@pytest.mark.parametrize("seed", range(6))
def test_williams_merges_the_pair_minimising_ise_to_the_original(seed):
    g = random_mixture(seed, 6, 2)
    costs = {pair: integrated_squared_error(g, merged_pair(g, *pair))
             for pair in itertools.combinations(range(6), 2)}
    best = min(costs, key=costs.get)
    assert best in reduce(g, "williams", n_components=5).members
    # and the second step minimises the ISE to the original (not to the current) mixture
    once = merged_pair(g, *best)
    groups = [list(m) for m in once.members]
    options = {}
    for a, b in itertools.combinations(range(len(groups)), 2):
        regrouped = [groups[a] + groups[b]] + [x for k, x in enumerate(groups) if k not in (a, b)]
        options[tuple(sorted(groups[a] + groups[b]))] = integrated_squared_error(
            g, g.merged(regrouped))
    target = min(options, key=options.get)
    assert target in reduce(g, "williams", n_components=4).members


def kl_1d(m_a, v_a, m_b, v_b):
    return 0.5 * (v_a / v_b + (m_a - m_b) ** 2 / v_b - 1 + np.log(v_b / v_a))


def test_west_distance_is_the_kl_divergence_from_the_least_weight_component():
    # least weight component 0 (variance 0.01): component 1 is 0.5 away (narrow, KL 12.5),
    # component 2 is 0.6 away but wide (KL about 4.1): West's KL distance picks component 2,
    # where a Mahalanobis distance under component 0's covariance would pick component 1.
    g = one_d([0.1, 1.0, 1.0], [0.0, 0.5, -0.6], [0.01, 0.01, 100.0])
    assert kl_1d(0.0, 0.01, 0.5, 0.01) == pytest.approx(12.5)
    assert kl_1d(0.0, 0.01, -0.6, 100.0) < 4.2
    assert set(reduce(g, "west", n_components=2).members) == {(0, 2), (1,)}


def test_west_weights_of_merged_components_add_up_before_the_next_choice():
    # 0 (w 0.1) joins 1 (w 0.15) -> weight 0.25 > w 0.2 of component 2, so 2 is merged next
    g = one_d([0.1, 0.15, 0.2, 1.0], [0.0, 0.1, 5.0, 5.2], [0.04, 0.04, 0.04, 0.04])
    assert set(reduce(g, "west", n_components=2).members) == {(0, 1), (2, 3)}


@pytest.mark.parametrize("method", METHODS)
@given(seed=st.integers(0, 10_000), n=st.integers(2, 9), target=st.integers(1, 9))
@settings(max_examples=15, deadline=None)
def test_every_merge_preserves_the_moments_of_its_members(method, seed, n, target):
    g = random_mixture(seed, n, 2)
    r = reduce(g, method, n_components=min(target, n))
    assert r.n_components == min(target, n)
    assert sorted(i for m in r.members for i in m) == list(range(n))
    for k, members in enumerate(r.members):
        w, mean, cov = moment_merge(g.weights[list(members)], g.means[list(members)],
                                    g.covariances[list(members)])
        assert r.weights[k] == pytest.approx(w)
        assert np.allclose(r.means[k], mean)
        assert np.allclose(r.covariances[k], cov, atol=1e-10)
    assert integrated_squared_error(g, r) >= 0.0


@pytest.mark.parametrize("method", METHODS)
def test_reducing_to_the_same_count_is_the_identity(method):
    g = random_mixture(1, 5, 3)
    r = reduce(g, method, n_components=5)
    assert r.members == ((0,), (1,), (2,), (3,), (4,))
    assert np.array_equal(r.weights, g.weights) and np.array_equal(r.means, g.means)
    assert np.allclose(r.covariances, g.covariances, rtol=0, atol=0)


@pytest.mark.parametrize("method", METHODS)
def test_max_deviation_bounds_every_cluster_and_stops_when_no_merge_fits(method):
    rng = np.random.default_rng(2)
    means = np.concatenate([rng.normal(0, 0.1, (12, 3)), rng.normal(3, 0.1, (12, 3))])
    g = GaussianMixture(np.ones(24), means, np.tile(1e-4 * np.eye(3), (24, 1, 1)))
    r = reduce(g, method, max_deviation=0.4)
    assert r.n_components == 2
    assert set(r.members) == {tuple(range(12)), tuple(range(12, 24))}
    assert np.all(cluster_deviation(r.covariances) <= 0.4)
    both = moment_merge(r.weights, r.means, r.covariances)[2]
    assert cluster_deviation(both) > 0.4


@pytest.mark.parametrize("method", METHODS)
def test_both_stop_conditions_stop_at_whichever_comes_first(method):
    g = random_mixture(7, 8, 2)
    assert reduce(g, method, n_components=3, max_deviation=1e6).n_components == 3
    tiny = reduce(g, method, n_components=1, max_deviation=1e-6)
    assert tiny.n_components == 8


def test_bad_arguments_raise_named_errors():
    g = random_mixture(0, 3, 2)
    with pytest.raises(InvalidInputError, match="method must be one of 'west', 'runnalls'"):
        reduce(g, "salmond", n_components=2)
    with pytest.raises(InvalidInputError, match="give n_components or max_deviation"):
        reduce(g, "west")
    with pytest.raises(InvalidInputError, match="n_components must be an integer >= 1"):
        reduce(g, "west", n_components=0)
    with pytest.raises(InvalidInputError, match="max_deviation must be a number > 0"):
        reduce(g, "west", max_deviation=-1.0)
    with pytest.raises(InvalidInputError, match="mixture must be a GaussianMixture"):
        reduce({"weights": [1]}, "west", n_components=1)


# ----------------------------------------------------------------- support surfaces
FLOOR = SupportSurfaces(max_gap=0.2, surface_axes=(0, 1), max_step=0.05, max_stack_offset=0.1)


def surface(rng, n, x, y, z, noise=0.005):
    """n observations placed uniformly on the rectangle x * y at height z (m), 1 cm noise."""
    means = np.c_[rng.uniform(*x, n), rng.uniform(*y, n), np.full(n, z)]
    return means + rng.normal(0.0, noise, means.shape)


def observations(means):
    n = len(means)
    return GaussianMixture(np.ones(n), means, np.tile(1e-4 * np.eye(3), (n, 1, 1)))


def shared_clusters(reduced, first):
    """Clusters holding members of both the first ``first`` components and the rest."""
    return [m for m in reduced.members if min(m) < first <= max(m)]


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2**16), method=st.sampled_from(METHODS),
       gap=st.floats(0.25, 0.6), rise=st.floats(-0.3, 0.3))
def test_surfaces_apart_never_share_a_cluster(seed, method, gap, rise):
    """A table and a cupboard: footprints apart by more than the stack offset and heights by
    more than the step, or on one level with an unobserved stretch wider than the gap."""
    rng = np.random.default_rng(seed)
    table = surface(rng, 25, (0.0, 0.5), (0.0, 0.8), 0.75)
    level = abs(rise) < 0.1  # one level: the stretch between them must exceed max_gap
    start = 0.5 + (gap if level else gap - 0.1)
    other = surface(rng, 25, (start, start + 0.4), (0.0, 0.4), 0.75 + (0.0 if level else rise))
    mixture = observations(np.concatenate([table, other]))
    for target in ({"n_components": 1}, {"max_deviation": 10.0}):
        reduced = reduce(mixture, method, surfaces=FLOOR, **target)
        assert shared_clusters(reduced, 25) == [] and reduced.n_components >= 2


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2**16), method=st.sampled_from(METHODS))
def test_one_surface_and_stacked_shelves_still_merge_into_one(seed, method):
    """A table observed without a stretch wider than the gap, and three shelves stacked in
    one footprint, each become one cluster."""
    rng = np.random.default_rng(seed)
    grid = np.stack(np.meshgrid(np.arange(0.0, 0.55, 0.1), np.arange(0.0, 1.0, 0.1)), -1)
    table = np.c_[grid.reshape(-1, 2) + rng.uniform(-0.04, 0.04, (grid.size // 2, 2)),
                  np.full(grid.size // 2, 0.75) + rng.normal(0, 0.01, grid.size // 2)]
    assert reduce(observations(table), method, n_components=1, surfaces=FLOOR).n_components == 1
    # each shelf a jittered 4 x 4 grid (0.1 m apart): no stretch on a shelf is wider than the gap
    shelf = np.stack(np.meshgrid(np.arange(1.4, 1.75, 0.1), np.arange(-1.0, -0.65, 0.1)), -1)
    shelf = shelf.reshape(-1, 2)
    shelves = np.concatenate([np.c_[shelf + rng.uniform(-0.04, 0.04, shelf.shape),
                                    np.full(len(shelf), h) + rng.normal(0, 0.005, len(shelf))]
                              for h in (0.53, 0.88, 1.23)])
    reduced = reduce(observations(shelves), method, n_components=1, surfaces=FLOOR)
    assert reduced.n_components == 1
    apart = replace(FLOOR, max_stack_offset=None)  # without it, shelves are separate surfaces
    assert reduce(observations(shelves), method, n_components=1,
                  surfaces=apart).n_components == 3


def test_surfaces_none_is_the_unconstrained_reduction():
    g = random_mixture(3, 30, 3)
    for method in METHODS:
        a = reduce(g, method, max_deviation=1.5)
        b = reduce(g, method, max_deviation=1.5, surfaces=None)
        assert a.members == b.members and np.array_equal(a.means, b.means)


def test_support_surfaces_validate_their_inputs():
    g = random_mixture(0, 4, 3)
    with pytest.raises(InvalidInputError, match=r"^max_gap must be a number > 0, got 0.0$"):
        SupportSurfaces(0.0)
    with pytest.raises(InvalidInputError, match=r"^max_step must be a number > 0, got -1.0$"):
        SupportSurfaces(0.1, max_step=-1.0)
    with pytest.raises(InvalidInputError,
                       match=r"^max_stack_offset must be a finite number, got inf$"):
        SupportSurfaces(0.1, max_stack_offset=float("inf"))
    with pytest.raises(InvalidInputError,
                       match=r"^surface_axes must list distinct coordinates, got \[0, 0\]$"):
        SupportSurfaces(0.1, surface_axes=(0, 0))
    with pytest.raises(InvalidInputError,
                       match=r"^surface_axes must be a sequence of coordinate indices, got str$"):
        SupportSurfaces(0.1, surface_axes="xy")
    with pytest.raises(InvalidInputError,
                       match=r"^surface_axes entries must be an integer >= 0, got -1$"):
        SupportSurfaces(0.1, surface_axes=(-1,))
    with pytest.raises(InvalidInputError, match=r"^surface_axes must be coordinates of the 3-D"
                       r" mixture \(0\.\.2\), got \[1, 3\]$"):
        reduce(g, "runnalls", n_components=1, surfaces=SupportSurfaces(0.1, surface_axes=(1, 3)))
    with pytest.raises(InvalidInputError, match=r"^surfaces must be a SupportSurfaces, got dict$"):
        reduce(g, "runnalls", n_components=1, surfaces={"max_gap": 0.1})
    assert SupportSurfaces(1, surface_axes=[0]).surface_axes == (0,)

"""The frequency-domain bound of the lifted ILC map's 2-norm, and when the exact norm is needed.

Q (I - L P) is lower-triangular Toeplitz, so its 2-norm is at most the maximum of its symbol
on the unit circle; the FFT grid is corrected so that the bound never falls below the norm.
"""

from __future__ import annotations

import dataclasses
import math
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from comotion import InvalidInputError, UnstableConfigurationWarning
from comotion.analysis import (
    coupled_state_space,
    discretize_zoh,
    ilc_norm_bound,
    ilc_norm_bounds,
    ilc_symbol_bound,
    lifted_plant,
    markov_parameters,
)
from comotion.experiments import g_fig7

FIG7 = (48.0, 12.0, 4.0, 0.5, 20.0, 30.0)  # G-fig7's plant: tau 4 s, k 20 N/m, c2 30 s


def _exact(markov, q, l):
    n = len(markov)
    index = np.arange(n)
    lag = index[:, None] - index[None, :]
    P = np.where(lag >= 0, np.asarray(markov)[np.clip(lag, 0, None)], 0.0)
    return ilc_norm_bound(P, q, l)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(-3.0, 3.0), min_size=1, max_size=70), st.floats(0.05, 1.0),
       st.floats(0.0, 4.0))
def test_the_symbol_bound_is_never_below_the_exact_norm(markov, q, l):
    exact = _exact(markov, q, l)
    assert ilc_symbol_bound(markov, q, l) >= exact
    n = len(markov)
    assert ilc_symbol_bound(markov, q, l, grid=1 << (4 * n - 1).bit_length()) >= exact
    bounds = ilc_norm_bounds(markov, q, l)
    # the exact path's matrix is built from the column: the same norm to rounding
    assert bounds.lower <= exact * (1 + 1e-12) and exact <= bounds.upper * (1 + 1e-12)
    if abs(exact - 1.0) > 1e-9:  # monotone is decided exactly: by a bound or by the SVD
        assert bounds.monotone == (exact < 1.0)


@settings(max_examples=30, deadline=None)
@given(st.integers(2, 60), st.floats(0.0, 0.99), st.floats(0.0, math.pi),
       st.floats(0.1, 1.0), st.floats(0.0, 3.0), st.integers(0, 2**31 - 1))
def test_on_stable_state_space_systems_the_bound_holds(n, radius, angle, q, l, seed):
    # Markov parameters C Ad^m B of a stable 2-state system with poles radius e^(+-j angle)
    rng = np.random.default_rng(seed)
    rotation = radius * np.array([[math.cos(angle), -math.sin(angle)],
                                  [math.sin(angle), math.cos(angle)]])
    basis = rng.normal(size=(2, 2)) + 2.0 * np.eye(2)
    Ad = basis @ rotation @ np.linalg.inv(basis)
    B, C = rng.normal(size=2), rng.normal(size=2)
    markov = [C @ np.linalg.matrix_power(Ad, m) @ B for m in range(n)]
    exact = _exact(markov, q, l)
    bounds = ilc_norm_bounds(markov, q, l)
    assert bounds.lower <= exact * (1 + 1e-12) and exact <= bounds.upper * (1 + 1e-12)
    assert ilc_symbol_bound(markov, q, l, grid=1 << (4 * n - 1).bit_length()) >= exact


@pytest.mark.parametrize("n", [8, 33, 200])
def test_a_peak_between_grid_points_is_still_covered(n):
    # the column cos(w k) peaks near w, half-way between two points of the coarsest grid
    grid = 1 << (4 * n - 1).bit_length()
    frequency = 2.0 * math.pi * (grid // 7 + 0.5) / grid
    column = np.cos(frequency * np.arange(n))
    markov = -column  # q = l = 1: the column is [1 - h_0, -h_1, ...]
    markov[0] += 1.0
    coarse = np.max(np.abs(np.fft.rfft(column, grid)))
    fine = np.max(np.abs(np.fft.rfft(column, 1 << 20)))
    bound = ilc_symbol_bound(markov, 1.0, 1.0, grid=grid)
    assert coarse < fine <= bound  # the raw grid maximum alone would under-estimate
    assert bound >= _exact(markov, 1.0, 1.0)


def test_on_fig7_the_bound_is_tight_and_conclusive_both_ways():
    system = discretize_zoh(coupled_state_space(*FIG7), 0.005)
    markov, P = markov_parameters(system, 800), lifted_plant(system, 800)
    for l, monotone in ((1.0, True), (3.0, False)):
        exact = ilc_norm_bound(P, 0.99, l)
        bounds = ilc_norm_bounds(markov, 0.99, l)
        assert not bounds.exact and bounds.monotone is monotone
        assert bounds.lower <= exact <= bounds.upper <= 1.01 * exact


def test_between_the_bounds_the_exact_norm_decides():
    # column t = [0.4, 0.4, 0.4]: symbol 1.2 at w = 0, but the 3 x 3 section has norm 0.899
    markov, q, l = [0.6, -0.4, -0.4], 1.0, 1.0
    assert ilc_symbol_bound(markov, q, l) > 1.0
    bounds = ilc_norm_bounds(markov, q, l)
    assert bounds.exact and bounds.monotone
    assert bounds.upper == bounds.lower == pytest.approx(_exact(markov, q, l), rel=1e-12)
    assert bounds.upper == pytest.approx(0.4 * 2.2469796037174667, rel=1e-12)


def _no_dense_svd(monkeypatch):
    """Make numpy's matrix 2-norm (and every SVD it runs) raise.

    The SVD is patched where ``np.linalg.norm`` looks it up, inside numpy's linalg module, not
    as ``np.linalg.svd`` or ``np.linalg.norm``: numba resolves those names when it compiles, and
    a compilation elsewhere must not see a stand-in.
    """
    def refuse(*args, **kwargs):
        raise AssertionError("a dense SVD ran on the fast path")

    # the namespace norm's implementation runs in (numpy 1 and 2 name that module differently)
    monkeypatch.setitem(np.linalg.norm.__wrapped__.__globals__, "svd", refuse)
    with pytest.raises(AssertionError, match="a dense SVD ran"):
        np.linalg.norm(np.eye(3), 2)


def test_a_conclusive_bound_needs_no_dense_svd(monkeypatch):
    system = discretize_zoh(coupled_state_space(*FIG7), 0.005)
    markov = markov_parameters(system, 800)
    _no_dense_svd(monkeypatch)
    assert ilc_norm_bounds(markov, 0.99, 1.0).monotone
    assert not ilc_norm_bounds(markov, 0.99, 3.0).monotone


def test_the_learner_checks_fig7_without_a_dense_svd(monkeypatch):
    # a gain no other test uses, so the per-configuration cache cannot answer for it
    params = dataclasses.replace(g_fig7.GFig7Params(), l=0.987654321, epochs=1)
    _no_dense_svd(monkeypatch)
    with warnings.catch_warnings():
        warnings.simplefilter("error", UnstableConfigurationWarning)
        _, learner = g_fig7.learn(params, 0.0, np.random.default_rng(0))
    prediction = learner.stability()
    assert prediction.monotone and prediction.norm_lower <= prediction.norm_bound < 1.0


def test_a_bad_grid_is_refused():
    with pytest.raises(InvalidInputError, match=r"^grid must be an integer >= 12, got 6$"):
        ilc_symbol_bound([0.1, 0.2, 0.3], 0.9, 1.0, grid=6)
    with pytest.raises(InvalidInputError, match=r"^grid must be a power of two >= 12, got 12$"):
        ilc_symbol_bound([0.1, 0.2, 0.3], 0.9, 1.0, grid=12)

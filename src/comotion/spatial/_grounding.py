"""Grounding location symbols in explored support locations (S4).

Explored support locations (a :class:`LabelledMixture` of pickup/putdown observations) are
generalised spatially by mixture reduction into clusters; for every cluster the probability of
each location symbol is the linear opinion pool of its member observations' common-sense
P_L(symbol | label), weighted by the members' mixture weights:

    P(symbol | cluster) = sum_{o in cluster} w_o P_L(symbol | label_o) / sum_{o in cluster} w_o

Observations of an object the common sense does not know (a tray, say, with no row in Table I)
are support locations like any other and shape the clusters, but they hold no opinion: the pool
runs over the members common sense knows, and a cluster with none of them has probability 0
for every symbol.

Each requested symbol first becomes the constant of its best cluster: symbols and clusters are
paired to maximise the summed P(symbol | cluster) (an assignment problem, solved with scipy), so
two symbols never share that cluster. A symbol may be grounded in several clusters (a table that
the reduction split in two is still one table): every cluster left over by the assignment then
grounds the symbol it most probably is, the argmax of its pooled row, unless that row ties
(the cluster is ambiguous and grounds nothing) or holds no opinion (all zero: no member common
sense knows). A symbol whose best cluster ties with another assignment is ambiguous and grounds
no cluster at all.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import linear_sum_assignment

from .._errors import InvalidInputError, UnknownNameError
from ..validation import check_array, check_int, check_number
from ._commonsense import CommonSense
from ._memory import LabelledMixture
from ._mixture import GaussianMixture, ReducedMixture, _gaussian_density
from ._reduction import SupportSurfaces, reduce

__all__ = ["DEFAULT_MAX_MAHALANOBIS", "LEFTOVER_LEAD", "Grounding", "ground", "linear_opinion_pool"]

DEFAULT_MAX_MAHALANOBIS = 4.0
_TIE_TOLERANCE = 1e-9  # probabilities closer than this (absolute; they are <= 1) are the same
LEFTOVER_LEAD = 2.0
"""A cluster the one-to-one assignment left over grounds the most probable symbol of its pooled
row only when that probability is at least this many times the next one (chosen: milk's Table I
row, fridge 0.38 against table 0.36, must not make a cluster of milk on the table a fridge)."""


def linear_opinion_pool(weights: ArrayLike, opinions: ArrayLike) -> NDArray[np.float64]:
    """sum_k w_k p_k / sum_k w_k for opinions ``p_k`` (rows) with non-negative weights."""
    w = check_array("weights", weights)
    p = check_array("opinions", opinions)
    if w.ndim != 1 or p.ndim != 2 or len(w) != len(p) or len(w) == 0:
        raise InvalidInputError(
            f"weights (n,) and opinions (n, n_symbols) must match, got {w.shape} and {p.shape}")
    if np.any(w < 0) or w.sum() <= 0:
        raise InvalidInputError("weights must be >= 0 with a positive sum")
    return w @ p / w.sum()


@dataclass(frozen=True, eq=False)
class Grounding:
    """Clusters of explored support locations and the symbols grounded in them.

    Attributes
    ----------
    clusters : ReducedMixture
        The spatial generalisation; ``clusters.members`` index the explored observations.
    explored : GaussianMixture
        The explored observations themselves (positions in m).
    labels : tuple of str
        Object label of every explored observation.
    symbols : tuple of str
        Location symbols considered.
    probabilities : ndarray, shape (n_clusters, n_symbols)
        P(symbol | cluster) by the linear opinion pool.
    constants : dict
        Symbol -> index of its best cluster, the one the one-to-one assignment gave it
        (ambiguous symbols are not in it).
    max_mahalanobis : float
        :meth:`locate` names a cluster only for a position within this Mahalanobis distance
        of its mean (dimensionless, in standard deviations of the cluster plus the sighting's
        covariance). Default 4: in 3-D, 99.9 % of a Gaussian's mass lies within 4.03.
    ambiguous : tuple of str
        Symbols whose cluster another equally probable assignment gives to another symbol:
        the pooled common sense cannot tell which symbol the cluster is, so they ground none.
    further_clusters : dict
        Symbol -> indices of the clusters it grounds besides its best one (each led by it by
        :data:`LEFTOVER_LEAD` in its pooled row), by decreasing P(symbol | cluster);
        :meth:`clusters_of` lists all.
    ambiguous_clusters : tuple of int
        Clusters left over by the assignment whose pooled row no symbol leads by
        :data:`LEFTOVER_LEAD`: they ground none.
    """

    clusters: ReducedMixture
    explored: GaussianMixture
    labels: tuple[str, ...]
    symbols: tuple[str, ...]
    probabilities: NDArray[np.float64]
    constants: dict[str, int]
    max_mahalanobis: float = DEFAULT_MAX_MAHALANOBIS
    ambiguous: tuple[str, ...] = ()
    further_clusters: dict[str, tuple[int, ...]] = field(default_factory=dict)
    ambiguous_clusters: tuple[int, ...] = ()

    def probability(self, symbol: str, cluster: int) -> float:
        return float(self.probabilities[cluster, self._symbol_index(symbol)])

    def cluster_of(self, symbol: str) -> int:
        """Index of the best cluster of ``symbol`` (its constant of the one-to-one assignment)."""
        return self.constants[self._grounded_name(symbol)]

    def clusters_of(self, symbol: str) -> tuple[int, ...]:
        """Indices of every cluster grounding ``symbol``, its best cluster first."""
        name = self._grounded_name(symbol)
        return (self.constants[name], *self.further_clusters.get(name, ()))

    def symbol_of(self, cluster: int) -> str | None:
        """The symbol ``cluster`` grounds, or None (ambiguous, no opinion, or not assigned)."""
        k = check_int("cluster", cluster, minimum=0, maximum=self.clusters.n_components - 1)
        for symbol in self.constants:
            if k in self.clusters_of(symbol):
                return symbol
        return None

    def locate(self, position: ArrayLike, covariance: ArrayLike | None = None) -> str | None:
        """The grounded symbol whose cluster is most responsible for a sighting at ``position``.

        Parameters
        ----------
        position : array-like, shape (n_dims,)
            Where the object was seen, m.
        covariance : array-like, shape (n_dims, n_dims), optional
            The sighting's localisation covariance, m^2 (symmetric positive semi-definite).
            A sighting of a point drawn from cluster k is distributed N(mu_k, Sigma_k +
            covariance), so the gate and the responsibilities use that sum; without it the
            position is taken as exact.

        Returns
        -------
        str or None
            The symbol the winning cluster grounds (any of a symbol's clusters counts, see
            :meth:`clusters_of`). Only clusters within :attr:`max_mahalanobis` of ``position``
            compete; ``None`` when there is none, or when the winning cluster grounds no symbol.
        """
        c = self.clusters
        x = check_array("position", position, ndim=1)
        if x.shape[0] != c.n_dims:
            raise InvalidInputError(f"position must have {c.n_dims} coordinates, got {x.shape[0]}")
        spread = c.covariances
        if covariance is not None:
            spread = spread + _check_covariance(covariance, c.n_dims)[None]
        diff = x[None, :] - c.means
        distance = np.sqrt(np.einsum("kd,kd->k", diff, np.linalg.solve(
            spread, diff[..., None])[..., 0]))
        near = distance <= self.max_mahalanobis
        if not near.any():
            return None
        density = c.weights * _gaussian_density(x[None, None, :], c.means[None], spread[None])[0]
        return self.symbol_of(int(np.argmax(np.where(near, density, -np.inf))))

    def sample_position(self, symbol: str, rng: np.random.Generator) -> NDArray[np.float64]:
        """A position for ``putdown ?x symbol``, m, drawn from the explored locations of its
        clusters.

        A member observation of any of the symbol's clusters (:meth:`clusters_of`) is picked
        with probability proportional to its mixture weight and the position is drawn from its
        Gaussian, so targets lie where objects were actually put.
        """
        clusters = self.clusters_of(symbol)
        if not isinstance(rng, np.random.Generator):
            raise InvalidInputError(f"rng must be a numpy.random.Generator, got {type(rng)}")
        members = np.array([m for k in clusters for m in self.clusters.members[k]])
        weights = self.explored.weights[members]
        pick = int(members[rng.choice(len(members), p=weights / weights.sum())])
        return rng.multivariate_normal(self.explored.means[pick], self.explored.covariances[pick])

    def _grounded_name(self, symbol: str) -> str:
        name = str(symbol).lower()
        if name in self.ambiguous:
            raise UnknownNameError(
                f"symbol {symbol!r} is ambiguous: common sense gives the same probability to"
                f" another assignment; grounded: {list(self.constants)}")
        if name not in self.constants:
            raise UnknownNameError(
                f"symbol {symbol!r} is not grounded; grounded: {list(self.constants)}")
        return name

    def _symbol_index(self, symbol: str) -> int:
        name = str(symbol).lower()
        if name not in self.symbols:
            raise UnknownNameError(f"unknown symbol {symbol!r}; known: {list(self.symbols)}")
        return self.symbols.index(name)


def _check_covariance(covariance: ArrayLike, n_dims: int) -> NDArray[np.float64]:
    cov = check_array("covariance", covariance, shape=(n_dims, n_dims))
    if not np.allclose(cov, cov.T) or np.linalg.eigvalsh(0.5 * (cov + cov.T))[0] < 0.0:
        raise InvalidInputError(
            f"covariance must be a symmetric positive semi-definite ({n_dims}, {n_dims}) matrix"
            " (m^2)")
    return cov


def _pool(explored: LabelledMixture, common_sense: CommonSense, names: tuple[str, ...],
          clusters: ReducedMixture) -> NDArray[np.float64]:
    """P(symbol | cluster) pooled over the members whose label common sense knows."""
    known = np.array([label in common_sense.objects for label in explored.labels])
    opinions = np.array([[common_sense.probability(label, s) for s in names] if k
                         else [0.0] * len(names) for label, k in zip(explored.labels, known,
                                                                     strict=True)])
    weights = np.where(known, explored.mixture.weights, 0.0)
    pooled = np.zeros((clusters.n_components, len(names)))
    for k, members in enumerate(clusters.members):
        m = list(members)
        if weights[m].sum() > 0.0:
            pooled[k] = linear_opinion_pool(weights[m], opinions[m])
    return pooled


def _assign(pooled: NDArray[np.float64]) -> tuple[dict[int, int], list[int]]:
    """Symbol column -> cluster row of the most probable assignment (pairs of probability 0
    left out: no opinion grounds nothing), and the columns whose cluster another assignment of
    the same summed probability gives to another symbol (ties)."""
    rows, cols = linear_sum_assignment(pooled, maximize=True)
    best = float(pooled[rows, cols].sum())
    assignment = {int(col): int(r) for r, col in zip(rows, cols, strict=True)
                  if pooled[r, col] > 0.0}
    tied = [col for col, r in assignment.items() if _given_to_another(pooled, r, col, best)]
    return assignment, tied


def _given_to_another(pooled: NDArray[np.float64], row: int, col: int, best: float) -> bool:
    """Whether an assignment of summed probability ``best`` gives cluster ``row`` to a symbol
    other than ``col`` (so the probabilities cannot tell which symbol the cluster is)."""
    for other in range(pooled.shape[1]):
        if other == col or pooled[row, other] <= 0.0:
            continue
        rest = np.delete(np.delete(pooled, row, axis=0), other, axis=1)
        rest_rows, rest_cols = linear_sum_assignment(rest, maximize=True)
        if pooled[row, other] + rest[rest_rows, rest_cols].sum() >= best - _TIE_TOLERANCE:
            return True
    return False


def _ground_leftovers(pooled: NDArray[np.float64], assigned: set[int],
                      grounded: set[int]) -> tuple[dict[int, list[int]], list[int]]:
    """Symbol column -> leftover cluster rows whose pooled row it leads by
    :data:`LEFTOVER_LEAD` (grounded columns only), and the leftover rows without such a lead
    (ambiguous). A leftover without opinion, or led by a symbol that is not grounded itself,
    grounds nothing."""
    further: dict[int, list[int]] = {}
    ambiguous = []
    for row in sorted(set(range(len(pooled))) - assigned):
        p = pooled[row]
        order = np.argsort(-p, kind="stable")
        best = int(order[0])
        if p[best] <= 0.0:  # no opinion
            continue
        second = float(p[order[1]]) if len(p) > 1 else 0.0
        if p[best] < LEFTOVER_LEAD * second:
            ambiguous.append(row)
        elif best in grounded:
            further.setdefault(best, []).append(row)
    for col, rows in further.items():
        rows.sort(key=lambda r: -pooled[r, col])
    return further, ambiguous


def ground(
    explored: LabelledMixture,
    common_sense: CommonSense,
    symbols: Sequence[str],
    *,
    method: str = "runnalls",
    max_deviation: float | None = None,
    n_components: int | None = None,
    max_mahalanobis: float = DEFAULT_MAX_MAHALANOBIS,
    surfaces: SupportSurfaces | None = None,
) -> Grounding:
    """Cluster the explored support locations and ground ``symbols`` in the clusters.

    Parameters
    ----------
    explored : LabelledMixture
        Pickup/putdown observations with their object labels (positions in metres).
    common_sense : CommonSense
        P_L(location | object) (Table I by default in the experiments). Observations of
        objects it does not know shape the clusters but hold no opinion.
    symbols : sequence of str
        Location symbols to ground, e.g. ``("fridge", "table")``.
    method, max_deviation, n_components, surfaces
        Passed to :func:`comotion.spatial.reduce` (deviation in metres; with ``surfaces``
        no cluster holds observations of two support surfaces that no chain of neighbouring
        observations joins, see :class:`comotion.spatial.SupportSurfaces`).
    max_mahalanobis : float
        Gate of :meth:`Grounding.locate` (> 0, dimensionless; default 4).

    Returns
    -------
    Grounding
        Symbols whose best cluster the probabilities do not determine (a tie with another
        assignment, which gives its cluster to another symbol) are in ``ambiguous``, not in
        ``constants``; a symbol whose assigned cluster gives it probability 0 is not grounded.
        Clusters the assignment left over ground the most probable symbol of their pooled row
        (``further_clusters``) when it leads the next by :data:`LEFTOVER_LEAD`, are
        ``ambiguous_clusters`` when it does not, and ground nothing when they hold no opinion
        or their symbol is not grounded.
    """
    max_mahalanobis = check_number("max_mahalanobis", max_mahalanobis, minimum=0.0,
                                   exclusive_minimum=True)
    if not isinstance(explored, LabelledMixture):
        raise InvalidInputError(
            f"explored must be a LabelledMixture, got {type(explored).__name__}")
    names = tuple(common_sense.location_name(s) for s in symbols)
    if not names:
        raise InvalidInputError("symbols must name at least one location")
    clusters = reduce(explored.mixture, method, n_components=n_components,
                      max_deviation=max_deviation, surfaces=surfaces)
    pooled = _pool(explored, common_sense, names, clusters)
    assignment, tied = _assign(pooled)
    constants = {names[col]: row for col, row in assignment.items() if col not in tied}
    further, tied_rows = _ground_leftovers(pooled, set(assignment.values()),
                                           set(assignment) - set(tied))
    return Grounding(clusters, explored.mixture, explored.labels, names, pooled, constants,
                     max_mahalanobis, tuple(names[col] for col in sorted(tied)),
                     {names[col]: tuple(rows) for col, rows in sorted(further.items())},
                     tuple(tied_rows))

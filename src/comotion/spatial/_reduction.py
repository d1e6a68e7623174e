"""Gaussian-mixture reduction by greedy moment-preserving merges (S2, spatial generalisation).

Three published selection rules, each kept to its own cost:

``west``
    West (1993), "Approximating posterior distributions by mixtures", J. R. Stat. Soc. B 55,
    sec. 2.3, as benchmarked by Crouse, Willett, Pattipati and Svensson (2011), "A look at
    Gaussian mixture reduction algorithms", FUSION: repeatedly take the component of least
    weight (a merged component weighs the sum of its parts) and merge it into the component
    closest to it, the distance being the Kullback-Leibler divergence
    KL(N_least || N_other) of the two Gaussians (the distance of the authors' reference
    implementation, ``WestGaussReduction`` of the Tracker Component Library). Unlike the
    other two rules it never searches all pairs: the weight alone picks who is merged.
``runnalls``
    Runnalls (2007): merge the pair with the least upper bound on the KL discrimination,
    B(i, j) = 0.5 [(w_i + w_j) log det Sigma_ij - w_i log det Sigma_i - w_j log det Sigma_j].
    The pairwise matrix B is cached and only the merged component's row is recomputed; row
    minima are kept (a row whose minimum a merge raised is rescanned only when it comes
    first), so each step costs O(n).
``williams``
    Williams & Maybeck (2003): merge the pair whose merge gives the least integrated squared
    error between the *original* mixture and the reduced one, ISE(p_original, q_candidate).
    Each candidate's change of the ISE is kept as three cached terms (see the notes above
    :func:`_williams_kernel`); a merge costs three overlap integrals per remaining pair, and
    the overlaps of a new pair run only over the clusters merged so far (for a singleton
    the current and the original component cancel), so a dense mixture still costs O(n^3)
    overlaps in all: every candidate's ISE changes at every merge. In 3-D each pair's merged
    moments are kept from its creation, so the update costs the three overlaps alone (about
    5e8 of them for 1000 -> 10, some 50 ns each).
    Williams also considers deleting a component; that action is not offered here because
    every observation must stay in a cluster (its label feeds the opinion pool) and under a
    deviation bound a deletion is always admissible.

Stop conditions: a target number of components, or a maximum deviation M within a cluster,
where the deviation of a cluster is the square root of the largest eigenvalue of its
moment-matched covariance (a standard deviation, in the mixture's length unit). With a
deviation bound every method chooses, by its own rule, only among merges whose result has
deviation <= M, and stops when none is left. Memberships are hard.

Support surfaces (``surfaces``, a :class:`SupportSurfaces`, optional): a contiguity
constraint on the merges, as in contiguity-constrained agglomerative clustering (Ferligoj &
Batagelj (1982), "Clustering with relational constraint", Psychometrika 47, 413-426;
Murtagh (1985), "A survey of algorithms for contiguity-constrained clustering and related
problems", The Computer Journal 28, 82-88), applied to the greedy moment-preserving merges
of Runnalls (2007) and Crouse et al. (2011). Two input components are neighbours when their
means could lie on one support surface: at most ``max_gap`` apart along it (the Euclidean
distance in the coordinates ``surface_axes``, the floor plane by default) and at most
``max_step`` apart across it (in the other coordinates: the height); or, with
``max_stack_offset``, when they are at most that far apart along the surfaces at any height
(surfaces stacked above one another, the shelves of one cupboard, share a footprint). Two
clusters may merge only when a member of one is a neighbour of a member of the other, and
every method chooses, by its own rule, among those merges alone. A cluster is therefore
always connected in the neighbour graph of its members: two support surfaces at different
heights whose footprints lie further apart than ``max_stack_offset``, or on one level but
separated by a stretch wider than ``max_gap`` without observations, never share a cluster
however close their moments, while one surface observed without such a gap can still become
one cluster. The neighbourhood of a cluster is the union of its members' (a boolean matrix,
one row OR per merge), so the constraint costs O(n) per merge on top of each rule, and
O(n^2) to build.

All three loops are numba kernels built on one pair merge (:func:`_merge_pair`) and one
factorisation (:func:`_cholesky`). In 3-D their inner loops run on scalars (``_3d``
functions, which decline to the general path outside their range): West's and Runnalls' in
the same arithmetic (the same bits), Williams' overlaps by the closed-form inverse instead
of the factorisation (the same to round-off). A merge whose moment-matched covariance is not
positive definite in double precision (variances far below the spread of the means) is never
chosen; when only such merges are left before the target is reached, :func:`reduce` refuses
in one line instead of returning more components than asked.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from .._errors import InvalidInputError
from ..validation import check_array, check_choice, check_int, check_number
from ._mixture import GaussianMixture, ReducedMixture

__all__ = ["METHODS", "SupportSurfaces", "cluster_deviation", "reduce"]

METHODS = ("west", "runnalls", "williams")

Floats = NDArray[np.float64]
Ints = NDArray[np.int64]

# kernel outcome codes
_REACHED, _BOUNDED, _DEGENERATE = 0, 1, 2


def cluster_deviation(covariance: ArrayLike) -> NDArray[np.float64]:
    """Square root of the largest eigenvalue of (a stack of) covariance matrices.

    Parameters
    ----------
    covariance : array_like, shape (..., d, d)
        Finite, symmetric, positive semi-definite covariance(s), in the mixture's length unit
        squared.

    Returns
    -------
    ndarray, shape (...)
        The deviation of each covariance, in the mixture's length unit.
    """
    covariance = check_array("covariance", covariance)
    if covariance.ndim < 2 or covariance.shape[-1] != covariance.shape[-2] or (
        covariance.shape[-1] == 0
    ):
        raise InvalidInputError(
            f"covariance must be an array of shape (..., d, d) with d >= 1,"
            f" got an array of shape {covariance.shape}"
        )
    scale = max(1.0, float(np.max(np.abs(covariance), initial=0.0)))
    if not np.allclose(covariance, np.swapaxes(covariance, -1, -2), rtol=0.0,
                       atol=1e-9 * scale):
        raise InvalidInputError("covariance must be symmetric")
    eigenvalues = np.linalg.eigvalsh(covariance)
    if np.any(eigenvalues[..., 0] < -1e-9 * scale):
        raise InvalidInputError(
            "covariance must be positive semi-definite,"
            f" got an eigenvalue of {float(np.min(eigenvalues[..., 0])):g}"
        )
    return np.sqrt(np.maximum(eigenvalues[..., -1], 0.0))


def reduce(
    mixture: GaussianMixture,
    method: str,
    n_components: int | None = None,
    max_deviation: float | None = None,
    surfaces: SupportSurfaces | None = None,
) -> ReducedMixture:
    """Reduce ``mixture`` by greedy merges until a target count or a deviation bound.

    Parameters
    ----------
    mixture : GaussianMixture
    method : {"west", "runnalls", "williams"}
    n_components : int, optional
        Stop when this many components are left (>= 1).
    max_deviation : float, optional
        Maximum deviation M within a cluster, in the mixture's length unit (> 0).
    surfaces : SupportSurfaces, optional
        Which components may share a support surface (module notes): two clusters merge
        only when a member of one is a neighbour of a member of the other. None (default):
        any two may merge.

    Returns
    -------
    ReducedMixture
        The reduced mixture; ``members[k]`` lists the input components merged into cluster k.
        With ``n_components`` alone it has exactly ``min(n_components, n)`` components; with
        ``surfaces`` as well, more when no two of the remaining clusters are neighbours.

    Raises
    ------
    InvalidInputError
        When the target cannot be reached because every merge left would give a covariance
        that is not positive definite in double precision.
    """
    if not isinstance(mixture, GaussianMixture):
        raise InvalidInputError(f"mixture must be a GaussianMixture, got {type(mixture).__name__}")
    method = check_choice("method", method, METHODS)
    if n_components is None and max_deviation is None:
        raise InvalidInputError("give n_components or max_deviation (or both) to stop reduction")
    target = 1 if n_components is None else check_int("n_components", n_components, minimum=1)
    bound = math.inf if max_deviation is None else check_number(
        "max_deviation", max_deviation, minimum=0.0, exclusive_minimum=True)
    linked = _NO_LINKS if surfaces is None else _surface_links(surfaces, mixture)
    state = _Slots.of(mixture)
    bound2 = bound * bound
    if method == "west":
        outcome = _west_kernel(state.w, state.mu, state.cov, state.owner, target, bound2,
                               linked)
    elif method == "runnalls":
        outcome = _runnalls_kernel(state.w, state.mu, state.cov, state.owner, target, bound2,
                                   linked)
    else:
        outcome = _williams_kernel(state.w, state.mu, state.cov, state.owner, target,
                                   bound2, linked)
    if outcome == _DEGENERATE:
        raise _degenerate(mixture, target)
    try:
        return state.collect()
    except InvalidInputError:  # LAPACK rejects a merged covariance the kernel accepted
        raise _degenerate(mixture, target) from None


@dataclass(frozen=True)
class SupportSurfaces:
    """When two observations may lie on one support surface (see :func:`reduce`).

    Parameters
    ----------
    max_gap : float
        Largest distance between neighbouring observations along a surface, in the
        mixture's length unit (> 0): the widest stretch of one surface that may be
        unobserved.
    surface_axes : tuple of int
        The coordinates spanning a surface (distinct indices >= 0); default ``(0, 1)``, the
        floor plane of positions (x, y, z) with z up.
    max_step : float or None
        Largest distance across a surface (in the other coordinates: the height), in the
        mixture's length unit (> 0), e.g. a few localisation standard deviations; None:
        no limit.
    max_stack_offset : float or None
        Observations at most this far apart along the surfaces (> 0, in the mixture's length
        unit) are neighbours at any height: surfaces stacked above one another, the shelves
        of one cupboard, share a footprint and belong together. None: only ``max_gap`` and
        ``max_step`` make neighbours.
    """

    max_gap: float
    surface_axes: tuple[int, ...] = (0, 1)
    max_step: float | None = None
    max_stack_offset: float | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "max_gap", check_number(
            "max_gap", self.max_gap, minimum=0.0, exclusive_minimum=True))
        for name in ("max_step", "max_stack_offset"):
            if getattr(self, name) is not None:
                object.__setattr__(self, name, check_number(
                    name, getattr(self, name), minimum=0.0, exclusive_minimum=True))
        axes = self.surface_axes
        if isinstance(axes, (str, bytes)) or not isinstance(axes, Sequence):
            raise InvalidInputError(
                f"surface_axes must be a sequence of coordinate indices, got"
                f" {type(axes).__name__}")
        checked = tuple(check_int("surface_axes entries", a, minimum=0) for a in axes)
        if not checked or len(set(checked)) != len(checked):
            raise InvalidInputError(
                f"surface_axes must list distinct coordinates, got {list(axes)}")
        object.__setattr__(self, "surface_axes", checked)


def _surface_links(surfaces: SupportSurfaces, mixture: GaussianMixture) -> NDArray[np.bool_]:
    """linked[k, l]: components k and l are neighbours on a support surface."""
    if not isinstance(surfaces, SupportSurfaces):
        raise InvalidInputError(
            f"surfaces must be a SupportSurfaces, got {type(surfaces).__name__}")
    d = mixture.n_dims
    if max(surfaces.surface_axes) >= d:
        raise InvalidInputError(
            f"surface_axes must be coordinates of the {d}-D mixture (0..{d - 1}),"
            f" got {list(surfaces.surface_axes)}")
    along = np.zeros(d, dtype=np.bool_)
    along[list(surfaces.surface_axes)] = True
    step2 = math.inf if surfaces.max_step is None else surfaces.max_step**2
    stack2 = -1.0 if surfaces.max_stack_offset is None else surfaces.max_stack_offset**2
    return _neighbours(mixture.means, along, surfaces.max_gap**2, step2, stack2)


def _degenerate(mixture: GaussianMixture, target: int) -> InvalidInputError:
    variance = float(np.min(np.linalg.eigvalsh(mixture.covariances)))
    spread = float(np.max(np.ptp(mixture.means, axis=0)))
    return InvalidInputError(
        f"mixture cannot be reduced to {target} component(s) in double precision: its"
        f" covariances (smallest variance {variance:.3g}) are too small beside the spread of its"
        f" means ({spread:.3g}) for a merged covariance to stay positive definite; rescale or"
        f" regularise mixture.covariances")


@dataclass(frozen=True)
class _Slots:
    """Working copy of a mixture: slot k holds a component until it is merged away.

    ``owner[k]`` is the slot whose cluster holds input component k.
    """

    w: Floats
    mu: Floats
    cov: Floats
    owner: Ints

    @classmethod
    def of(cls, mixture: GaussianMixture) -> _Slots:
        return cls(mixture.weights.copy(), mixture.means.copy(), mixture.covariances.copy(),
                   np.arange(mixture.n_components, dtype=np.int64))

    def collect(self) -> ReducedMixture:
        """The surviving slots in order of their first member, with their members."""
        slots, first = np.unique(self.owner, return_index=True)
        slots = slots[np.argsort(first)]
        order = np.argsort(self.owner, kind="stable")
        bounds = np.searchsorted(self.owner[order], slots)
        ends = np.searchsorted(self.owner[order], slots, side="right")
        members = tuple(tuple(order[a:b].tolist()) for a, b in zip(bounds, ends, strict=True))
        cov = self.cov[slots]
        return ReducedMixture(self.w[slots], self.mu[slots],
                              0.5 * (cov + np.swapaxes(cov, 1, 2)), members=members)


# ------------------------------------------------------------------------------ primitives
_NO_LINKS = np.zeros((0, 0), dtype=np.bool_)  # no support surfaces: every pair may merge


@njit(cache=True)
def _neighbours(mu: Floats, along: NDArray[np.bool_], gap2: float, step2: float,
                stack2: float) -> NDArray[np.bool_]:
    """linked[k, l]: the means of k and l are at most sqrt(gap2) apart in the coordinates
    ``along`` and at most sqrt(step2) apart in the others, or at most sqrt(stack2) apart in
    the coordinates ``along`` (Euclidean distances; stack2 < 0: never)."""
    n, d = mu.shape
    linked = np.empty((n, n), dtype=np.bool_)
    for k in range(n):
        linked[k, k] = True
        for m in range(k + 1, n):
            on = 0.0
            across = 0.0
            for c in range(d):
                if along[c]:
                    on += (mu[k, c] - mu[m, c]) ** 2
                else:
                    across += (mu[k, c] - mu[m, c]) ** 2
            linked[k, m] = linked[m, k] = (on <= gap2 and across <= step2) or on <= stack2
    return linked


@njit(cache=True, inline="always")
def _may_merge(linked: NDArray[np.bool_], i: int, j: int) -> bool:
    """Whether clusters i and j are neighbours (always, without support surfaces)."""
    return linked.shape[0] == 0 or linked[i, j]


@njit(cache=True, inline="always")
def _join_links(linked: NDArray[np.bool_], i: int, j: int) -> None:
    """Cluster i takes over the neighbours of cluster j (merged into it)."""
    if linked.shape[0] == 0:
        return
    for k in range(linked.shape[0]):
        if linked[j, k]:
            linked[i, k] = linked[k, i] = True


@njit(cache=True, inline="always")
def _merge_pair(w: Floats, mu: Floats, cov: Floats, i: int, j: int, mu_out: Floats,
                cov_out: Floats) -> float:
    """Moment-preserving merge of slots i and j of (w, mu, cov) into ``mu_out, cov_out``.

    Returns the merged weight. ``mu_out``/``cov_out`` may be ``mu[i]``/``cov[i]`` (in place).
    Slots are passed by index, not as views, which keeps the kernels' inner loops cheap.
    """
    d = mu.shape[1]
    total = w[i] + w[j]
    a = w[i] / total
    b = w[j] / total
    for k in range(d):
        for m in range(d):
            cov_out[k, m] = (a * cov[i, k, m] + b * cov[j, k, m]
                             + a * b * (mu[i, k] - mu[j, k]) * (mu[i, m] - mu[j, m]))
    for k in range(d):
        mu_out[k] = a * mu[i, k] + b * mu[j, k]
    return total


@njit(cache=True, inline="always")
def _cholesky(a: Floats, out: Floats) -> bool:
    """Lower Cholesky factor of symmetric ``a`` into ``out``; False if not positive definite."""
    d = a.shape[0]
    for j in range(d):
        value = a[j, j]
        for k in range(j):
            value -= out[j, k] * out[j, k]
        if not value > 0.0:  # also catches NaN
            return False
        root = np.sqrt(value)
        out[j, j] = root
        for i in range(j + 1, d):
            value = a[i, j]
            for k in range(j):
                value -= out[i, k] * out[j, k]
            out[i, j] = value / root
    return True


@njit(cache=True, inline="always")
def _det_of_factor(chol: Floats) -> float:
    """det of L L^T from its factor L (may overflow to inf or underflow to 0)."""
    det = 1.0
    for k in range(chol.shape[0]):
        det *= chol[k, k] * chol[k, k]
    return det


@njit(cache=True, inline="always")
def _log_det_of_factor(chol: Floats) -> float:
    """log det of L L^T from its factor L; one log unless the product leaves double range."""
    det = _det_of_factor(chol)
    if 1e-300 < det < 1e300:
        return np.log(det)
    total = 0.0
    for k in range(chol.shape[0]):
        total += np.log(chol[k, k])
    return 2.0 * total


@njit(cache=True, inline="always")
def _log_det(a: Floats, chol: Floats) -> float:
    """log det of symmetric ``a``; NaN when it is not positive definite.

    Up to 3-D by its leading principal minors (Sylvester's criterion, no square roots: the
    Runnalls cost matrix evaluates this for every pair), above by :func:`_cholesky`.
    """
    d = a.shape[0]
    if d <= 3:
        minor1 = a[0, 0]
        minor2 = a[0, 0] * a[1, 1] - a[0, 1] * a[1, 0] if d >= 2 else minor1
        det = minor2
        if d == 3:
            det = (a[0, 0] * (a[1, 1] * a[2, 2] - a[1, 2] * a[2, 1])
                   - a[0, 1] * (a[1, 0] * a[2, 2] - a[1, 2] * a[2, 0])
                   + a[0, 2] * (a[1, 0] * a[2, 1] - a[1, 1] * a[2, 0]))
        in_range = abs(minor1) < 1e300 and abs(minor2) < 1e300 and 1e-300 < abs(det) < 1e300
        if in_range:  # else (overflow, underflow, NaN) the factorisation decides
            return np.log(det) if minor1 > 0.0 and minor2 > 0.0 and det > 0.0 else np.nan
    return _log_det_of_factor(chol) if _cholesky(a, chol) else np.nan


@njit(cache=True, inline="always")
def _within_bound(cov: Floats, bound2: float, work: Floats, chol: Floats) -> bool:
    """Largest eigenvalue of ``cov`` < bound2 (bound2 = inf: always), by one factorisation."""
    if bound2 == np.inf:
        return True
    d = cov.shape[0]
    for k in range(d):
        for m in range(d):
            work[k, m] = -cov[k, m]
        work[k, k] += bound2
    return _cholesky(work, chol)


@njit(cache=True, inline="always")
def _overlap(wa: Floats, ma: Floats, sa: Floats, a: int, wb: Floats, mb: Floats, sb: Floats,
             b: int, work: Floats, chol: Floats, vec: Floats) -> float:
    """wa[a] wb[b] N(ma[a]; mb[b], sa[a] + sb[b]), the overlap integral of two components."""
    d = ma.shape[1]
    for k in range(d):
        for m in range(d):
            work[k, m] = sa[a, k, m] + sb[b, k, m]
    if not _cholesky(work, chol):
        return np.nan
    quad = 0.0
    for i in range(d):
        value = ma[a, i] - mb[b, i]
        for k in range(i):
            value -= chol[i, k] * vec[k]
        vec[i] = value / chol[i, i]
        quad += vec[i] * vec[i]
    det = _det_of_factor(chol)
    for _ in range(d):
        det *= 2.0 * np.pi
    if 1e-300 < det < 1e300:
        return wa[a] * wb[b] * np.exp(-0.5 * quad) / np.sqrt(det)
    return wa[a] * wb[b] * np.exp(
        -0.5 * (quad + _log_det_of_factor(chol) + d * np.log(2.0 * np.pi)))


# ------------------------------------------------------------------------------------ West
@njit(cache=True, inline="always")
def _kl(mu: Floats, factors: Floats, inverse_factors: Floats, log_det: Floats, a: int,
        b: int) -> float:
    """KL(N_a || N_b) in nats between slots a and b, from their (inverse) Cholesky factors.

    tr(Sb^-1 Sa) = ||Lb^-1 La||_F^2 and the Mahalanobis term is ||Lb^-1 (mu_b - mu_a)||^2.
    """
    d = mu.shape[1]
    trace = 0.0
    quad = 0.0
    for i in range(d):
        for c in range(i + 1):
            value = 0.0
            for k in range(c, i + 1):
                value += inverse_factors[b, i, k] * factors[a, k, c]
            trace += value * value
        value = 0.0
        for k in range(i + 1):
            value += inverse_factors[b, i, k] * (mu[b, k] - mu[a, k])
        quad += value * value
    return 0.5 * (trace + quad - d + log_det[b] - log_det[a])


@njit(cache=True, inline="always")
def _kl_3d(mu: Floats, factors: Floats, inverse_factors: Floats, log_det: Floats, a: int,
           b: int) -> float:
    """:func:`_kl` for 3-D slots on scalars, in the same order of operations (same bits)."""
    f, g = factors, inverse_factors
    v00 = g[b, 0, 0] * f[a, 0, 0]
    v10 = g[b, 1, 0] * f[a, 0, 0] + g[b, 1, 1] * f[a, 1, 0]
    v11 = g[b, 1, 1] * f[a, 1, 1]
    v20 = g[b, 2, 0] * f[a, 0, 0] + g[b, 2, 1] * f[a, 1, 0] + g[b, 2, 2] * f[a, 2, 0]
    v21 = g[b, 2, 1] * f[a, 1, 1] + g[b, 2, 2] * f[a, 2, 1]
    v22 = g[b, 2, 2] * f[a, 2, 2]
    trace = v00 * v00 + v10 * v10 + v11 * v11 + v20 * v20 + v21 * v21 + v22 * v22
    e0 = mu[b, 0] - mu[a, 0]
    e1 = mu[b, 1] - mu[a, 1]
    e2 = mu[b, 2] - mu[a, 2]
    q0 = g[b, 0, 0] * e0
    q1 = g[b, 1, 0] * e0 + g[b, 1, 1] * e1
    q2 = g[b, 2, 0] * e0 + g[b, 2, 1] * e1 + g[b, 2, 2] * e2
    quad = q0 * q0 + q1 * q1 + q2 * q2
    return 0.5 * (trace + quad - 3 + log_det[b] - log_det[a])


@njit(cache=True)
def _factorise(cov: Floats, k: int, factors: Floats, inverse_factors: Floats) -> float:
    """Cholesky factor of slot k, its inverse (lower triangular) and log det; NaN if not PD."""
    d = cov.shape[1]
    if not _cholesky(cov[k], factors[k]):
        return np.nan
    for c in range(d):
        for i in range(d):
            value = 1.0 if i == c else 0.0
            for m in range(c, i):
                value -= factors[k, i, m] * inverse_factors[k, m, c]
            inverse_factors[k, i, c] = value / factors[k, i, i] if i >= c else 0.0
    return _log_det_of_factor(factors[k])


@njit(cache=True)
def _nearest_mergeable(i: int, distance: Floats, w: Floats, mu: Floats, cov: Floats,
                       bound2: float, merged_mu: Floats, merged_cov: Floats, work: Floats,
                       chol: Floats) -> int:
    """The partner of least distance whose merge with i is admissible and factorisable.

    -1 when there is none, -2 when one was refused only for not being factorisable.
    """
    refused = False
    while True:
        j = int(np.argmin(distance))
        if distance[j] == np.inf:
            return -2 if refused else -1
        _merge_pair(w, mu, cov, i, j, merged_mu, merged_cov)
        if not _cholesky(merged_cov, chol):
            refused = True
        elif _within_bound(merged_cov, bound2, work, chol):
            return j
        distance[j] = np.inf


@njit(cache=True)
def _west_kernel(w: Floats, mu: Floats, cov: Floats, owner: Ints, target: int,
                 bound2: float, linked: NDArray[np.bool_]) -> int:
    n, d = mu.shape
    alive = np.ones(n, dtype=np.bool_)
    factors = np.zeros((n, d, d))
    inverse_factors = np.zeros((n, d, d))
    log_det = np.empty(n)
    for k in range(n):
        log_det[k] = _factorise(cov, k, factors, inverse_factors)
    merged_mu = np.empty(d)
    merged_cov = np.empty((d, d))
    work = np.zeros((d, d))
    chol = np.zeros((d, d))
    distance = np.empty(n)
    count = n
    while count > target:
        least = -1
        partner = -1
        degenerate = False
        lightest = -1
        for k in range(n):
            if alive[k] and (lightest < 0 or w[k] < w[lightest]):
                lightest = k
        candidates = np.array([lightest])
        for attempt in range(2):
            if attempt == 1:  # the lightest has no mergeable partner: try all by weight
                live = np.nonzero(alive)[0]
                candidates = live[np.argsort(w[live], kind="mergesort")]
            for i in candidates:
                for j in range(n):
                    distance[j] = np.inf
                    if alive[j] and j != i and _may_merge(linked, i, j):
                        if np.isnan(log_det[i]) or np.isnan(log_det[j]):
                            degenerate = True
                        else:
                            distance[j] = (
                                _kl_3d(mu, factors, inverse_factors, log_det, i, j) if d == 3
                                else _kl(mu, factors, inverse_factors, log_det, i, j))
                partner = _nearest_mergeable(i, distance, w, mu, cov, bound2, merged_mu,
                                             merged_cov, work, chol)
                degenerate |= partner == -2
                if partner >= 0:
                    least = i
                    break
            if least >= 0:
                break
        if least < 0:
            return _DEGENERATE if degenerate else _BOUNDED
        w[least] = _merge_pair(w, mu, cov, least, partner, mu[least], cov[least])
        log_det[least] = _factorise(cov, least, factors, inverse_factors)
        alive[partner] = False
        _join_links(linked, least, partner)
        for k in range(n):
            if owner[k] == partner:
                owner[k] = least
        count -= 1
    return _REACHED


# -------------------------------------------------------------------------------- Runnalls
@njit(cache=True, inline="always")
def _merged_log_det_3d(w: Floats, mu: Floats, cov: Floats, i: int, j: int) -> float:
    """log det of the merge of 3-D slots i and j, NaN when out of the closed form's range.

    The same arithmetic as :func:`_merge_pair` then :func:`_log_det` (so the same bits),
    on scalars: the Runnalls matrix evaluates it for every pair and the stores of the
    generic path cost several times the arithmetic. NaN asks the caller for the
    factorisation (overflow, underflow, not positive definite).
    """
    total = w[i] + w[j]
    a = w[i] / total
    b = w[j] / total
    d0 = mu[i, 0] - mu[j, 0]
    d1 = mu[i, 1] - mu[j, 1]
    d2 = mu[i, 2] - mu[j, 2]
    c00 = a * cov[i, 0, 0] + b * cov[j, 0, 0] + a * b * d0 * d0
    c01 = a * cov[i, 0, 1] + b * cov[j, 0, 1] + a * b * d0 * d1
    c02 = a * cov[i, 0, 2] + b * cov[j, 0, 2] + a * b * d0 * d2
    c10 = a * cov[i, 1, 0] + b * cov[j, 1, 0] + a * b * d1 * d0
    c11 = a * cov[i, 1, 1] + b * cov[j, 1, 1] + a * b * d1 * d1
    c12 = a * cov[i, 1, 2] + b * cov[j, 1, 2] + a * b * d1 * d2
    c20 = a * cov[i, 2, 0] + b * cov[j, 2, 0] + a * b * d2 * d0
    c21 = a * cov[i, 2, 1] + b * cov[j, 2, 1] + a * b * d2 * d1
    c22 = a * cov[i, 2, 2] + b * cov[j, 2, 2] + a * b * d2 * d2
    minor2 = c00 * c11 - c01 * c10
    det = (c00 * (c11 * c22 - c12 * c21) - c01 * (c10 * c22 - c12 * c20)
           + c02 * (c10 * c21 - c11 * c20))
    if (0.0 < c00 < 1e300 and 0.0 < minor2 < 1e300 and 1e-300 < det < 1e300):
        return np.log(det)
    return np.nan


@njit(cache=True, inline="always")
def _runnalls_cost_3d(i: int, j: int, w: Floats, mu: Floats, cov: Floats,
                      log_det: Floats) -> float:
    """:func:`_runnalls_cost` of 3-D slots without a deviation bound; NaN: use the former."""
    merged_log_det = _merged_log_det_3d(w, mu, cov, i, j)
    return 0.5 * ((w[i] + w[j]) * merged_log_det - w[i] * log_det[i] - w[j] * log_det[j])


@njit(cache=True)
def _runnalls_cost(i: int, j: int, w: Floats, mu: Floats, cov: Floats, log_det: Floats,
                   bound2: float, merged_mu: Floats, merged_cov: Floats, work: Floats,
                   chol: Floats) -> float:
    """Runnalls' bound for merging i and j; inf if inadmissible, NaN if not factorisable."""
    total = _merge_pair(w, mu, cov, i, j, merged_mu, merged_cov)
    if not _within_bound(merged_cov, bound2, work, chol):
        return np.inf
    merged_log_det = _log_det(merged_cov, chol)
    return 0.5 * (total * merged_log_det - w[i] * log_det[i] - w[j] * log_det[j])


@njit(cache=True)
def _row_minimum(k: int, cost: Floats, alive: NDArray[np.bool_]) -> tuple[float, int]:
    best = np.inf
    where = -1
    for m in range(cost.shape[0]):
        if alive[m] and m != k and cost[k, m] < best:
            best = cost[k, m]
            where = m
    return best, where


@njit(cache=True)
def _runnalls_kernel(w: Floats, mu: Floats, cov: Floats, owner: Ints, target: int,
                     bound2: float, linked: NDArray[np.bool_]) -> int:
    n, d = mu.shape
    merged_mu = np.empty(d)
    merged_cov = np.empty((d, d))
    work = np.zeros((d, d))
    chol = np.zeros((d, d))
    log_det = np.empty(n)
    for i in range(n):
        log_det[i] = _log_det(cov[i], chol)
    # the 3-D closed form first, the general path only when it declines: the call stays
    # out of line (inlined, its buffers slow the closed form down several times)
    closed_form = bound2 == np.inf and d == 3
    cost = np.empty((n, n))
    for i in range(n):
        cost[i, i] = np.inf
        for j in range(i + 1, n):
            if not _may_merge(linked, i, j):
                cost[i, j] = np.inf
                continue
            c = _runnalls_cost_3d(i, j, w, mu, cov, log_det) if closed_form else np.nan
            if np.isnan(c):
                c = _runnalls_cost(i, j, w, mu, cov, log_det, bound2, merged_mu, merged_cov,
                                   work, chol)
            cost[i, j] = c
    for i in range(n):  # mirrored in a second pass: row-wise stores above, one strided pass
        for j in range(i):
            cost[i, j] = cost[j, i]
    alive = np.ones(n, dtype=np.bool_)
    row_min = np.empty(n)
    row_arg = np.empty(n, dtype=np.int64)
    for i in range(n):
        row_min[i], row_arg[i] = _row_minimum(i, cost, alive)
    # stale[k]: row_min[k] is only a lower bound of row k (its minimum entry was raised or
    # removed by a merge); such a row is rescanned when it comes first, not at every merge
    stale = np.zeros(n, dtype=np.bool_)
    count = n
    while count > target:
        i = _least_row(row_min, alive)
        while i >= 0 and stale[i]:
            row_min[i], row_arg[i] = _row_minimum(i, cost, alive)
            stale[i] = False
            i = _least_row(row_min, alive)
        if i < 0:
            for k in range(n):
                for m in range(n):
                    if alive[k] and alive[m] and k != m and np.isnan(cost[k, m]):
                        return _DEGENERATE
            return _BOUNDED
        j = row_arg[i]
        if j < i:
            i, j = j, i
        w[i] = _merge_pair(w, mu, cov, i, j, mu[i], cov[i])
        log_det[i] = _log_det(cov[i], chol)
        alive[j] = False
        _join_links(linked, i, j)
        count -= 1
        for k in range(n):
            if owner[k] == j:
                owner[k] = i
        row_min[i] = np.inf
        row_arg[i] = -1
        stale[i] = False
        for k in range(n):  # row i anew, and what it changes in every other row's minimum
            if not alive[k] or k == i:
                continue
            c = np.inf
            if _may_merge(linked, i, k):
                c = _runnalls_cost_3d(i, k, w, mu, cov, log_det) if closed_form else np.nan
            if np.isnan(c):
                c = _runnalls_cost(i, k, w, mu, cov, log_det, bound2, merged_mu, merged_cov,
                                   work, chol)
            cost[i, k] = c
            cost[k, i] = c
            if c < row_min[i]:
                row_min[i] = c
                row_arg[i] = k
            # every entry of row k but (k, i) and (k, j) is unchanged and >= row_min[k]
            if c < row_min[k] or (row_arg[k] == i and not stale[k] and c == row_min[k]):
                row_min[k] = c
                row_arg[k] = i
                stale[k] = False
            elif row_arg[k] == i or row_arg[k] == j:
                stale[k] = True
    return _REACHED


@njit(cache=True)
def _least_row(row_min: Floats, alive: NDArray[np.bool_]) -> int:
    """The first live row of least ``row_min``, -1 when every one is inf."""
    best = np.inf
    where = -1
    for k in range(row_min.shape[0]):
        if alive[k] and row_min[k] < best:
            best = row_min[k]
            where = k
    return where


# -------------------------------------------------------------------------------- Williams
# With p the original mixture, q the current one and d_kl = m_kl - q_k - q_l the change that
# merging live slots k and l makes to q, the ISE after that merge is
#     ||q + d_kl - p||^2 = ||q - p||^2 + ||d_kl||^2 + 2 <d_kl, q - p>,
# so the greedy rule takes the pair of least ||d_kl||^2 + 2 (X_kl - V_k - V_l), with
#     X_kl = <m_kl, q - p>,  V_k = <q_k, q - p>   (<a, b>: overlap integral).
# q - p is the sum over clusters of (their merged component - their original members), zero
# for a singleton, so X and V of a new pair need overlaps only with the merged clusters and
# their members. A merge of i and j adds d_ij to q: every X_kl gains <m_kl, d_ij> (three
# overlaps per pair, the O(n^2) part of a step), every V_k gains <q_k, d_ij> (from the overlap
# matrix Q of the live components, of which one row is new), and ||d_kl||^2 only changes for
# the new pairs (i, k). Pairs are stored with k < l.
class _Merged(NamedTuple):
    """Scratch for one merged component (stacks of one) and the factorisations."""

    w: Floats
    mu: Floats
    cov: Floats
    work: Floats
    chol: Floats
    vec: Floats


@njit(cache=True)
def _allocate_merged(d: int) -> _Merged:
    return _Merged(np.empty(1), np.empty((1, d)), np.empty((1, d, d)), np.zeros((d, d)),
                   np.zeros((d, d)), np.empty(d))


@njit(cache=True, inline="always")
def _overlap_3d(wa: float, a0: float, a1: float, a2: float, s00: float, s10: float,
                s11: float, s20: float, s21: float, s22: float, w: Floats, mu: Floats,
                cov: Floats, b: int) -> float:
    """:func:`_overlap` of a 3-D component given by scalars (lower triangle of its covariance)
    and slot b, by the closed-form inverse; NaN when out of its range (use :func:`_overlap`).
    """
    t00 = s00 + cov[b, 0, 0]
    t10 = s10 + cov[b, 1, 0]
    t11 = s11 + cov[b, 1, 1]
    t20 = s20 + cov[b, 2, 0]
    t21 = s21 + cov[b, 2, 1]
    t22 = s22 + cov[b, 2, 2]
    c00 = t11 * t22 - t21 * t21
    c10 = t20 * t21 - t10 * t22
    c20 = t10 * t21 - t11 * t20
    c11 = t00 * t22 - t20 * t20
    c21 = t10 * t20 - t00 * t21
    c22 = t00 * t11 - t10 * t10
    det = t00 * c00 + t10 * c10 + t20 * c20
    if not (t00 > 0.0 and c22 > 0.0 and 1e-290 < det < 1e290):
        return np.nan
    e0 = a0 - mu[b, 0]
    e1 = a1 - mu[b, 1]
    e2 = a2 - mu[b, 2]
    quad = (c00 * e0 * e0 + c11 * e1 * e1 + c22 * e2 * e2
            + 2.0 * (c10 * e0 * e1 + c20 * e0 * e2 + c21 * e1 * e2)) / det
    return wa * w[b] * np.exp(-0.5 * quad) / np.sqrt(248.05021344239853 * det)  # (2 pi)^3


@njit(cache=True, inline="always")
def _merge_3d(w: Floats, mu: Floats, cov: Floats, k: int, l: int) -> tuple[
        float, float, float, float, float, float, float, float, float, float]:
    """:func:`_merge_pair` of 3-D slots k and l on scalars: weight, mean, lower triangle."""
    total = w[k] + w[l]
    a = w[k] / total
    b = w[l] / total
    d0 = mu[k, 0] - mu[l, 0]
    d1 = mu[k, 1] - mu[l, 1]
    d2 = mu[k, 2] - mu[l, 2]
    return (total, a * mu[k, 0] + b * mu[l, 0], a * mu[k, 1] + b * mu[l, 1],
            a * mu[k, 2] + b * mu[l, 2],
            a * cov[k, 0, 0] + b * cov[l, 0, 0] + a * b * d0 * d0,
            a * cov[k, 1, 0] + b * cov[l, 1, 0] + a * b * d1 * d0,
            a * cov[k, 1, 1] + b * cov[l, 1, 1] + a * b * d1 * d1,
            a * cov[k, 2, 0] + b * cov[l, 2, 0] + a * b * d2 * d0,
            a * cov[k, 2, 1] + b * cov[l, 2, 1] + a * b * d2 * d1,
            a * cov[k, 2, 2] + b * cov[l, 2, 2] + a * b * d2 * d2)


@njit(cache=True, inline="always")
def _pair_moments(moments: Floats, k: int, l: int) -> tuple[
        float, float, float, float, float, float, float, float, float, float]:
    """The stored :func:`_merge_3d` of the pair (k, l), k < l."""
    v = moments[k, l]
    return v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8], v[9]


@njit(cache=True, inline="always")
def _store_moments(moments: Floats, k: int, l: int, w: Floats, mu: Floats,
                   cov: Floats) -> None:
    """Keep :func:`_merge_3d` of the pair (k, l), k < l, until k or l is merged."""
    v = moments[k, l]
    v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8], v[9] = _merge_3d(w, mu, cov, k, l)


@njit(cache=True, inline="always")
def _change_3d(moments: Floats, w: Floats, mu: Floats, cov: Floats, k: int, l: int, i: int,
               j: int, new_w: Floats, new_mu: Floats, new_cov: Floats) -> float:
    """<m_kl, q_new - q_i - q_j> in 3-D on scalars; NaN: use :func:`_change`."""
    mw, m0, m1, m2, s00, s10, s11, s20, s21, s22 = _pair_moments(moments, k, l)
    change = -_overlap_3d(mw, m0, m1, m2, s00, s10, s11, s20, s21, s22, w, mu, cov, i)
    change -= _overlap_3d(mw, m0, m1, m2, s00, s10, s11, s20, s21, s22, w, mu, cov, j)
    change += _overlap_3d(mw, m0, m1, m2, s00, s10, s11, s20, s21, s22, new_w, new_mu,
                          new_cov, 0)
    return change


@njit(cache=True)
def _change(w: Floats, mu: Floats, cov: Floats, k: int, l: int, i: int, j: int,
            new_w: Floats, new_mu: Floats, new_cov: Floats, m: _Merged) -> float:
    """<m_kl, q_new - q_i - q_j>, any dimension."""
    m.w[0] = _merge_pair(w, mu, cov, k, l, m.mu[0], m.cov[0])
    change = -_overlap(m.w, m.mu, m.cov, 0, w, mu, cov, i, m.work, m.chol, m.vec)
    change -= _overlap(m.w, m.mu, m.cov, 0, w, mu, cov, j, m.work, m.chol, m.vec)
    change += _overlap(m.w, m.mu, m.cov, 0, new_w, new_mu, new_cov, 0, m.work, m.chol, m.vec)
    return change


@njit(cache=True)
def _williams_kernel(w: Floats, mu: Floats, cov: Floats, owner: Ints, target: int,
                     bound2: float, linked: NDArray[np.bool_]) -> int:
    """Greedy least-ISE merges against the original mixture (see the notes above)."""
    n, d = mu.shape
    m = _allocate_merged(d)
    w0, mu0, cov0 = w.copy(), mu.copy(), cov.copy()
    alive = np.ones(n, dtype=np.bool_)
    size = np.ones(n, dtype=np.int64)
    gram = np.empty((n, n))  # Q
    for k in range(n):
        for l in range(k, n):
            gram[k, l] = gram[l, k] = _overlap(w, mu, cov, k, w, mu, cov, l, m.work, m.chol,
                                               m.vec)
    residual = np.zeros(n)  # V; q = p at the start
    cross = np.zeros((n, n))  # X
    change2 = np.empty((n, n))  # ||d_kl||^2
    admissible = np.zeros((n, n), dtype=np.bool_)
    merged_originals = np.empty(n, dtype=np.int64)  # originals not in a singleton, in order
    n_merged = 0
    # the merged moments of every pair (3-D): the same for a pair until one of it is merged
    moments = np.empty((n, n, 10) if d == 3 else (1, 1, 10))
    for k in range(n):
        for l in range(k + 1, n):
            change2[k, l], admissible[k, l] = _new_pair(k, l, w, mu, cov, gram, bound2, m)
            admissible[k, l] &= _may_merge(linked, k, l)
            if d == 3:
                _store_moments(moments, k, l, w, mu, cov)
    new_w = np.empty(1)
    new_mu = np.empty((1, d))
    new_cov = np.empty((1, d, d))
    new_row = np.empty(n)
    count = n
    while count > target:
        i, j, degenerate = _williams_choice(cross, residual, change2, admissible, alive)
        if i < 0:
            return _DEGENERATE if degenerate else _BOUNDED
        if count - 1 == target:  # the last merge: no choice follows, no term to update
            w[i] = _merge_pair(w, mu, cov, i, j, mu[i], cov[i])
            for k in range(n):
                if owner[k] == j:
                    owner[k] = i
            return _REACHED
        new_w[0] = _merge_pair(w, mu, cov, i, j, new_mu[0], new_cov[0])
        _update_crosses(i, j, w, mu, cov, new_w, new_mu, new_cov, cross, admissible, alive,
                        moments, m)
        for k in range(n):
            if alive[k] and k != i and k != j:
                new_row[k] = _overlap(w, mu, cov, k, new_w, new_mu, new_cov, 0, m.work,
                                      m.chol, m.vec)
                residual[k] += new_row[k] - gram[k, i] - gram[k, j]
        for x in (i, j):
            if size[x] == 1:
                merged_originals[n_merged] = x  # a singleton's original is its own slot
                n_merged += 1
        w[i] = new_w[0]
        mu[i] = new_mu[0]
        cov[i] = new_cov[0]
        alive[j] = False
        _join_links(linked, i, j)
        size[i] += size[j]
        for k in range(n):
            if owner[k] == j:
                owner[k] = i
        for k in range(n):
            if alive[k] and k != i:
                gram[k, i] = gram[i, k] = new_row[k]
        gram[i, i] = _overlap(w, mu, cov, i, w, mu, cov, i, m.work, m.chol, m.vec)
        residual[i] = _against_residual(w, mu, cov, i, gram[i], alive, size, owner, w0, mu0,
                                        cov0, merged_originals[:n_merged], m)
        for k in range(n):
            if alive[k] and k != i:
                a, b = (i, k) if i < k else (k, i)
                change2[a, b], admissible[a, b] = _new_pair(a, b, w, mu, cov, gram, bound2, m)
                admissible[a, b] &= _may_merge(linked, a, b)
                x = np.nan
                if d == 3:
                    _store_moments(moments, a, b, w, mu, cov)
                    x = _cross_3d(moments, a, b, w, mu, cov, alive, size, w0, mu0, cov0,
                                  merged_originals[:n_merged])
                if np.isnan(x):
                    m.w[0] = _merge_pair(w, mu, cov, a, b, m.mu[0], m.cov[0])
                    x = _against_residual(
                        m.w, m.mu, m.cov, 0, _overlaps_with_merged(m, w, mu, cov, alive, size),
                        alive, size, owner, w0, mu0, cov0, merged_originals[:n_merged], m)
                cross[a, b] = x
        count -= 1
    return _REACHED


@njit(cache=True)
def _new_pair(k: int, l: int, w: Floats, mu: Floats, cov: Floats, gram: Floats,
              bound2: float, m: _Merged) -> tuple[float, bool]:
    """||m_kl - q_k - q_l||^2 and whether m_kl is within the deviation bound."""
    m.w[0] = _merge_pair(w, mu, cov, k, l, m.mu[0], m.cov[0])
    own = (_overlap(m.w, m.mu, m.cov, 0, w, mu, cov, k, m.work, m.chol, m.vec)
           + _overlap(m.w, m.mu, m.cov, 0, w, mu, cov, l, m.work, m.chol, m.vec))
    self_overlap = _overlap(m.w, m.mu, m.cov, 0, m.w, m.mu, m.cov, 0, m.work, m.chol, m.vec)
    value = self_overlap - 2.0 * own + gram[k, k] + gram[l, l] + 2.0 * gram[k, l]
    return value, _within_bound(m.cov[0], bound2, m.work, m.chol)


@njit(cache=True)
def _overlaps_with_merged(m: _Merged, w: Floats, mu: Floats, cov: Floats,
                          alive: NDArray[np.bool_], size: Ints) -> Floats:
    """<m, q_c> for every live cluster c of more than one member (0 elsewhere)."""
    row = np.zeros(w.shape[0])
    for c in range(w.shape[0]):
        if alive[c] and size[c] > 1:
            row[c] = _overlap(m.w, m.mu, m.cov, 0, w, mu, cov, c, m.work, m.chol, m.vec)
    return row


@njit(cache=True)
def _against_residual(wa: Floats, ma: Floats, sa: Floats, a: int, with_clusters: Floats,
                      alive: NDArray[np.bool_], size: Ints, owner: Ints, w0: Floats,
                      mu0: Floats, cov0: Floats, merged_originals: Ints, m: _Merged) -> float:
    """<g, q - p> of component a of (wa, ma, sa), given <g, q_c> of the merged clusters c."""
    value = 0.0
    for c in range(with_clusters.shape[0]):
        if alive[c] and size[c] > 1:
            value += with_clusters[c]
    for r in merged_originals:
        value -= _overlap(wa, ma, sa, a, w0, mu0, cov0, r, m.work, m.chol, m.vec)
    return value


@njit(cache=True)
def _cross_3d(moments: Floats, k: int, l: int, w: Floats, mu: Floats, cov: Floats,
              alive: NDArray[np.bool_], size: Ints, w0: Floats, mu0: Floats, cov0: Floats,
              merged_originals: Ints) -> float:
    """X_kl = <m_kl, q - p> in 3-D on scalars, as :func:`_against_residual`; NaN: use it."""
    mw, m0, m1, m2, s00, s10, s11, s20, s21, s22 = _pair_moments(moments, k, l)
    value = 0.0
    for c in range(w.shape[0]):
        if alive[c] and size[c] > 1:
            value += _overlap_3d(mw, m0, m1, m2, s00, s10, s11, s20, s21, s22, w, mu, cov, c)
    for r in merged_originals:
        value -= _overlap_3d(mw, m0, m1, m2, s00, s10, s11, s20, s21, s22, w0, mu0, cov0, r)
    return value


@njit(cache=True)
def _update_crosses(i: int, j: int, w: Floats, mu: Floats, cov: Floats, new_w: Floats,
                    new_mu: Floats, new_cov: Floats, cross: Floats,
                    admissible: NDArray[np.bool_], alive: NDArray[np.bool_],
                    moments: Floats, m: _Merged) -> None:
    """X_kl += <m_kl, q_new - q_i - q_j> for every live pair apart from i and j.

    A pair beyond the deviation bound stays so until it is replaced (and its X computed
    anew), so its X is never read and not kept up to date.
    """
    n, d = mu.shape
    for k in range(n):
        if not alive[k] or k in (i, j):
            continue
        for l in range(k + 1, n):
            if not alive[l] or l in (i, j) or not admissible[k, l]:
                continue
            change = (_change_3d(moments, w, mu, cov, k, l, i, j, new_w, new_mu, new_cov)
                      if d == 3 else np.nan)
            if np.isnan(change):
                change = _change(w, mu, cov, k, l, i, j, new_w, new_mu, new_cov, m)
            cross[k, l] += change


@njit(cache=True)
def _williams_choice(cross: Floats, residual: Floats, change2: Floats,
                     admissible: NDArray[np.bool_], alive: NDArray[np.bool_]
                     ) -> tuple[int, int, bool]:
    """The live pair (k < l) whose merge gives the least ISE against the original."""
    n = cross.shape[0]
    best = np.inf
    best_k = -1
    best_l = -1
    degenerate = False
    for k in range(n):
        if not alive[k]:
            continue
        for l in range(k + 1, n):
            if not alive[l] or not admissible[k, l]:
                continue
            cost = change2[k, l] + 2.0 * (cross[k, l] - residual[k] - residual[l])
            if np.isnan(cost):
                degenerate = True
            elif cost < best:
                best = cost
                best_k = k
                best_l = l
    return best_k, best_l, degenerate

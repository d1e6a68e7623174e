"""Lifted (supervector) analysis of the coupling-term ILC of G4/G5 (eqs 37-43).

The learned coupling force ``F_c`` is the ILC input, the measured force ``F`` its output. With
the one-sample shift of (37), ``F_c,i+1(j) = Q (F_c,i(j) + L e_i(j + 1))``, the lifted plant
maps ``F_c(0..T)`` to ``F(1..T+1)``: a lower-triangular Toeplitz matrix whose diagonal is the
first Markov parameter ``C B1`` of the zero-order-hold discretisation. The learning matrix
``Q (I - L P)`` is then triangular with every eigenvalue equal to ``Q (1 - L C B1)``.

That spectral radius (42) only says the epochs converge *eventually*: the triangular Toeplitz
matrix is far from normal, so its powers can grow by many orders of magnitude before they
decay (G-fig7's set-up at L = 3 has rho = 0.36 and grows 1e5-fold in 40 epochs). The error
falls monotonically in the 2-norm, epoch by epoch, iff the induced 2-norm (largest singular
value) of ``Q (I - L P)`` is below 1: :func:`ilc_norm_bound`, reported beside rho.

That norm needs a dense SVD, O(T^3). Because ``Q (I - L P)`` is lower-triangular Toeplitz (a
causal, time-invariant lifted map) the frequency domain bounds it from above (the
frequency-domain monotone-convergence condition of the ILC literature): the (T+1) x (T+1)
section of multiplication by the polynomial ``t(z) = sum_k t_k z^k`` of its first column has
2-norm at most ``max_{|z|=1} |t(z)|``. :func:`ilc_norm_bounds` evaluates that maximum by one
zero-padded FFT with a certified grid correction, a power-iteration lower bound beside it, and
the exact norm only when the two straddle 1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg import expm

from .._errors import InvalidInputError
from ..validation import check_array, check_int, check_number, check_positive
from ._coupled import StateSpace, coupled_state_space
from ._overflow import finite

#: Bytes the lifted analysis may allocate; larger ``samples`` are refused before allocating.
#: 4 GiB admits the G experiments' longest epochs (4000 samples, about 1.2 GiB) on a small
#: machine and refuses the sizes that exhaust it (20000 samples would need about 30 GiB).
LIFTED_MEMORY_BOUND = 4 * 2**30
# analyse_ilc holds about 7.5 (T + 1) x (T + 1) float64 matrices at its peak (P and its lag
# indices, Q (I - L P), LAPACK's copies for the eigenvalues and the 2-norm, the solve of (43);
# measured with ru_maxrss at T = 1000 and 2000); 10 leaves a margin.
_LIFTED_MATRICES = 10
#: Largest ``samples`` T whose lifted matrices fit in :data:`LIFTED_MEMORY_BOUND`.
MAX_LIFTED_SAMPLES = math.isqrt(LIFTED_MEMORY_BOUND // (8 * _LIFTED_MATRICES)) - 1

__all__ = [
    "LIFTED_MEMORY_BOUND",
    "MAX_LIFTED_SAMPLES",
    "DiscreteSystem",
    "IlcAnalysis",
    "IlcRun",
    "NormBounds",
    "analyse_ilc",
    "asymptotic_error",
    "check_l",
    "check_q",
    "discretize_zoh",
    "exogenous_response",
    "ilc_norm_bound",
    "ilc_norm_bounds",
    "ilc_stable_l_range",
    "ilc_symbol_bound",
    "learning_matrix",
    "lifted_plant",
    "markov_parameters",
    "simulate_ilc",
    "spectral_radius",
]


def check_q(value: float) -> float:
    """Validate the ILC filter gain ``q`` (dimensionless, 0 < q <= 1).

    The one check of Q in comotion (:class:`comotion.coupling.CouplingILC` uses it too).
    """
    return check_number("q", value, minimum=0.0, maximum=1.0, exclusive_minimum=True)


def check_l(value: float) -> float:
    """Validate the ILC learning gain ``l`` (dimensionless, finite, >= 0; 0 learns nothing).

    The one check of L in comotion (:class:`comotion.coupling.CouplingILC` uses it too).
    """
    return check_number("l", value, minimum=0.0)


def ilc_stable_l_range(q: float, cb1: float) -> tuple[float, float]:
    """The learning gains ``L >= 0`` for which the lifted ILC is asymptotically stable.

    Stability (42) holds when ``rho(Q (I - L P)) = |q (1 - L cb1)| < 1``.

    Parameters
    ----------
    q : float
        Filter gain ``Q`` (dimensionless), ``0 < q <= 1``.
    cb1 : float
        First Markov parameter ``C B1`` of the discretised plant (N of force per N of learned
        coupling force over one sample; dimensionless).

    Returns
    -------
    (lo, hi) : tuple of float
        ``rho < 1`` exactly for ``lo < L < hi``, and also at ``L = lo = 0`` when ``q < 1``.
        ``hi`` is ``math.inf`` only when ``cb1 == 0`` and ``q < 1``. When no ``L >= 0`` is
        stable (``q == 1`` and ``cb1 <= 0``) the empty range ``(0.0, 0.0)`` is returned.

    Raises
    ------
    InvalidInputError
        If ``q`` is not in (0, 1] or ``cb1`` is not a finite number.
    """
    q = check_q(q)
    cb1 = check_number("cb1", cb1)
    # |1 - L cb1| < 1/q  <=>  1 - 1/q < L cb1 < 1 + 1/q
    low_product, high_product = 1.0 - 1.0 / q, 1.0 + 1.0 / q
    if cb1 == 0.0:
        return (0.0, math.inf) if q < 1.0 else (0.0, 0.0)
    with np.errstate(all="ignore"):
        if cb1 > 0.0:
            lo, hi = low_product / np.float64(cb1), high_product / np.float64(cb1)
        else:
            lo, hi = high_product / np.float64(cb1), low_product / np.float64(cb1)
    finite("the stable range of L, (1 +- 1/q) / cb1,", np.array([lo, hi]), q=q, cb1=cb1)
    lo, hi = max(float(lo), 0.0), float(hi)
    return (lo, hi) if hi > lo else (0.0, 0.0)


@dataclass(frozen=True)
class DiscreteSystem:
    """Zero-order-hold discretisation ``x(j+1) = Ad x(j) + Bd u(j)``, ``F(j) = C x(j)`` (38)-(39).

    Attributes
    ----------
    Ad : ndarray, shape (n, n)
        Discrete system matrix (dimensionless).
    Bd : ndarray, shape (n, m)
        Discrete input matrix; column 0 is ``B1`` (learned force ``F_c``), 1 is ``B2`` (``F_d``),
        2 is ``B3`` (``Phi``).
    C : ndarray, shape (1, n)
        Output matrix (force, N).
    dt : float
        Sampling (control) period (s).
    """

    Ad: NDArray[np.float64]
    Bd: NDArray[np.float64]
    C: NDArray[np.float64]
    dt: float

    @property
    def cb1(self) -> float:
        """First Markov parameter ``C B1`` (N of force per N of ``F_c`` after one sample)."""
        return float((self.C @ self.Bd[:, 0])[0])


@dataclass(frozen=True)
class IlcAnalysis:
    """Stability and asymptotic error of the lifted ILC (41)-(43).

    Attributes
    ----------
    spectral_radius : float
        ``rho(Q (I - L P))`` (dimensionless).
    stable : bool
        ``spectral_radius < 1`` (42).
    l_range : tuple of float
        ``(lo, hi)`` of :func:`ilc_stable_l_range` for this ``q`` and ``cb1``.
    cb1 : float
        First Markov parameter ``C B1`` (dimensionless).
    asymptotic_error : ndarray, shape (T + 1,)
        ``e_inf(j) = F_d - F(j + 1)`` of (43) (N); NaN-filled when unstable.
    exogenous : ndarray, shape (T + 1,)
        ``r(j)``: force at sample ``j + 1`` without learning (N).
    norm_bound : float
        ``||Q (I - L P)||_2``, the largest singular value (:func:`ilc_norm_bound`); NaN
        (and ``monotone`` False) for a result built without it.
    monotone : bool
        ``norm_bound < 1``: the error's 2-norm shrinks every epoch. When ``stable`` but not
        ``monotone`` the epochs can grow (transiently, by orders of magnitude) before they
        converge.
    """

    spectral_radius: float
    stable: bool
    l_range: tuple[float, float]
    cb1: float
    asymptotic_error: NDArray[np.float64]
    exogenous: NDArray[np.float64]
    norm_bound: float = math.nan
    monotone: bool = False


@dataclass(frozen=True)
class IlcRun:
    """Epoch-by-epoch ILC on the discrete system, simulated sample by sample.

    Attributes
    ----------
    errors : ndarray, shape (epochs + 1, T + 1)
        ``e_i(j + 1) = F_d - F_i(j + 1)`` (N) of every epoch ``i = 0..epochs``.
    learned : ndarray, shape (epochs + 1, T + 1)
        ``F_c,i(j)`` (N) applied in each epoch.
    """

    errors: NDArray[np.float64]
    learned: NDArray[np.float64]

    @property
    def max_abs_error(self) -> NDArray[np.float64]:
        """``max_j |e_i(j)|`` per epoch (N)."""
        return np.max(np.abs(self.errors), axis=1)


def discretize_zoh(system: StateSpace, dt: float) -> DiscreteSystem:
    """Zero-order-hold discretisation at the control period ``dt`` (s), via one matrix exponential.

    Parameters
    ----------
    system : StateSpace
        Continuous system, e.g. from :func:`comotion.analysis.coupled_state_space`.
    dt : float
        Sampling period (s), > 0.

    Returns
    -------
    DiscreteSystem
    """
    dt = check_positive("dt", dt)
    if not isinstance(system, StateSpace):
        raise InvalidInputError(f"system must be a StateSpace, got {type(system).__name__}")
    n, m = system.B.shape
    augmented = np.zeros((n + m, n + m))
    augmented[:n, :n] = system.A
    augmented[:n, n:] = system.B
    with np.errstate(all="ignore"):
        exponential = expm(augmented * dt)
    if not np.all(np.isfinite(exponential)):
        raise InvalidInputError(
            f"the zero-order hold expm([[A, B], [0, 0]] dt) overflows: dt={dt!r} is too large "
            f"for the system's rates (largest |A| entry {np.max(np.abs(system.A)):.3g} 1/s)")
    return DiscreteSystem(exponential[:n, :n], exponential[:n, n:], system.C.copy(), dt)


def _check_samples(samples: int) -> int:
    return check_int("samples", samples, minimum=1)


def _check_lifted_samples(samples: int) -> int:
    """``samples`` whose (T + 1) x (T + 1) lifted matrices fit in :data:`LIFTED_MEMORY_BOUND`."""
    samples = _check_samples(samples)
    if samples > MAX_LIFTED_SAMPLES:
        need = _LIFTED_MATRICES * 8 * (samples + 1) ** 2
        raise InvalidInputError(
            f"samples must be an integer <= {MAX_LIFTED_SAMPLES}, got {samples}: its lifted "
            f"(T+1)x(T+1) matrices would need about {need / 2**30:.1f} GiB, more than the bound "
            f"of {LIFTED_MEMORY_BOUND // 2**20} MiB")
    return samples


def _check_growth(what: str, values: NDArray[np.float64], samples: int) -> None:
    """Raise when a sample-by-sample recursion overflowed (an unstable discretised system)."""
    bad = np.flatnonzero(~np.isfinite(values))
    if bad.size:
        raise InvalidInputError(
            f"{what} overflows at sample {int(bad[0])}: the discretised system grows too fast "
            f"for samples={samples}")


def _check_discrete(system: DiscreteSystem) -> DiscreteSystem:
    if not isinstance(system, DiscreteSystem):
        raise InvalidInputError(
            f"system must be a DiscreteSystem, got {type(system).__name__}")
    return system


def markov_parameters(system: DiscreteSystem, samples: int) -> NDArray[np.float64]:
    """``h(m) = C Ad^m B1`` for ``m = 0..samples`` (dimensionless).

    Parameters
    ----------
    system : DiscreteSystem
    samples : int
        ``T`` (>= 1).

    Returns
    -------
    ndarray, shape (T + 1,)
    """
    system = _check_discrete(system)
    samples = _check_samples(samples)
    column = system.Bd[:, 0].copy()
    values = np.empty(samples + 1)
    with np.errstate(all="ignore"):
        for m in range(samples + 1):
            values[m] = (system.C @ column)[0]
            column = system.Ad @ column
    _check_growth("the Markov parameter C Ad^m B1", values, samples)
    return values


def lifted_plant(system: DiscreteSystem, samples: int) -> NDArray[np.float64]:
    """The lifted plant ``P`` of (40) with the one-sample shift of (37).

    ``P[j, m] = C Ad^(j - m) B1`` for ``j >= m``: it maps ``F_c(0..T)`` to ``F(1..T+1)``, so the
    first Markov parameter ``C B1`` is on the diagonal.

    Parameters
    ----------
    system : DiscreteSystem
    samples : int
        ``T`` (>= 1, <= :data:`MAX_LIFTED_SAMPLES`); ``P`` is ``(T + 1) x (T + 1)``.

    Returns
    -------
    ndarray, shape (T + 1, T + 1)
    """
    system = _check_discrete(system)
    samples = _check_lifted_samples(samples)
    h = markov_parameters(system, samples)
    index = np.arange(samples + 1)
    lag = index[:, None] - index[None, :]
    return np.where(lag >= 0, h[np.clip(lag, 0, None)], 0.0)


def exogenous_response(system: DiscreteSystem, samples: int, *, f_d: float = 0.0,
                       phi: ArrayLike = 0.0, x0: ArrayLike | None = None) -> NDArray[np.float64]:
    """``r(j)``: the force at sample ``j + 1`` with ``F_c = 0`` (N), for ``j = 0..T``.

    Parameters
    ----------
    system : DiscreteSystem
    samples : int
        ``T`` (>= 1).
    f_d : float
        Desired force ``F_d`` (N), constant.
    phi : float or array_like, shape (T + 1,)
        ``Phi(j) = alpha_z beta_z (g_1 - g_2) + f_1 - f_2`` at each sample.
    x0 : array_like, shape (n,), optional
        Initial state (zero: the paper's zero initial conditions, footnote 1).

    Returns
    -------
    ndarray, shape (T + 1,)
    """
    system = _check_discrete(system)
    samples = _check_samples(samples)
    f_d = check_number("f_d", f_d)
    n = system.Ad.shape[0]
    phi = np.broadcast_to(check_array("phi", phi), (samples + 1,)) if np.ndim(phi) == 0 else \
        check_array("phi", phi, shape=(samples + 1,))
    state = np.zeros(n) if x0 is None else check_array("x0", x0, shape=(n,)).copy()
    response = np.empty(samples + 1)
    with np.errstate(all="ignore"):
        for j in range(samples + 1):
            state = system.Ad @ state + system.Bd[:, 1] * f_d + system.Bd[:, 2] * phi[j]
            response[j] = (system.C @ state)[0]
    _check_growth("the exogenous response r(j)", response, samples)
    return response


def learning_matrix(P: ArrayLike, q: float, l: float) -> NDArray[np.float64]:
    """``Q (I - L P)`` of (41) with ``Q = q I`` and ``L = l I``."""
    q, l = check_q(q), check_l(l)
    P = _check_square("P", P)
    return q * (np.eye(P.shape[0]) - l * P)


def ilc_norm_bound(P: ArrayLike, q: float, l: float) -> float:
    """Induced 2-norm ``||Q (I - L P)||_2`` of the lifted epoch-to-epoch map (dimensionless).

    The largest singular value bounds the growth of the error's 2-norm from one epoch to the
    next; below 1 the ILC converges monotonically. It is never below the spectral radius.

    Parameters
    ----------
    P : array_like, shape (T + 1, T + 1)
        Lifted plant from :func:`lifted_plant` (or any square lifted map of the input).
    q, l : float
        Filter gain (0 < q <= 1) and learning gain (>= 0).
    """
    return float(np.linalg.norm(learning_matrix(P, q, l), 2))


#: Relative rounding allowance of the FFT sums, times ``sum_k |t_k|``: a few hundred ulps, far
#: above the error of a radix-2 FFT of the sizes used (about log2(size) ulps).
_FFT_ROUNDING = 1e-13
# Power iterations of the lower bound: each costs two FFT products; the sinusoid at the
# symbol's peak is already close to the top singular vector of a long section.
_POWER_ITERATIONS = 4


def _learning_column(markov: ArrayLike, q: float, l: float) -> NDArray[np.float64]:
    """First column ``t`` of ``Q (I - L P)``: ``q (1 - l h_0), -q l h_1, ..., -q l h_T``."""
    q, l = check_q(q), check_l(l)
    h = check_array("markov", markov, ndim=1, min_length=1)
    column = -q * l * h
    column[0] += q
    return column


def _default_grid(n: int) -> int:
    # >= 16 n keeps the grid correction below 1 % (1.006 at n = 801, in cache: 16384 points)
    return max(4096, 1 << (16 * n - 1).bit_length())


def ilc_symbol_bound(markov: ArrayLike, q: float, l: float, *, grid: int | None = None
                     ) -> float:
    """Upper bound of ``||Q (I - L P)||_2`` from the symbol of the lifted Toeplitz map.

    ``Q (I - L P)`` is the ``N x N`` lower-triangular Toeplitz matrix of its first column
    ``t`` (``N = T + 1``), the section of multiplication by ``t(z) = sum_k t_k z^k`` on
    l2, so ``||Q (I - L P)||_2 <= max_w |t(e^jw)|`` for any Markov parameters (the section's
    norm never exceeds the operator's; it tends to it as N grows). The maximum is taken on
    ``grid`` equally spaced frequencies (one zero-padded FFT) and corrected for the points in
    between: ``g = |t|^2`` is a trigonometric polynomial of degree ``n = N - 1``, so by
    Bernstein's inequality ``|g''| <= n^2 max g``, and at the nearest grid point (at most
    ``pi / grid`` away from the maximum, where g' = 0) ``g >= max g (1 - (n pi / grid)^2 / 2)``.
    The result is ``max_grid |t| / sqrt(1 - (n pi / grid)^2 / 2)`` plus a rounding allowance
    of ``1e-13 sum |t_k|``: never below the true 2-norm.

    Parameters
    ----------
    markov : array_like, shape (T + 1,)
        Markov parameters ``h(m) = C Ad^m B1`` (:func:`markov_parameters`).
    q, l : float
        Filter gain (0 < q <= 1) and learning gain (>= 0).
    grid : int, optional
        FFT size, a power of two >= 4 (T + 1); default the next power of two >= 16 (T + 1)
        and >= 4096 (a correction factor below 1.01).

    Returns
    -------
    float
        Dimensionless.
    """
    column = _learning_column(markov, q, l)
    n = column.size
    if grid is None:
        grid = _default_grid(n)
    grid = check_int("grid", grid, minimum=4 * n)
    if grid & (grid - 1):
        raise InvalidInputError(f"grid must be a power of two >= {4 * n}, got {grid}")
    peak = float(np.max(np.abs(np.fft.rfft(column, grid))))
    spread = (n - 1) * math.pi / grid
    return (peak / math.sqrt(1.0 - 0.5 * spread * spread)
            + _FFT_ROUNDING * float(np.sum(np.abs(column))))


@dataclass(frozen=True)
class NormBounds:
    """Bounds of the induced 2-norm ``||Q (I - L P)||_2`` of the lifted ILC (dimensionless).

    Attributes
    ----------
    lower, upper : float
        ``lower <= ||Q (I - L P)||_2 <= upper``; equal when ``exact``.
    exact : bool
        The norm was computed exactly (dense SVD) because the bounds straddled 1.
    """

    lower: float
    upper: float
    exact: bool

    @property
    def monotone(self) -> bool:
        """``upper < 1``: the error's 2-norm shrinks every epoch (proven, not estimated)."""
        return self.upper < 1.0


def _power_lower_bound(column: NDArray[np.float64], grid: int) -> float:
    """``max ||T v|| / ||v||`` over a few power iterations of ``T^T T`` (a lower bound of
    ``||T||_2``), from the sinusoid at the symbol's peak; products by FFT (``T^T = J T J``)."""
    n = column.size
    spectrum = np.fft.rfft(column, grid)
    peak = int(np.argmax(np.abs(spectrum)))
    v = np.cos(2.0 * math.pi * peak / grid * np.arange(n))
    best = 0.0
    for _ in range(_POWER_ITERATIONS):
        norm_v = math.sqrt(float(v @ v))
        if norm_v == 0.0:
            break
        u = np.fft.irfft(spectrum * np.fft.rfft(v, grid), grid)[:n]
        best = max(best, math.sqrt(float(u @ u)) / norm_v)
        v = np.fft.irfft(spectrum * np.fft.rfft(u[::-1], grid), grid)[:n][::-1]
    return max(0.0, best - _FFT_ROUNDING * float(np.sum(np.abs(column))))


def ilc_norm_bounds(markov: ArrayLike, q: float, l: float) -> NormBounds:
    """``||Q (I - L P)||_2`` bounded from both sides, exact only where that decides monotony.

    The upper bound is :func:`ilc_symbol_bound`; below 1 (monotone) the lower one is the
    spectral radius ``|t_0|``, else a few power iterations. When ``upper < 1`` (monotone) or
    ``lower >= 1`` (not monotone) the answer is conclusive and costs O(T log T); otherwise
    the lifted matrix is built and its 2-norm computed (dense SVD, O(T^3), for
    ``T <=`` :data:`MAX_LIFTED_SAMPLES`; beyond that the bounds are returned).

    Parameters
    ----------
    markov : array_like, shape (T + 1,)
        Markov parameters ``h(m) = C Ad^m B1`` (:func:`markov_parameters`).
    q, l : float
        Filter gain (0 < q <= 1) and learning gain (>= 0).

    Returns
    -------
    NormBounds
    """
    column = _learning_column(markov, q, l)
    grid = _default_grid(column.size)
    upper = ilc_symbol_bound(markov, q, l, grid=grid)
    if upper < 1.0:
        return NormBounds(float(abs(column[0])), upper, exact=False)  # the spectral radius
    lower = min(_power_lower_bound(column, grid), upper)
    if lower >= 1.0 or column.size - 1 > MAX_LIFTED_SAMPLES:
        return NormBounds(lower, upper, exact=False)
    index = np.arange(column.size)
    lag = index[:, None] - index[None, :]
    matrix = np.where(lag >= 0, column[np.clip(lag, 0, None)], 0.0)
    exact = float(np.linalg.norm(matrix, 2))
    return NormBounds(exact, exact, exact=True)


def spectral_radius(matrix: ArrayLike) -> float:
    """Largest eigenvalue modulus of a square matrix (numerical eigenvalues, LAPACK geev)."""
    matrix = _check_square("matrix", matrix)
    return float(np.max(np.abs(np.linalg.eigvals(matrix))))


def _check_square(name: str, value: ArrayLike) -> NDArray[np.float64]:
    matrix = check_array(name, value, ndim=2)
    if matrix.shape[0] != matrix.shape[1] or matrix.shape[0] == 0:
        raise InvalidInputError(f"{name} must be a non-empty square matrix, got {matrix.shape}")
    return matrix


def asymptotic_error(P: ArrayLike, q: float, l: float, f_d: float,
                     r: ArrayLike) -> NDArray[np.float64]:
    """The asymptotic ILC error (43), ``[I - P (I - Q(I - L P))^-1 Q L] (F_d - r)`` (N).

    Parameters
    ----------
    P : array_like, shape (T + 1, T + 1)
        Lifted plant from :func:`lifted_plant`.
    q, l : float
        Filter gain (0 < q <= 1) and learning gain (>= 0).
    f_d : float
        Desired force (N).
    r : array_like, shape (T + 1,)
        Exogenous response from :func:`exogenous_response` (N).

    Returns
    -------
    ndarray, shape (T + 1,)
        The limit of ``e_i(j + 1)`` as the epoch ``i`` grows.
    """
    P = _check_square("P", P)
    r = check_array("r", r, shape=(P.shape[0],))
    f_d = check_number("f_d", f_d)
    q, l = check_q(q), check_l(l)
    identity = np.eye(P.shape[0])
    fixed_gain = np.linalg.solve(identity - q * (identity - l * P), q * l * identity)
    return (identity - P @ fixed_gain) @ (f_d - r)


def simulate_ilc(system: DiscreteSystem, samples: int, q: float, l: float, epochs: int, *,
                 f_d: float = 0.0, phi: ArrayLike = 0.0) -> IlcRun:
    """Run the ILC (37) for ``epochs`` epochs, each simulated sample by sample on (38)-(39).

    Epoch 0 applies ``F_c = 0``; after epoch ``i``, ``F_c,i+1(j) = q (F_c,i(j) + l e_i(j + 1))``.
    This does not use the lifted matrix, so it checks :func:`lifted_plant` independently.

    Parameters
    ----------
    system : DiscreteSystem
    samples : int
        ``T`` (>= 1); each epoch has ``T + 1`` input samples.
    q, l : float
        Filter gain (0 < q <= 1) and learning gain (>= 0).
    epochs : int
        Number of learning updates (>= 0).
    f_d : float
        Desired force (N).
    phi : float or array_like, shape (T + 1,)
        ``Phi(j)`` as in :func:`exogenous_response`.

    Returns
    -------
    IlcRun
    """
    samples = _check_samples(samples)
    q, l = check_q(q), check_l(l)
    epochs = check_int("epochs", epochs, minimum=0)
    if 16 * (epochs + 1) * (samples + 1) > LIFTED_MEMORY_BOUND:
        raise InvalidInputError(
            f"epochs * samples is too large: (epochs+1)={epochs + 1} x (T+1)={samples + 1} "
            f"errors and inputs would need more than the bound of "
            f"{LIFTED_MEMORY_BOUND // 2**20} MiB")
    f_d = check_number("f_d", f_d)
    phi = np.broadcast_to(check_array("phi", phi), (samples + 1,)) if np.ndim(phi) == 0 else \
        check_array("phi", phi, shape=(samples + 1,))
    learned = np.zeros((epochs + 1, samples + 1))
    errors = np.empty((epochs + 1, samples + 1))
    for epoch in range(epochs + 1):
        errors[epoch] = f_d - _epoch_forces(system, learned[epoch], f_d, phi)
        if epoch < epochs:
            learned[epoch + 1] = q * (learned[epoch] + l * errors[epoch])
    return IlcRun(errors, learned)


def _epoch_forces(system: DiscreteSystem, learned: NDArray[np.float64], f_d: float,
                  phi: NDArray[np.float64]) -> NDArray[np.float64]:
    """``F(j + 1)`` for ``j = 0..T`` from rest, with ``F_c(j)`` held over each sample."""
    state = np.zeros(system.Ad.shape[0])
    forces = np.empty(learned.size)
    with np.errstate(over="ignore", invalid="ignore"):
        for j, value in enumerate(learned):
            state = system.Ad @ state + system.Bd @ np.array([value, f_d, phi[j]])
            forces[j] = (system.C @ state)[0]
    return forces


def analyse_ilc(alpha_z: float, beta_z: float, tau: float, c: float, k: float, c2: float,
                q: float, l: float, dt: float, samples: int, *, f_d: float = 0.0,
                phi: float = 0.0, form: str = "derived") -> IlcAnalysis:
    """Lifted ILC analysis of the coupled DMPs: spectral radius (42), stable range, error (43).

    Parameters
    ----------
    alpha_z, beta_z, tau, c, k, c2 : float
        As in :func:`comotion.analysis.coupled_state_space` (coupling level ``"both"``).
    q : float
        Filter gain ``Q`` (dimensionless), 0 < q <= 1.
    l : float
        Learning gain ``L`` (dimensionless), >= 0.
    dt : float
        Control period of the zero-order hold (s), > 0.
    samples : int
        ``T`` (>= 1, <= :data:`MAX_LIFTED_SAMPLES`); the lifted matrices are
        ``(T + 1) x (T + 1)``.
    f_d : float
        Desired force (N).
    phi : float
        Constant ``Phi = alpha_z beta_z (g_1 - g_2) + f_1 - f_2`` (the paper's case ``f = 0``).
    form : {"derived", "printed"}
        Which ``A`` to use, see :func:`comotion.analysis.coupled_state_space`.

    Returns
    -------
    IlcAnalysis
    """
    q, l = check_q(q), check_l(l)
    samples = _check_lifted_samples(samples)
    system = discretize_zoh(coupled_state_space(alpha_z, beta_z, tau, c, k, c2, form=form), dt)
    P = lifted_plant(system, samples)
    rho = spectral_radius(learning_matrix(P, q, l))
    norm = ilc_norm_bound(P, q, l)
    r = exogenous_response(system, samples, f_d=f_d, phi=phi)
    stable = rho < 1.0
    error = asymptotic_error(P, q, l, f_d, r) if stable else np.full(samples + 1, np.nan)
    return IlcAnalysis(rho, bool(stable), ilc_stable_l_range(q, system.cb1), system.cb1,
                       error, r, norm_bound=norm, monotone=bool(norm < 1.0))

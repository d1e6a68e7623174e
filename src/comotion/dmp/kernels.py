"""Public numba kernels of the DMP core, for compiled code that composes a DMP step.

:class:`comotion.dmp.DMP` and :class:`comotion.dmp.TimeDMP` own validation and state; these
kernels are their inner loops, free of Python objects so that a step costs about a microsecond.
Other subpackages (the cooperative DMPs of :mod:`comotion.coupling.kernels`, the interaction
learner, a Cartesian DMP) compose them through this module only.

Status codes
    Every kernel that takes measured inputs, and every rollout, returns a :class:`Status`
    instead of raising:
    ``Status.OK`` (0), ``Status.NON_FINITE_INPUT`` (1, a NaN or inf among the inputs; nothing
    was changed) or ``Status.STATE_DIVERGED`` (3, the integrated state overflowed: the inputs
    were finite, the dynamics were not). ``WEIGHTS_DIVERGED`` is for composed kernels; the
    Cartesian step adds ``NON_UNIT_QUATERNION`` (a measured quaternion off the unit sphere by
    more than ``QUATERNION_TOLERANCE``; nothing was changed).
    :func:`all_finite` is the one finiteness check all kernels use.

Phase-DMP buffer (``DMP.kernel_buffer``)
    One contiguous float64 buffer, in blocks given by :func:`packed_layout`: for a small DMP,
    unboxing arguments and building multi-dimensional views cost more than the arithmetic.

    * ``params`` (``N_PARAMS``): scalars indexed by :class:`Param` (t, phase x, tau, gains,
      control period dt, sub-steps per period, :class:`Integrator`, and where the activations
      carried between RK4 steps are valid).
    * ``state`` (``N_STATE_ROWS * n_dims``, row-major): rows of ``n_dims`` indexed by
      :class:`StateRow` (y, z, goal, the last velocity-level input C, dy/dt, then
      ``N_SCRATCH_ROWS`` scratch rows from ``StateRow.SCRATCH``).
    * ``weights`` (``n_dims * n_weights``, row-major): forcing-term weights.
    * ``basis`` (``N_BASIS_ROWS * n_weights``): rows indexed by :class:`BasisRow` (centres,
      widths h_i, three rows of activations scratch: RK4 needs three phases at once, then the
      activations an RK4 step ended at, which the next step starts from).

Cartesian-DMP buffer (``CartesianDMP.kernel_buffer``)
    Blocks given by :func:`cartesian_layout`: ``params`` (``N_PARAMS``, the phase DMP's
    :class:`Param`), ``state`` (``N_CARTESIAN_STATE``) at the offsets of :class:`CartesianSlot`
    (pose (x, y, z, qw, qx, qy, qz), the scaled velocities z and eta, goal pose, last
    velocity-level input, twist, scratch), ``weights`` (6 * n_weights: x, y, z, then the three
    rotation-vector components) and ``basis`` as for the phase DMP.

Time-DMP blocks (``TimeDMP.kernel_blocks()``)
    ``params`` (``N_TIME_PARAMS``) indexed by :class:`TimeParam`; ``state``
    (``N_TIME_STATE_ROWS``, n_dims) indexed by :class:`TimeStateRow`; ``weights`` (n_dims,
    n_weights); ``basis`` (2, n_weights): centres and widths sigma in normalised time.

The enums are ``IntEnum``: numba folds their members to integer constants inside ``njit``
code, so naming an index costs nothing.
"""

from __future__ import annotations

import math
from enum import IntEnum
from typing import NamedTuple

import numpy as np
from numba import njit

__all__ = [
    "NEGLIGIBLE_EXPONENT",
    "N_BASIS_ROWS",
    "N_PARAMS",
    "N_SCRATCH_ROWS",
    "N_STATE_ROWS",
    "N_TIME_PARAMS",
    "N_TIME_STATE_ROWS",
    "BasisRow",
    "Integrator",
    "PackedLayout",
    "Param",
    "StateRow",
    "Status",
    "TimeParam",
    "TimeStateRow",
    "all_finite",
    "dmp_rollout",
    "dmp_step",
    "forcing_term",
    "normalized_sum",
    "packed_layout",
    "packed_offsets",
    "row",
    "sigmoid_phase",
    "state_block",
    "time_dmp_integrate",
    "time_dmp_rollout",
    "time_dmp_step",
]


class Status(IntEnum):
    """Status codes returned by the compiled kernels of dmp, coupling and interaction."""

    OK = 0
    NON_FINITE_INPUT = 1
    WEIGHTS_DIVERGED = 2
    STATE_DIVERGED = 3
    NON_UNIT_QUATERNION = 4


class Param(IntEnum):
    """Scalars of the phase-DMP ``params`` block."""

    T = 0  # time of the current state, s
    X = 1  # phase
    TAU = 2  # execution time, s
    ALPHA_Z = 3
    BETA_Z = 4
    ALPHA_X = 5
    DT = 6  # control period, s
    N_SUB = 7  # integration sub-steps per control period
    METHOD = 8  # an Integrator
    # RK4 activations carried from one dmp_step to the next (basis row CARRIED): valid for the
    # phase CARRIED_X while CARRIED_HI > CARRIED_LO; a rebuild of the basis clears them
    CARRIED_X = 9
    CARRIED_LO = 10
    CARRIED_HI = 11
    CARRIED_TOTAL = 12


N_PARAMS = len(Param)


class Integrator(IntEnum):
    """Integration scheme of the phase DMP (``Param.METHOD``)."""

    EULER = 0
    RK4 = 1


class StateRow(IntEnum):
    """Rows (each n_dims long) of the phase-DMP ``state`` block."""

    Y = 0
    Z = 1
    GOAL = 2
    CV_PREV = 3  # the velocity-level input C of the last step
    YD = 4
    SCRATCH = 5  # first of N_SCRATCH_ROWS scratch rows


N_SCRATCH_ROWS = 1  # the forcing term of the Euler sub-step
N_STATE_ROWS = StateRow.SCRATCH + N_SCRATCH_ROWS


class BasisRow(IntEnum):
    """Rows (each n_weights long) of the phase-DMP ``basis`` block."""

    CENTERS = 0
    WIDTHS = 1
    ACTIVATIONS = 2  # first of three scratch rows (RK4 evaluates three phases at once)
    CARRIED = 5  # RK4 activations at the phase Param.CARRIED_X, kept between steps


N_BASIS_ROWS = len(BasisRow) + 2


class PackedLayout(NamedTuple):
    """Slices of the blocks of a phase-DMP buffer; ``size`` is the buffer's length."""

    params: slice
    state: slice
    weights: slice
    basis: slice
    size: int


@njit(cache=True)
def packed_offsets(n_dims: int, n_weights: int) -> tuple[int, int, int, int]:
    """Start offsets of the state, weights and basis blocks of a phase-DMP buffer, and its
    length (the params block starts at 0)."""
    state = N_PARAMS
    weights = state + N_STATE_ROWS * n_dims
    basis = weights + n_dims * n_weights
    return state, weights, basis, basis + N_BASIS_ROWS * n_weights


def packed_layout(n_dims: int, n_weights: int) -> PackedLayout:
    """The blocks of a phase-DMP buffer (see the module docstring)."""
    state, weights, basis, size = packed_offsets(n_dims, n_weights)
    return PackedLayout(slice(0, state), slice(state, weights), slice(weights, basis),
                        slice(basis, size), size)


# Kernels whose exponent exceeds the smallest one by more than this contribute less than
# exp(-40) ~ 4e-18 of the largest activation: below double rounding after normalisation.
NEGLIGIBLE_EXPONENT = 40.0


@njit(cache=True, fastmath=True)
def _weighted_sum(weights: np.ndarray, start: int, psi: np.ndarray, lo: int, hi: int) -> float:
    total = 0.0
    for i in range(lo, hi):
        total += weights[start + i] * psi[i]
    return total


@njit(cache=True)
def _activations(x: float, centers: np.ndarray, widths: np.ndarray,
                 psi: np.ndarray) -> tuple[int, int, float]:
    """Activations at phase ``x`` relative to the largest, into ``psi``; returns the range
    ``[lo, hi)`` holding every kernel within ``NEGLIGIBLE_EXPONENT`` (the others are 0) and
    their sum."""
    n_weights = centers.shape[0]
    smallest = np.inf
    for i in range(n_weights):
        diff = x - centers[i]
        psi[i] = widths[i] * diff * diff
        smallest = min(smallest, psi[i])
    lo, hi = n_weights, 0
    total = 0.0
    for i in range(n_weights):
        exponent = psi[i] - smallest
        if exponent < NEGLIGIBLE_EXPONENT:
            psi[i] = math.exp(-exponent)
            total += psi[i]
            lo = min(lo, i)
            hi = i + 1
        else:
            psi[i] = 0.0
    return lo, hi, total


@njit(cache=True)
def normalized_sum(x: float, weights: np.ndarray, centers: np.ndarray, widths: np.ndarray,
                   psi: np.ndarray, out: np.ndarray) -> None:
    """sum_i w_i psi_i(x) / sum_i psi_i(x) for every row of ``weights``, into ``out``.

    ``weights`` is row-major (n_rows * n_weights,); ``psi`` is scratch of n_weights. The
    activations are computed relative to the largest one (the normalisation cancels the common
    factor), which cannot underflow, and kernels below ``NEGLIGIBLE_EXPONENT`` are skipped, so
    a call costs the few kernels near the phase rather than all of them.
    """
    n_weights = centers.shape[0]
    lo, hi, total = _activations(x, centers, widths, psi)
    for d in range(out.shape[0]):
        out[d] = _weighted_sum(weights, d * n_weights, psi, lo, hi) / total


@njit(cache=True)
def forcing_term(x: float, weights: np.ndarray, centers: np.ndarray, widths: np.ndarray,
             psi: np.ndarray, out: np.ndarray) -> None:
    """The DMP forcing term f(x) = x sum_i w_i psi_i(x) / sum_i psi_i(x) (G1), into ``out``."""
    normalized_sum(x, weights, centers, widths, psi, out)
    for d in range(out.shape[0]):
        out[d] *= x


@njit(cache=True)
def all_finite(a: np.ndarray) -> bool:
    """Whether every element of ``a`` is finite: the one check of all comotion kernels."""
    for v in a.flat:  # noqa: SIM110 - an explicit loop compiles to a tight early-exit scan
        if not math.isfinite(v):
            return False
    return True


# ``start`` of :func:`_integrate` when no activations are carried over from the last call.
NO_ACTIVATIONS = (-1, 0, 1.0)


@njit(cache=True)
def _rk4_dof(y0, z0, goal, cv, ca, f_start, f_mid, f_end, tau, alpha_z, beta_z, h):
    """One classical RK4 sub-step of one DOF, stage by stage; returns (y, z).

    The forcing term is given at the sub-step's start, midpoint and end phases.
    """
    half_h = 0.5 * h
    k1y = (z0 + cv) / tau
    k1z = (alpha_z * (beta_z * (goal - y0) - z0) + f_start + ca) / tau
    sy, sz = y0 + half_h * k1y, z0 + half_h * k1z
    k2y = (sz + cv) / tau
    k2z = (alpha_z * (beta_z * (goal - sy) - sz) + f_mid + ca) / tau
    sy, sz = y0 + half_h * k2y, z0 + half_h * k2z
    k3y = (sz + cv) / tau
    k3z = (alpha_z * (beta_z * (goal - sy) - sz) + f_mid + ca) / tau
    sy, sz = y0 + h * k3y, z0 + h * k3z
    k4y = (sz + cv) / tau
    k4z = (alpha_z * (beta_z * (goal - sy) - sz) + f_end + ca) / tau
    sixth_h = h / 6.0
    return (y0 + sixth_h * (k1y + 2.0 * k2y + 2.0 * k3y + k4y),
            z0 + sixth_h * (k1z + 2.0 * k2z + 2.0 * k3z + k4z))


@njit(cache=True)
def _weighted_sum_pairs(weights, n_weights, q_y, q_z, lo, hi, d, four):
    """``sum_i w_di q_y,i`` and ``sum_i w_di q_z,i`` over ``[lo, hi)`` for DOFs d..d+3 if
    ``four`` (eight independent sums), else for DOF d only (the other six are 0)."""
    a0 = a1 = a2 = a3 = b0 = b1 = b2 = b3 = 0.0
    s0 = d * n_weights
    if four:
        s1, s2, s3 = s0 + n_weights, s0 + 2 * n_weights, s0 + 3 * n_weights
        for i in range(lo, hi):
            qy, qz = q_y[i], q_z[i]
            w0, w1, w2, w3 = weights[s0 + i], weights[s1 + i], weights[s2 + i], weights[s3 + i]
            a0 += w0 * qy
            a1 += w1 * qy
            a2 += w2 * qy
            a3 += w3 * qy
            b0 += w0 * qz
            b1 += w1 * qz
            b2 += w2 * qz
            b3 += w3 * qz
    else:
        for i in range(lo, hi):
            w0 = weights[s0 + i]
            a0 += w0 * q_y[i]
            b0 += w0 * q_z[i]
    return a0, a1, a2, a3, b0, b1, b2, b3


@njit(cache=True)
def _rk4_update(y, z, goal, cv, ca, gains, f_y, f_z, d) -> None:
    r_yy, r_yz, r_yg, r_yc, r_ya, r_zy, r_zz, r_zg, r_zc, r_za = gains[:10]
    y0, z0, g, c, a = y[d], z[d], goal[d], cv[d], ca[d]
    y[d] = r_yy * y0 + r_yz * z0 + r_yg * g + r_yc * c + r_ya * a + f_y
    z[d] = r_zy * y0 + r_zz * z0 + r_zg * g + r_zc * c + r_za * a + f_z


@njit(cache=True)
def rk4_gains(buffer):
    """The gains of one RK4 sub-step of a phase DMP, from the stage formulas applied to unit
    inputs (:func:`_rk4_dof`): (R_yy, R_yz, R_yg, R_yC, R_yCa, R_zy, R_zz, R_zg, R_zC, R_zCa,
    G_y0, G_y1, G_y2, G_z0, G_z1, G_z2), see :func:`_rk4_integrate`. They depend on tau, the
    gains and the sub-step only."""
    tau, a_z, b_z = buffer[Param.TAU], buffer[Param.ALPHA_Z], buffer[Param.BETA_Z]
    h = buffer[Param.DT] / int(buffer[Param.N_SUB])
    r_yy, r_zy = _rk4_dof(1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, tau, a_z, b_z, h)
    r_yz, r_zz = _rk4_dof(0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, tau, a_z, b_z, h)
    r_yc, r_zc = _rk4_dof(0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, tau, a_z, b_z, h)
    g_y0, g_z0 = _rk4_dof(0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, tau, a_z, b_z, h)
    g_y1, g_z1 = _rk4_dof(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, tau, a_z, b_z, h)
    g_y2, g_z2 = _rk4_dof(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, tau, a_z, b_z, h)
    # C_a enters every stage as f does, and the goal as alpha_z beta_z C_a does
    r_ya, r_za = g_y0 + g_y1 + g_y2, g_z0 + g_z1 + g_z2
    return (r_yy, r_yz, a_z * b_z * r_ya, r_yc, r_ya, r_zy, r_zz, a_z * b_z * r_za, r_zc, r_za,
            g_y0, g_y1, g_y2, g_z0, g_z1, g_z2)


@njit(cache=True)
def step_gains(buffer):
    """:func:`rk4_gains` for an RK4 buffer, zeros (unused) for Euler."""
    if buffer[Param.METHOD] == Integrator.RK4.value:
        return rk4_gains(buffer)
    return (0.0,) * 16


@njit(cache=True)
def _rk4_integrate(buffer, n_dims, n_weights, cv, ca, start, gains):
    """The RK4 branch of :func:`_integrate`; returns the new phase and the activations' range
    and sum at it (``start`` likewise at the current phase, or ``lo = -1`` if not computed).

    The DMP is linear in (y, z, goal, C, C_a, f), so one RK4 sub-step is
    ``y' = R_yy y + R_yz z + R_yg g + R_yC C + R_yCa C_a + sum_k G_yk f(x_k)`` (and z alike)
    with the ``gains`` of :func:`rk4_gains` and the forcing term f at the start, midpoint and
    end phases x_k. The forcing gains fold into the activations, so each DOF costs one pass
    over its weights for y and z together instead of three forcing terms and four derivative
    evaluations; the result is classical RK4's to rounding. Afterwards activations row 0 holds
    those at the returned phase (the next sub-step's start).
    """
    n = n_dims
    state, weights, basis, centers, widths = _blocks(buffer, n_dims, n_weights)
    psi_0 = row(basis, BasisRow.ACTIVATIONS, n_weights)
    psi_1 = row(basis, BasisRow.ACTIVATIONS + 1, n_weights)
    psi_2 = row(basis, BasisRow.ACTIVATIONS + 2, n_weights)
    y, z, goal = row(state, StateRow.Y, n), row(state, StateRow.Z, n), row(state, StateRow.GOAL, n)
    tau = buffer[Param.TAU]
    n_sub = int(buffer[Param.N_SUB])
    h = buffer[Param.DT] / n_sub
    decay = math.exp(-buffer[Param.ALPHA_X] * h / tau)
    half_decay = math.exp(-buffer[Param.ALPHA_X] * 0.5 * h / tau)
    g_y0, g_y1, g_y2, g_z0, g_z1, g_z2 = gains[10:]
    x = buffer[Param.X]
    lo_0, hi_0, total_0 = start
    if lo_0 < 0:
        lo_0, hi_0, total_0 = _activations(x, centers, widths, psi_0)
    for _ in range(n_sub):
        x_mid, x_end = x * half_decay, x * decay
        lo_1, hi_1, total_1 = _activations(x_mid, centers, widths, psi_1)
        lo_2, hi_2, total_2 = _activations(x_end, centers, widths, psi_2)
        # f(x_k) = x_k sum_i w_i psi_k,i / total_k; outside its own range each row is 0.
        # Rows 1 and 0 take the activations folded with the forcing gains of y and of z.
        lo, hi = min(lo_0, lo_1, lo_2), max(hi_0, hi_1, hi_2)
        s_0, s_1, s_2 = x / total_0, x_mid / total_1, x_end / total_2
        for i in range(lo, hi):
            p_0, p_1, p_2 = s_0 * psi_0[i], s_1 * psi_1[i], s_2 * psi_2[i]
            psi_1[i] = g_y0 * p_0 + g_y1 * p_1 + g_y2 * p_2
            psi_0[i] = g_z0 * p_0 + g_z1 * p_1 + g_z2 * p_2
        blocked = n - n % 4
        for d in range(0, blocked, 4):
            a0, a1, a2, a3, b0, b1, b2, b3 = _weighted_sum_pairs(weights, n_weights, psi_1,
                                                                 psi_0, lo, hi, d, True)
            _rk4_update(y, z, goal, cv, ca, gains, a0, b0, d)
            _rk4_update(y, z, goal, cv, ca, gains, a1, b1, d + 1)
            _rk4_update(y, z, goal, cv, ca, gains, a2, b2, d + 2)
            _rk4_update(y, z, goal, cv, ca, gains, a3, b3, d + 3)
        for d in range(blocked, n):
            a0, _, _, _, b0, _, _, _ = _weighted_sum_pairs(weights, n_weights, psi_1, psi_0, lo,
                                                           hi, d, False)
            _rk4_update(y, z, goal, cv, ca, gains, a0, b0, d)
        psi_0[:] = psi_2
        lo_0, hi_0, total_0 = lo_2, hi_2, total_2
        x = x_end
    return x, lo_0, hi_0, total_0


@njit(cache=True)
def row(block: np.ndarray, index: int, n: int) -> np.ndarray:
    """Row ``index`` (``n`` long) of a flat row-major block."""
    return block[index * n:(index + 1) * n]


@njit(cache=True)
def state_block(buffer: np.ndarray, n_dims: int) -> np.ndarray:
    """The ``state`` block of a phase-DMP buffer (row r of n_dims starts at r * n_dims)."""
    start, stop, _, _ = packed_offsets(n_dims, 0)  # the state block does not depend on weights
    return buffer[start:stop]


@njit(cache=True)
def _blocks(buffer, n_dims, n_weights):
    """The state, weights and basis blocks of a phase-DMP buffer, and the basis' centres and
    widths rows."""
    s0, w0, b0, end = packed_offsets(n_dims, n_weights)
    basis = buffer[b0:end]
    return (buffer[s0:w0], buffer[w0:b0], basis, row(basis, BasisRow.CENTERS, n_weights),
            row(basis, BasisRow.WIDTHS, n_weights))


@njit(cache=True)
def _integrate(buffer, n_dims, n_weights, cv, ca, start, gains):
    """Advance (y, z, x, t) by one control period dt in ``n_sub`` sub-steps, in place.

    The phase is advanced exactly, x <- x exp(-alpha_x h / tau); (y, z) by semi-implicit Euler
    or classical RK4 with the coupling inputs held over the period. ``start`` and the result
    carry RK4's activations at the phase between calls (see :func:`_rk4_integrate`; pass
    ``NO_ACTIVATIONS`` when the buffer may have changed since the last call); ``gains`` are
    :func:`rk4_gains` of the buffer (:func:`step_gains`).
    """
    n = n_dims
    state, weights, basis, centers, widths = _blocks(buffer, n_dims, n_weights)
    psi = row(basis, BasisRow.ACTIVATIONS, n_weights)
    y, z, goal = row(state, StateRow.Y, n), row(state, StateRow.Z, n), row(state, StateRow.GOAL, n)
    tau = buffer[Param.TAU]
    alpha_z = buffer[Param.ALPHA_Z]
    beta_z = buffer[Param.BETA_Z]
    n_sub = int(buffer[Param.N_SUB])
    h = buffer[Param.DT] / n_sub
    decay = math.exp(-buffer[Param.ALPHA_X] * h / tau)
    forcing = row(state, StateRow.SCRATCH, n)
    x = buffer[Param.X]
    if buffer[Param.METHOD] == Integrator.EULER.value:
        for _ in range(n_sub):
            forcing_term(x, weights, centers, widths, psi, forcing)
            for d in range(n):
                spring = alpha_z * (beta_z * (goal[d] - y[d]) - z[d])
                z[d] += h * (spring + forcing[d] + ca[d]) / tau
                y[d] += h * (z[d] + cv[d]) / tau
            x *= decay
        start = NO_ACTIVATIONS
    else:
        x, lo, hi, total = _rk4_integrate(buffer, n_dims, n_weights, cv, ca, start, gains)
        start = (lo, hi, total)
    buffer[Param.X] = x
    buffer[Param.T] += buffer[Param.DT]
    return start


@njit(cache=True)
def _carried_rk4_step(buffer, n_dims, n_weights, cv, ca) -> None:
    """:func:`_rk4_integrate` from the activations the last step ended at when it ended at the
    current phase (the end phase of a step is the start of the next), keeping those at the new
    phase for the next step: one activation row fewer per step, the same numbers."""
    basis = buffer[packed_offsets(n_dims, n_weights)[2]:]
    psi = row(basis, BasisRow.ACTIVATIONS, n_weights)
    carried = row(basis, BasisRow.CARRIED, n_weights)
    lo, hi = int(buffer[Param.CARRIED_LO]), int(buffer[Param.CARRIED_HI])
    start = NO_ACTIVATIONS
    if hi > lo and buffer[Param.CARRIED_X] == buffer[Param.X]:
        psi[:] = carried  # the whole row: the RK4 pass reads it as 0 outside [lo, hi)
        start = (lo, hi, buffer[Param.CARRIED_TOTAL])
    x, lo, hi, total = _rk4_integrate(buffer, n_dims, n_weights, cv, ca, start,
                                      rk4_gains(buffer))
    carried[:] = psi
    buffer[Param.X] = x
    buffer[Param.T] += buffer[Param.DT]
    buffer[Param.CARRIED_X] = x
    buffer[Param.CARRIED_LO], buffer[Param.CARRIED_HI] = lo, hi
    buffer[Param.CARRIED_TOTAL] = total


@njit(cache=True)
def dmp_step(buffer, last_y, last_yd, coupling, n_dims, n_weights) -> int:
    """One control step from the measured (last_y, last_yd) with coupling (2, n_dims).

    ``coupling[0]`` is the velocity-level input C (tau dy/dt = z + C), ``coupling[1]`` the
    acceleration-level input (tau dz/dt = ... + C_a). ``z`` is re-derived from ``last_yd`` and the
    previous step's C, so passing back exactly what the last step returned changes nothing.
    """
    if not (all_finite(last_y) and all_finite(last_yd) and all_finite(coupling)):
        return Status.NON_FINITE_INPUT.value
    n = n_dims
    state = state_block(buffer, n)
    y, z = row(state, StateRow.Y, n), row(state, StateRow.Z, n)
    cv_prev, yd = row(state, StateRow.CV_PREV, n), row(state, StateRow.YD, n)
    cv = coupling[0]
    tau = buffer[Param.TAU]
    for d in range(n):
        y[d] = last_y[d]
        z[d] = tau * last_yd[d] - cv_prev[d]
    if buffer[Param.METHOD] == Integrator.RK4.value:
        _carried_rk4_step(buffer, n_dims, n_weights, cv, coupling[1])
    else:
        _integrate(buffer, n_dims, n_weights, cv, coupling[1], NO_ACTIVATIONS, (0.0,) * 16)
    for d in range(n):
        cv_prev[d] = cv[d]
        yd[d] = (z[d] + cv[d]) / tau
    if not (all_finite(y) and all_finite(yd)):
        return Status.STATE_DIVERGED.value
    return Status.OK.value


@njit(cache=True)
def dmp_rollout(buffer, n_dims, n_weights, n_steps, Y, YD) -> int:
    """Open-loop rollout without coupling: fills Y, YD (n_steps + 1, n_dims), row 0 the start.

    Returns ``Status.STATE_DIVERGED`` if any sample is not finite, else ``Status.OK``."""
    n = n_dims
    state = state_block(buffer, n)
    y, z, yd = row(state, StateRow.Y, n), row(state, StateRow.Z, n), row(state, StateRow.YD, n)
    zeros = np.zeros(n)
    tau = buffer[Param.TAU]
    for d in range(n):
        Y[0, d] = y[d]
        YD[0, d] = z[d] / tau
    start, gains = NO_ACTIVATIONS, step_gains(buffer)
    for k in range(n_steps):
        start = _integrate(buffer, n_dims, n_weights, zeros, zeros, start, gains)
        for d in range(n):
            Y[k + 1, d] = y[d]
            YD[k + 1, d] = z[d] / tau
            yd[d] = z[d] / tau
    if not (all_finite(Y) and all_finite(YD)):
        return Status.STATE_DIVERGED.value
    return Status.OK.value


# --- time-based DMP of Kulvicius et al. (K1) ---------------------------------------------
class TimeParam(IntEnum):
    """Scalars of the time-DMP ``params`` block."""

    T = 0  # time of the current state
    ALPHA = 1
    BETA = 2
    ALPHA_XI = 3
    ALPHA_W = 4
    EXECUTION_TIME = 5  # movement duration T
    DT = 6  # control period
    N_SUB = 7  # integration sub-steps per control period


N_TIME_PARAMS = len(TimeParam)


@njit(cache=True)
def sigmoid_phase(t: float, duration: float, alpha_xi: float) -> float:
    """Closed-form solution of the sigmoidal canonical system of K1 with xi(0) = 1."""
    offset = 1.0 - 1.0 / (1.0 + math.exp(-alpha_xi * duration))
    return 1.0 / (1.0 + math.exp(-alpha_xi * (duration - t))) + offset


@njit(cache=True)
def _time_forcing(t, params, weights, centers, sigmas, out) -> None:
    n_dims, n_weights = weights.shape
    s = t / params[TimeParam.EXECUTION_TIME]
    xi = sigmoid_phase(t, params[TimeParam.EXECUTION_TIME], params[TimeParam.ALPHA_XI])
    total = 0.0
    for d in range(n_dims):
        out[d] = 0.0
    for i in range(n_weights):
        diff = s - centers[i]
        psi = math.exp(-diff * diff / (2.0 * sigmas[i] * sigmas[i]))
        total += psi
        for d in range(n_dims):
            out[d] += weights[d, i] * psi
    scale = params[TimeParam.ALPHA_W] * xi / total if total > 1e-300 else 0.0
    for d in range(n_dims):
        out[d] *= scale


class TimeStateRow(IntEnum):
    """Rows (each n_dims long) of the time-DMP ``state`` block."""

    Y = 0
    Z = 1  # dy/dt
    GOAL_PATH = 2  # the moving goal r
    START = 3
    GOAL = 4
    FORCING = 5  # scratch


N_TIME_STATE_ROWS = len(TimeStateRow)


@njit(cache=True)
def time_dmp_integrate(params, state, weights, basis, ca) -> None:
    """Advance the time-based DMP by one period dt (semi-implicit Euler, n_sub sub-steps).

    dz/dt = alpha (beta (r - y) - z) + f + ca;  dy/dt = z;  dr/dt = (g - s) / T for t <= T.
    """
    y = state[TimeStateRow.Y]
    z = state[TimeStateRow.Z]
    r = state[TimeStateRow.GOAL_PATH]
    start = state[TimeStateRow.START]
    goal = state[TimeStateRow.GOAL]
    forcing = state[TimeStateRow.FORCING]
    n_sub = int(params[TimeParam.N_SUB])
    h = params[TimeParam.DT] / n_sub
    alpha = params[TimeParam.ALPHA]
    beta = params[TimeParam.BETA]
    duration = params[TimeParam.EXECUTION_TIME]
    t = params[TimeParam.T]
    for _ in range(n_sub):
        _time_forcing(t, params, weights, basis[0], basis[1], forcing)
        ramp = min(h, max(0.0, duration - t)) / duration
        for d in range(y.shape[0]):
            z[d] += h * (alpha * (beta * (r[d] - y[d]) - z[d]) + forcing[d] + ca[d])
            y[d] += h * z[d]
            r[d] += ramp * (goal[d] - start[d])
        t += h
    params[TimeParam.T] = t


@njit(cache=True)
def time_dmp_step(params, state, weights, basis, last_y, last_yd, ca) -> int:
    """One control step from (last_y, last_yd) with acceleration-level input ``ca``."""
    if not (all_finite(last_y) and all_finite(last_yd) and all_finite(ca)):
        return Status.NON_FINITE_INPUT.value
    for d in range(last_y.shape[0]):
        state[TimeStateRow.Y, d] = last_y[d]
        state[TimeStateRow.Z, d] = last_yd[d]
    time_dmp_integrate(params, state, weights, basis, ca)
    if not (all_finite(state[TimeStateRow.Y]) and all_finite(state[TimeStateRow.Z])):
        return Status.STATE_DIVERGED.value
    return Status.OK.value


@njit(cache=True)
def time_dmp_rollout(params, state, weights, basis, n_steps, Y, YD, R) -> int:
    """Open-loop rollout: fills Y, YD, R (n_steps + 1, n_dims), row 0 the start; returns
    ``Status.STATE_DIVERGED`` if any sample is not finite, else ``Status.OK``."""
    n = state.shape[1]
    zeros = np.zeros(n)
    for d in range(n):
        Y[0, d] = state[TimeStateRow.Y, d]
        YD[0, d] = state[TimeStateRow.Z, d]
        R[0, d] = state[TimeStateRow.GOAL_PATH, d]
    for k in range(n_steps):
        time_dmp_integrate(params, state, weights, basis, zeros)
        for d in range(n):
            Y[k + 1, d] = state[TimeStateRow.Y, d]
            YD[k + 1, d] = state[TimeStateRow.Z, d]
            R[k + 1, d] = state[TimeStateRow.GOAL_PATH, d]
    if not (all_finite(Y) and all_finite(YD)):
        return Status.STATE_DIVERGED.value
    return Status.OK.value


# --- Cartesian (full-pose) DMP of Ude et al. (2014) ----------------------------------------
class CartesianSlot(IntEnum):
    """Start offsets of the named vectors in the Cartesian-DMP ``state`` block."""

    POSE = 0  # 7: x, y, z (m), qw, qx, qy, qz
    Z = 7  # 6: tau * linear velocity (m), then eta = tau * angular velocity (rad)
    GOAL = 13  # 7: goal pose
    CV_PREV = 20  # 6: the velocity-level input of the last step
    TWIST = 26  # 6: linear (m/s) and angular (rad/s) velocity, world frame
    FORCING = 32  # 6: forcing term scratch
    SCRATCH = 38  # first of N_CARTESIAN_SCRATCH scratch entries


N_CARTESIAN_SCRATCH = 96
N_CARTESIAN_STATE = CartesianSlot.SCRATCH + N_CARTESIAN_SCRATCH
# Largest deviation of a quaternion's norm from 1 accepted as input; inputs within it are
# normalised once at the boundary, so the integration itself never renormalises.
QUATERNION_TOLERANCE = 1e-6


@njit(cache=True)
def cartesian_offsets(n_weights: int) -> tuple[int, int, int, int]:
    """Start offsets of the state, weights and basis blocks of a Cartesian-DMP buffer, and
    its length (the params block starts at 0)."""
    state = N_PARAMS
    weights = state + N_CARTESIAN_STATE
    basis = weights + 6 * n_weights
    return state, weights, basis, basis + N_BASIS_ROWS * n_weights


def cartesian_layout(n_weights: int) -> PackedLayout:
    """The blocks of a Cartesian-DMP buffer (see the module docstring)."""
    state, weights, basis, size = cartesian_offsets(n_weights)
    return PackedLayout(slice(0, state), slice(state, weights), slice(weights, basis),
                        slice(basis, size), size)


@njit(cache=True)
def quaternion_multiply(a: np.ndarray, b: np.ndarray, out: np.ndarray) -> None:
    """Hamilton product ``a * b`` of (w, x, y, z) quaternions into ``out`` (may alias neither)."""
    out[0] = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3]
    out[1] = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2]
    out[2] = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1]
    out[3] = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]


@njit(cache=True)
def rotation_error(goal: np.ndarray, q: np.ndarray, out: np.ndarray) -> None:
    """``2 log(goal * q^-1)`` as a rotation vector (rad) into ``out`` (3,), the short way.

    ``goal * conj(q)`` is taken on the hemisphere w >= 0, so the angle is at most pi and the
    result does not depend on the sign of either quaternion.
    """
    w = goal[0] * q[0] + goal[1] * q[1] + goal[2] * q[2] + goal[3] * q[3]
    x = -goal[0] * q[1] + goal[1] * q[0] - goal[2] * q[3] + goal[3] * q[2]
    y = -goal[0] * q[2] + goal[1] * q[3] + goal[2] * q[0] - goal[3] * q[1]
    z = -goal[0] * q[3] - goal[1] * q[2] + goal[2] * q[1] + goal[3] * q[0]
    if w < 0.0:
        w, x, y, z = -w, -x, -y, -z
    s = math.sqrt(x * x + y * y + z * z)
    # atan2(s, w) / s -> 1 / w as s -> 0; below 1e-8 the series error is under 1e-16
    scale = 2.0 * math.atan2(s, w) / s if s > 1e-8 else 2.0 / w
    out[0] = scale * x
    out[1] = scale * y
    out[2] = scale * z


@njit(cache=True)
def rotate_by_vector(r0: float, r1: float, r2: float, q: np.ndarray, out: np.ndarray) -> None:
    """``exp(r / 2) * q`` into ``out``: ``q`` rotated by the rotation vector r (rad, world
    frame), the exponential map; a unit ``q`` stays unit to rounding."""
    angle = math.sqrt(r0 * r0 + r1 * r1 + r2 * r2)
    half = 0.5 * angle
    # sin(a/2)/a by its Taylor series below 1e-4 rad (error < 1e-18)
    k = math.sin(half) / angle if angle > 1e-4 else 0.5 - angle * angle / 48.0
    c = math.cos(half)
    a1, a2, a3 = k * r0, k * r1, k * r2
    out[0] = c * q[0] - a1 * q[1] - a2 * q[2] - a3 * q[3]
    out[1] = c * q[1] + a1 * q[0] + a2 * q[3] - a3 * q[2]
    out[2] = c * q[2] - a1 * q[3] + a2 * q[0] + a3 * q[1]
    out[3] = c * q[3] + a1 * q[2] - a2 * q[1] + a3 * q[0]


@njit(cache=True)
def _cartesian_derivatives(pose, zv, goal, forcing, cv, ca, tau, alpha_z, beta_z, out) -> None:
    """out[0:6] = d(position, orientation)/dt as (linear, angular) velocity, out[6:12] = dz/dt."""
    for d in range(3):
        out[d] = (zv[d] + cv[d]) / tau
        out[6 + d] = (alpha_z * (beta_z * (goal[d] - pose[d]) - zv[d]) + forcing[d] + ca[d]) / tau
    rotation_error(goal[3:7], pose[3:7], out[9:12])
    for d in range(3, 6):
        out[d] = (zv[d] + cv[d]) / tau
        out[6 + d] = (alpha_z * (beta_z * out[6 + d] - zv[d]) + forcing[d] + ca[d]) / tau


@njit(cache=True)
def _dexp_inverse(theta, omega, out) -> None:
    """d(theta)/dt for q = exp(theta / 2) q0 turning at omega: omega - theta x omega / 2 +
    theta x (theta x omega) / 12, exact to the order RK4 needs (Munthe-Kaas)."""
    c0 = theta[1] * omega[2] - theta[2] * omega[1]
    c1 = theta[2] * omega[0] - theta[0] * omega[2]
    c2 = theta[0] * omega[1] - theta[1] * omega[0]
    cc0 = theta[1] * c2 - theta[2] * c1
    cc1 = theta[2] * c0 - theta[0] * c2
    cc2 = theta[0] * c1 - theta[1] * c0
    out[0] = omega[0] - 0.5 * c0 + cc0 / 12.0
    out[1] = omega[1] - 0.5 * c1 + cc1 / 12.0
    out[2] = omega[2] - 0.5 * c2 + cc2 / 12.0


@njit(cache=True)
def _cartesian_stage(pose, zv, theta0, k, a, h, q0, stage_pose, stage_zv, stage_theta) -> None:
    """Stage state ``u + a h k`` of the Munthe-Kaas RK4 (orientation as exp(theta/2) q0)."""
    for d in range(3):
        stage_pose[d] = pose[d] + a * h * k[d]
        stage_theta[d] = theta0[d] + a * h * k[3 + d]
    for d in range(6):
        stage_zv[d] = zv[d] + a * h * k[6 + d]
    rotate_by_vector(stage_theta[0], stage_theta[1], stage_theta[2], q0, stage_pose[3:7])


@njit(cache=True)
def _cartesian_integrate(buffer, n_weights, cv, ca) -> None:
    """Advance (pose, z, eta, x, t) by one control period in ``n_sub`` sub-steps, in place.

    Semi-implicit Euler: z and eta first, then the position and, by the exponential map, the
    orientation with the new velocities. RK4: Munthe-Kaas RK4 in the rotation vector theta of
    q = exp(theta / 2) q0 over each sub-step, so quaternions are only ever rotated, never
    added, and stay unit.
    """
    s0, w0, b0, end = cartesian_offsets(n_weights)
    state = buffer[s0:w0]
    weights = buffer[w0:b0]
    basis = buffer[b0:end]
    centers = row(basis, BasisRow.CENTERS, n_weights)
    widths = row(basis, BasisRow.WIDTHS, n_weights)
    psi = row(basis, BasisRow.ACTIVATIONS, n_weights)
    pose = state[CartesianSlot.POSE:CartesianSlot.POSE + 7]
    zv = state[CartesianSlot.Z:CartesianSlot.Z + 6]
    goal = state[CartesianSlot.GOAL:CartesianSlot.GOAL + 7]
    forcing = state[CartesianSlot.FORCING:CartesianSlot.FORCING + 6]
    sc = CartesianSlot.SCRATCH
    tau = buffer[Param.TAU]
    alpha_z = buffer[Param.ALPHA_Z]
    beta_z = buffer[Param.BETA_Z]
    n_sub = int(buffer[Param.N_SUB])
    h = buffer[Param.DT] / n_sub
    decay = math.exp(-buffer[Param.ALPHA_X] * h / tau)
    x = buffer[Param.X]
    if buffer[Param.METHOD] == Integrator.EULER.value:
        error = state[sc:sc + 3]
        q_new = state[sc + 3:sc + 7]
        for _ in range(n_sub):
            forcing_term(x, weights, centers, widths, psi, forcing)
            rotation_error(goal[3:7], pose[3:7], error)
            for d in range(3):
                spring = alpha_z * (beta_z * (goal[d] - pose[d]) - zv[d])
                zv[d] += h * (spring + forcing[d] + ca[d]) / tau
                pose[d] += h * (zv[d] + cv[d]) / tau
            for d in range(3):
                spring = alpha_z * (beta_z * error[d] - zv[3 + d])
                zv[3 + d] += h * (spring + forcing[3 + d] + ca[3 + d]) / tau
            s = h / tau
            rotate_by_vector(s * (zv[3] + cv[3]), s * (zv[4] + cv[4]), s * (zv[5] + cv[5]),
                             pose[3:7], q_new)
            pose[3:7] = q_new
            x *= decay
    else:
        half_decay = math.exp(-buffer[Param.ALPHA_X] * 0.5 * h / tau)
        f_mid = state[sc:sc + 6]
        k1, k2 = state[sc + 6:sc + 18], state[sc + 18:sc + 30]
        k3, k4 = state[sc + 30:sc + 42], state[sc + 42:sc + 54]
        stage_pose, stage_zv = state[sc + 54:sc + 61], state[sc + 61:sc + 67]
        stage_theta, theta0 = state[sc + 67:sc + 70], state[sc + 70:sc + 73]
        q0, omega = state[sc + 73:sc + 77], state[sc + 77:sc + 80]
        theta0[:] = 0.0
        forcing_term(x, weights, centers, widths, psi, forcing)
        for _ in range(n_sub):
            q0[:] = pose[3:7]
            forcing_term(x * half_decay, weights, centers, widths, psi, f_mid)
            # stage 1 at theta = 0: dexp^-1 is the identity
            _cartesian_derivatives(pose, zv, goal, forcing, cv, ca, tau, alpha_z, beta_z, k1)
            _cartesian_stage(pose, zv, theta0, k1, 0.5, h, q0, stage_pose, stage_zv,
                             stage_theta)
            _cartesian_derivatives(stage_pose, stage_zv, goal, f_mid, cv, ca, tau, alpha_z,
                                   beta_z, k2)
            omega[:] = k2[3:6]
            _dexp_inverse(stage_theta, omega, k2[3:6])
            _cartesian_stage(pose, zv, theta0, k2, 0.5, h, q0, stage_pose, stage_zv,
                             stage_theta)
            _cartesian_derivatives(stage_pose, stage_zv, goal, f_mid, cv, ca, tau, alpha_z,
                                   beta_z, k3)
            omega[:] = k3[3:6]
            _dexp_inverse(stage_theta, omega, k3[3:6])
            _cartesian_stage(pose, zv, theta0, k3, 1.0, h, q0, stage_pose, stage_zv,
                             stage_theta)
            x *= decay
            forcing_term(x, weights, centers, widths, psi, forcing)
            _cartesian_derivatives(stage_pose, stage_zv, goal, forcing, cv, ca, tau, alpha_z,
                                   beta_z, k4)
            omega[:] = k4[3:6]
            _dexp_inverse(stage_theta, omega, k4[3:6])
            for d in range(12):
                k1[d] = (k1[d] + 2.0 * k2[d] + 2.0 * k3[d] + k4[d]) / 6.0
            _cartesian_stage(pose, zv, theta0, k1, 1.0, h, q0, stage_pose, stage_zv,
                             stage_theta)
            pose[:] = stage_pose
            zv[:] = stage_zv
    buffer[Param.X] = x
    buffer[Param.T] += buffer[Param.DT]


@njit(cache=True)
def _unit_within_tolerance(q: np.ndarray) -> bool:
    norm = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    return abs(norm - 1.0) <= QUATERNION_TOLERANCE


@njit(cache=True)
def cartesian_step(buffer, last_pose, last_twist, coupling, n_weights) -> int:
    """One control step of the Cartesian DMP from the measured pose (7,) and twist (6,).

    ``coupling`` (2, 6) holds the velocity-level and acceleration-level inputs (linear, then
    angular). The measured quaternion must be unit within ``QUATERNION_TOLERANCE`` and is
    normalised; z and eta are re-derived from ``last_twist`` and the previous step's input, so
    passing back what the last step returned changes nothing. Returns a :class:`Status`:
    ``STATE_DIVERGED`` when the new pose or twist is not finite.
    """
    if not (all_finite(last_pose) and all_finite(last_twist) and all_finite(coupling)):
        return Status.NON_FINITE_INPUT.value
    if not _unit_within_tolerance(last_pose[3:7]):
        return Status.NON_UNIT_QUATERNION.value
    s0, w0, _, _ = cartesian_offsets(n_weights)
    state = buffer[s0:w0]
    pose = state[CartesianSlot.POSE:CartesianSlot.POSE + 7]
    zv = state[CartesianSlot.Z:CartesianSlot.Z + 6]
    cv_prev = state[CartesianSlot.CV_PREV:CartesianSlot.CV_PREV + 6]
    twist = state[CartesianSlot.TWIST:CartesianSlot.TWIST + 6]
    tau = buffer[Param.TAU]
    q = last_pose[3:7]
    norm = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    for d in range(3):
        pose[d] = last_pose[d]
    for d in range(4):
        pose[3 + d] = q[d] / norm
    for d in range(6):
        zv[d] = tau * last_twist[d] - cv_prev[d]
    cv = coupling[0]
    _cartesian_integrate(buffer, n_weights, cv, coupling[1])
    for d in range(6):
        cv_prev[d] = cv[d]
        twist[d] = (zv[d] + cv[d]) / tau
    if not (all_finite(pose) and all_finite(twist)):
        return Status.STATE_DIVERGED.value
    return Status.OK.value


@njit(cache=True)
def cartesian_rollout(buffer, n_weights, n_steps, Y, YD) -> int:
    """Open-loop rollout without coupling: fills poses Y (n_steps + 1, 7) and twists YD
    (n_steps + 1, 6), row 0 the start.

    Returns ``Status.STATE_DIVERGED`` if any sample is not finite, else ``Status.OK``."""
    s0, w0, _, _ = cartesian_offsets(n_weights)
    state = buffer[s0:w0]
    pose = state[CartesianSlot.POSE:CartesianSlot.POSE + 7]
    zv = state[CartesianSlot.Z:CartesianSlot.Z + 6]
    twist = state[CartesianSlot.TWIST:CartesianSlot.TWIST + 6]
    zeros = np.zeros(6)
    tau = buffer[Param.TAU]
    Y[0] = pose
    for d in range(6):
        YD[0, d] = zv[d] / tau
    for k in range(n_steps):
        _cartesian_integrate(buffer, n_weights, zeros, zeros)
        Y[k + 1] = pose
        for d in range(6):
            YD[k + 1, d] = zv[d] / tau
            twist[d] = zv[d] / tau
    if not (all_finite(Y) and all_finite(YD)):
        return Status.STATE_DIVERGED.value
    return Status.OK.value


@njit(cache=True)
def angular_velocities(T: np.ndarray, Q: np.ndarray, out: np.ndarray) -> None:
    """Angular velocities (rad/s, world frame) of a sampled orientation path Q (n, 4) at
    times T (n,): 2 log(q_{i+1} q_{i-1}^-1) / (t_{i+1} - t_{i-1}) inside, one-sided at the
    ends, into ``out`` (n, 3)."""
    n = T.shape[0]
    for i in range(n):
        lo, hi = max(i - 1, 0), min(i + 1, n - 1)
        rotation_error(Q[hi], Q[lo], out[i])
        for d in range(3):
            out[i, d] /= T[hi] - T[lo]


@njit(cache=True)
def rotation_errors(goal: np.ndarray, Q: np.ndarray, out: np.ndarray) -> None:
    """:func:`rotation_error` of ``goal`` (4,) against every row of Q (n, 4), into out (n, 3)."""
    for i in range(Q.shape[0]):
        rotation_error(goal, Q[i], out[i])


__all__ += [  # the Cartesian section's names, kept beside their code
    "N_CARTESIAN_SCRATCH",
    "N_CARTESIAN_STATE",
    "QUATERNION_TOLERANCE",
    "CartesianSlot",
    "angular_velocities",
    "cartesian_layout",
    "cartesian_offsets",
    "cartesian_rollout",
    "cartesian_step",
    "quaternion_multiply",
    "rotate_by_vector",
    "rotation_error",
    "rotation_errors",
]

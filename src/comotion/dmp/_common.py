"""Validation shared by the DMP classes."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._errors import ConvergenceError, InvalidInputError
from ..validation import check_number
from . import kernels as K

__all__ = [
    "MAX_INTEGRATION_STEPS",
    "MAX_STEPS",
    "OK",
    "check_run_steps",
    "check_state_vectors",
    "check_step_count",
    "check_step_status",
]

# Status.OK as a plain int: comparing with an enum member costs ~0.5 us per step in Python.
OK = K.Status.OK.value
DIVERGED = K.Status.STATE_DIVERGED.value


MAX_STEPS = 1_000_000
"""Most control periods of one rollout (``execution_time / dt``, or ``run_t / dt``): 83 min at
200 Hz, whose positions and velocities take 112 MB for 7 DOFs."""
MAX_INTEGRATION_STEPS = 100_000_000
"""Most integration sub-steps of one rollout (periods times sub-steps per period)."""


def check_step_count(what: str, duration: float, dt: float, n_sub: int) -> int:
    """The control periods of ``duration`` s at ``dt`` s, refused beyond :data:`MAX_STEPS` (or
    :data:`MAX_INTEGRATION_STEPS` with ``n_sub`` sub-steps each) before anything is
    allocated; ``what`` names the duration in the error."""
    n_steps = round(duration / dt)
    if n_steps > MAX_STEPS:
        raise InvalidInputError(
            f"{what} / dt must be at most {MAX_STEPS} control periods, got {what}="
            f"{duration:g} s at dt={dt:g} s ({n_steps:.3g} periods)")
    if n_steps * n_sub > MAX_INTEGRATION_STEPS:
        raise InvalidInputError(
            f"{what} / dt times the sub-steps per period must be at most "
            f"{MAX_INTEGRATION_STEPS} integration steps, got {n_steps} periods of {n_sub} "
            f"sub-steps ({what}={duration:g} s, dt={dt:g} s)")
    return int(n_steps)


def check_run_steps(run_t: Any, execution_time: float, dt: float, n_sub: int) -> int:
    """Control periods of an open-loop rollout of ``run_t`` s (default ``execution_time``)."""
    run_t = execution_time if run_t is None else check_number(
        "run_t", run_t, minimum=0.0, exclusive_minimum=True
    )
    n_steps = check_step_count("run_t", run_t, dt, n_sub)
    if n_steps < 1:
        raise InvalidInputError(
            f"run_t must be at least half the control period dt_={dt:g} s, got {run_t:g} s"
        )
    return n_steps


_FLOAT64 = np.dtype(np.float64)  # the dtype object of native float64 arrays (an identity test)


def check_state_vectors(
    last_y: Any, last_yd: Any, shape: tuple[int]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Float64 arrays of ``shape`` for a step's measured position and velocity.

    The fast path (already float64 arrays of the right shape) costs two type checks: it runs
    once per control period. Finiteness is checked inside the compiled kernels.
    """
    if (type(last_y) is np.ndarray and type(last_yd) is np.ndarray and last_y.dtype is _FLOAT64
            and last_yd.dtype is _FLOAT64 and last_y.shape == shape and last_yd.shape == shape):
        return last_y, last_yd
    y = last_y if type(last_y) is np.ndarray else np.asarray(last_y, dtype=np.float64)
    yd = last_yd if type(last_yd) is np.ndarray else np.asarray(last_yd, dtype=np.float64)
    if y.dtype != np.float64 or yd.dtype != np.float64:
        y, yd = y.astype(np.float64), yd.astype(np.float64)
    if y.shape != shape or yd.shape != shape:
        raise InvalidInputError(
            f"last_y and last_yd must have shape ({shape[0]},), got {y.shape} and {yd.shape}"
        )
    return y, yd


def check_step_status(status: int) -> None:
    """Turn a compiled step's or rollout's status code into the error the caller should see."""
    if status == OK:
        return
    if status == DIVERGED:
        raise ConvergenceError(
            "the DMP state diverged to NaN or inf from finite inputs; lower dt_, int_dt or the"
            " coupling gains"
        )
    raise InvalidInputError(
        "last_y, last_yd and the coupling inputs must be finite, got NaN or inf"
    )


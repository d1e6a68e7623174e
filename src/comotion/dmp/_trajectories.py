"""Demonstrated trajectories written down as functions of time: sample times, minimum jerk."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..validation import check_number

__all__ = ["minimum_jerk", "sample_times"]


def sample_times(duration: float, dt: float) -> NDArray[np.float64]:
    """0, dt, ..., duration (s), shape (round(duration / dt) + 1,)."""
    check_number("duration", duration, minimum=0.0)
    check_number("dt", dt, minimum=0.0, exclusive_minimum=True)
    return np.arange(int(round(duration / dt)) + 1) * dt


def minimum_jerk(T: NDArray[np.float64], start: float, goal: float,
                 duration: float | None = None) -> NDArray[np.float64]:
    """Minimum-jerk path from ``start`` to ``goal`` (m), shape (n,), starting at ``T[0]``.

    It takes ``duration`` s (default ``T[-1] - T[0]``) and holds ``goal`` after that.
    """
    span = float(T[-1] - T[0]) if duration is None else float(duration)
    s = np.clip((T - T[0]) / span, 0.0, 1.0)
    return start + (goal - start) * (10 * s**3 - 15 * s**4 + 6 * s**5)

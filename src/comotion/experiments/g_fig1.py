"""G-fig1: a DMP with a repulsive external limit at the velocity level, eqs (7)-(8) (G2).

A DMP encoding a straight (minimum-jerk) motion from 1.3 m to 0.9 m in 5 s runs with
h(y) = -1 / (gamma (y_L - y)^3), gamma = 1e5, y_L = 0.9 m: the paper's trajectory stops before
the limit. The minimum-jerk profile and the 1.5 tau run time are chosen.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..coupling import RepulsiveLimit
from ..dmp import DMP
from . import Check, ExperimentResult, RunContext, register
from ._g_common import minimum_jerk, sample_times
from ._params import param
from ._plotting import new_figure


@dataclass(frozen=True)
class GFig1Params:
    """Parameters of G-fig1; their meaning and source are in the module docstring."""

    start: float = param(1.3, ge=-10.0, le=10.0, unit="m")
    goal: float = param(0.9, ge=-10.0, le=10.0, unit="m")
    duration: float = param(5.0, gt=0.0, le=600.0, unit="s")
    limit: float = param(0.9, ge=-10.0, le=10.0, unit="m")
    gamma: float = param(1e5, gt=0.0, le=1000000000.0, unit="1/m^3")
    dt: float = param(0.005, gt=0.0, le=0.1, unit="s")
    run_factor: float = param(1.5, ge=1.0, le=10.0, unit="1")
    n_weights: int = param(30, ge=1, le=1000, unit="basis functions")


def rollout(dmp: DMP, term: Any, run_time: float) -> tuple[np.ndarray, np.ndarray]:
    """Step ``dmp`` with ``term`` (or None) for ``run_time`` s; times and positions (n, n_dims)."""
    n = int(round(run_time / dmp.dt_))
    dmp.reset()
    y, yd = dmp.start_y.copy(), dmp.start_yd.copy()
    Y = np.empty((n + 1, dmp.n_dims))
    Y[0] = y
    for j in range(n):
        y, yd = dmp.step(y, yd, term)
        Y[j + 1] = y
    return np.arange(n + 1) * dmp.dt_, Y


@register(
    "G-fig1",
    title="Repulsive external limit at the velocity level",
    source="G2, Fig. 1 (eqs 7-8)",
    params=GFig1Params(),
    reported={"limited_trajectory": "stops before y_L = 0.9 m"},
)
def run(params: GFig1Params, ctx: RunContext) -> ExperimentResult:
    T = sample_times(params.duration, params.dt)
    demo = minimum_jerk(T, params.start, params.goal, params.duration)
    dmp = DMP(1, params.duration, params.dt, params.n_weights).imitate(T, demo)
    run_time = params.run_factor * params.duration
    _, original = rollout(dmp, None, run_time)
    t, limited = rollout(dmp, RepulsiveLimit([params.limit], params.gamma), run_time)
    side = np.sign(params.start - params.limit)
    gap = side * (limited[:, 0] - params.limit)
    final_speed = abs(limited[-1, 0] - limited[-2, 0]) / params.dt
    measured = {
        "min_gap_to_limit_m": float(gap.min()),
        "final_gap_to_limit_m": float(gap[-1]),
        "final_speed_m_s": final_speed,
        "original_crosses_or_reaches_limit": bool(
            (side * (original[:, 0] - params.limit)).min() <= 1e-3),
    }
    checks = [
        Check.true("limited trajectory never reaches the limit", gap.min() > 0.0,
                   reported="stops before y_L"),
        Check.at_most("limited trajectory has stopped at the end, m/s", final_speed, 1e-3,
                      reported="stops"),
    ]
    fig, axes = new_figure(1, 1, height_per_row=3.0)
    ax = axes[0, 0]
    ax.plot(t, original[:, 0], "b-", label="original DMP")
    ax.plot(t, limited[:, 0], "r--", label="with external limit")
    ax.axhline(params.limit, color="k", ls="-.", label="limit y_L")
    ax.set(xlabel="t [s]", ylabel="y [m]")
    ax.legend(fontsize=7)
    return ExperimentResult(measured, checks, {"limit": fig}, notes=(
        "Minimum-jerk demonstration and run time chosen; start, goal, duration, gamma and y_L"
        " are the paper's."))

"""G-fig2: force feedback at the velocity, acceleration, or both levels (G2, eqs 6, 9-13).

A DMP encoding a minimum-jerk motion from 1.4 m to 0.7 m in 5 s meets a virtual object (a
spring, eq 10) at 1.0 m. Velocity-level (9): ``tau dy/dt = z + c F``; both levels (11-13) add
``c2 dC/dt`` (true derivative, c2 = 30 s) at the acceleration level; acceleration only (6):
``tau dz/dt = ... + c_a F``. The gain c_a giving the same steady-state force as the velocity
level is found by bisection; by the steady-state equations it is alpha_z c, so the paper's
"36 times" fixes alpha_z = 36 (beta_z = 9), which is therefore chosen here. Chosen too (not
given): object stiffness 500 N/m, c = 0.1 m/N, 12 s of simulation.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..coupling import ForceCoupling, VirtualWall
from ..dmp import DMP
from . import Check, ExperimentResult, RunContext, register
from ._g_common import sample_times
from ._params import param
from ._plotting import new_figure
from .g_fig1 import minimum_jerk, rollout


@dataclass(frozen=True)
class GFig2Params:
    """Parameters of G-fig2; their meaning and source are in the module docstring."""

    start: float = param(1.4, ge=-10.0, le=10.0, unit="m")
    goal: float = param(0.7, ge=-10.0, le=10.0, unit="m")
    duration: float = param(5.0, gt=0.0, le=600.0, unit="s")
    object: float = param(1.0, ge=-10.0, le=10.0, unit="m")
    stiffness: float = param(500.0, gt=0.0, le=100000.0, unit="N/m")
    c: float = param(0.1, ge=0.0, le=10.0, unit="m/N")
    c2: float = param(30.0, ge=0.0, le=1000.0, unit="s")
    alpha_z: float = param(36.0, gt=0.0, le=1000.0, unit="1/s")
    dt: float = param(0.005, gt=0.0, le=0.1, unit="s")
    run_time: float = param(12.0, gt=0.0, le=600.0, unit="s")
    n_weights: int = param(30, ge=1, le=1000, unit="basis functions")

OVERSHOOT_TOLERANCE = 0.005  # 0.5 % of the steady-state force


def _forces(dmp: DMP, wall: VirtualWall, term: ForceCoupling, run_time: float
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    t, Y = rollout(dmp, term, run_time)
    return t, Y[:, 0], np.array([wall.force(y)[0] for y in Y])


def overshoot(force: np.ndarray) -> float:
    """(peak - final) / final of a force response."""
    return float((force.max() - force[-1]) / abs(force[-1]))


def oscillation(force: np.ndarray) -> float:
    """Total variation beyond the net change, relative to the final force (0 if monotonic)."""
    variation = np.abs(np.diff(force)).sum()
    return float((variation - abs(force[-1] - force[0])) / abs(force[-1]))


def _equal_steady_gain(dmp: DMP, wall: VirtualWall, target: float, c: float,
                       run_time: float) -> float:
    """Acceleration gain whose steady-state force equals ``target`` (a stronger gain stops the
    motion earlier, so the steady force falls with the gain): bisection in log scale."""
    low, high = c, 400.0 * c
    for _ in range(12):
        middle = float(np.sqrt(low * high))
        term = ForceCoupling(middle, level="acceleration", field=wall)
        final = _forces(dmp, wall, term, run_time)[2][-1]
        low, high = (low, middle) if final < target else (middle, high)
    return float(np.sqrt(low * high))


GAIN_RATIO = 36.0  # the paper's acceleration-level gain factor for the same steady state


@register(
    "G-fig2",
    title="Force coupling at the velocity, acceleration and both levels",
    source="G2, Fig. 2 (eqs 6, 9-13)",
    params=GFig2Params(),
    quick=replace(GFig2Params(), dt=0.01, run_time=10.0),
    reported={"both_levels": "no force overshoot", "velocity_only": "overshoots",
              "acceleration_only": f"overshoots, more oscillatory, needs {GAIN_RATIO:g}x the gain"},
)
def run(params: GFig2Params, ctx: RunContext) -> ExperimentResult:
    T = sample_times(params.duration, params.dt)
    demo = minimum_jerk(T, params.start, params.goal, params.duration)
    dmp = DMP(1, params.duration, params.dt, params.n_weights,
              alpha_z=params.alpha_z).imitate(T, demo)
    wall = VirtualWall([params.object], [np.sign(params.start - params.object)],
                       params.stiffness)
    c, run_time = params.c, params.run_time
    gain_ratio = params.alpha_z
    variants = {
        "velocity": ForceCoupling(c, level="velocity", field=wall),
        "both": ForceCoupling(c, c2=params.c2, level="both", field=wall),
        "acceleration": ForceCoupling(gain_ratio * c, level="acceleration", field=wall),
    }
    runs = {name: _forces(dmp, wall, term, run_time) for name, term in variants.items()}
    shoot = {name: overshoot(r[2]) for name, r in runs.items()}
    wiggle = {name: oscillation(r[2]) for name, r in runs.items()}
    equal_gain = _equal_steady_gain(dmp, wall, runs["velocity"][2][-1], c, run_time)
    measured = {
        "overshoot_fraction": shoot,
        "oscillation_index": wiggle,
        "steady_force_N": {name: float(r[2][-1]) for name, r in runs.items()},
        "peak_time_s": {name: float(r[0][np.argmax(r[2])]) for name, r in runs.items()},
        "acceleration_gain_ratio_for_equal_steady_state": equal_gain / c,
    }
    tol = OVERSHOOT_TOLERANCE
    checks = [
        Check.at_most("both levels: force overshoot fraction", shoot["both"], tol,
                      reported="no overshoot"),
        Check.at_least("velocity level: force overshoot fraction", shoot["velocity"], tol,
                       reported="overshoots"),
        Check.at_least("acceleration level: force overshoot fraction", shoot["acceleration"],
                       tol, reported="overshoots"),
        Check.true("acceleration level oscillates more than velocity level",
                   wiggle["acceleration"] > wiggle["velocity"], reported="more oscillatory"),
        Check.close("acceleration gain for the same steady state, x c", equal_gain / c, GAIN_RATIO,
                    rtol=0.02),
    ]
    return ExperimentResult(measured, checks, {"levels": _figure(runs, params)}, notes=(
        "The gain ratio equals alpha_z by the steady-state equations; the paper's 36 implies"
        " alpha_z = 36, chosen here (with --set alpha_z=48 the ratio is 48 and that check"
        " fails, as it should). Stiffness 500 N/m and c = 0.1 m/N are chosen."))


def _figure(runs: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]],
            params: GFig2Params) -> Any:
    fig, axes = new_figure(2, 1, height_per_row=2.8)
    styles = {"velocity": "b-", "both": "r--", "acceleration": "k-."}
    for name, (t, y, f) in runs.items():
        axes[0, 0].plot(t, y, styles[name], label=name)
        axes[1, 0].plot(t, f, styles[name], label=name)
    axes[0, 0].axhline(params.object, color="0.5", ls=":", label="object")
    axes[0, 0].set(ylabel="y [m]")
    axes[1, 0].set(xlabel="t [s]", ylabel="F [N]")
    axes[0, 0].legend(fontsize=7)
    return fig

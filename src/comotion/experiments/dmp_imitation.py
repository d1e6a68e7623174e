"""DMP-imitation: imitation, temporal scaling and goal change of the phase DMP (G1).

The demonstration is "recorded-like": a 3-D reaching movement with a via-point bump, sampled at
the paper's 200 Hz and corrupted by Gaussian sensor noise (chosen values: the paper reports no
numbers for G1, only the properties checked here).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..dmp import DMP
from . import Check, ExperimentResult, RunContext, register
from ._params import param
from ._plotting import new_figure


@dataclass(frozen=True)
class DmpImitationParams:
    """Parameters of DMP-imitation; their meaning and source are in the module docstring."""

    duration_s: float = param(2.0, gt=0.0, le=600.0, unit="s")
    dt: float = param(0.005, gt=0.0, le=0.1, unit="s")
    n_weights_per_dim: int = param(30, ge=1, le=1000, unit="basis functions")
    noise_m: float = param(0.0005, ge=0.0, le=0.1, unit="m")
    regularization: float = param(1e-6, ge=0.0, le=1.0, unit="1")
    goal_shift_m: list[float] = param([0.1, -0.05, 0.08], ge=-1.0, le=1.0, unit="m")
    integrator: str = "rk4"
    smoothing_window: int = param(21, ge=1, le=1001, unit="samples")


def demonstration(duration_s: float, dt: float, noise_m: float,
                  rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """A minimum-jerk reach from (0.4, -0.2, 0.3) m to (0.6, 0.2, 0.5) m with a bump in z."""
    T = np.arange(0.0, duration_s + 0.5 * dt, dt)
    s = T / duration_s
    blend = 10 * s**3 - 15 * s**4 + 6 * s**5
    start, goal = np.array([0.4, -0.2, 0.3]), np.array([0.6, 0.2, 0.5])
    Y = start + blend[:, None] * (goal - start)
    Y[:, 2] += 0.08 * np.sin(np.pi * s) ** 2
    return T, Y + rng.normal(0.0, noise_m, size=Y.shape)


@register(
    "DMP-imitation",
    title="Phase DMP: imitation, temporal scaling and goal change",
    source="G1 (eqs 1-5)",
    params=DmpImitationParams(),
    quick=replace(DmpImitationParams(), n_weights_per_dim=20),
    reported={
        "attractor": "unique attractor y = g, z = 0",
        "temporal_scaling": "tau scales the duration without changing the path",
        "critical_damping": "alpha_z = 4 beta_z: linear part critically damped",
    },
)
def run(params: DmpImitationParams, ctx: RunContext) -> ExperimentResult:
    T, Y_recorded = demonstration(params.duration_s, params.dt, params.noise_m, ctx.rng)
    Y = _smooth(Y_recorded, params.smoothing_window)
    span = np.ptp(Y, axis=0)
    dmp = DMP(3, dt=params.dt, n_weights_per_dim=params.n_weights_per_dim,
              integrator=params.integrator)
    dmp.imitate(T, Y, regularization_coefficient=params.regularization)
    dmp.configure(start_yd=np.zeros(3))  # the recorded reach starts at rest
    _, Y_fit = dmp.open_loop()
    n = min(len(Y_fit), len(Y))
    rms_rel = np.sqrt(np.mean((Y_fit[:n] - Y[:n]) ** 2, axis=0)) / span

    tau = dmp.execution_time_
    dmp.configure(execution_time=2 * tau)
    T_slow, Y_slow = dmp.open_loop()
    dmp.configure(execution_time=tau)
    scaled_dev = np.max(np.abs(Y_slow[::2][:n] - Y_fit[:n]), axis=0) / span

    goal = Y[-1] + np.asarray(params.goal_shift_m)
    dmp.configure(goal_y=goal)
    T_goal, Y_goal = dmp.open_loop(run_t=4 * tau)
    final_error = float(np.linalg.norm(Y_goal[-1] - goal))
    late = T_goal >= tau
    overshoot_imitated = _overshoot(Y_goal[late], goal, Y_goal[0])
    linear = DMP(3, execution_time=tau, dt=params.dt, integrator=params.integrator)
    linear.configure(start_y=Y[0], goal_y=goal)
    _, Y_linear = linear.open_loop(run_t=4 * tau)
    overshoot = _overshoot(Y_linear, goal, Y_linear[0])
    ctx.progress(1, 1)

    checks = [
        Check.at_most("imitation RMS error / range (worst DOF)", float(rms_rel.max()), 0.01,
                      reported="reproduces the demonstration"),
        Check.at_most("path deviation at 2 tau, resampled / range", float(scaled_dev.max()), 0.01,
                      reported="same path in twice the time"),
        Check.at_most("distance to the new goal after 4 tau (m)", final_error, 1e-3,
                      reported="converges to the attractor y = g"),
        Check.at_most("overshoot of the linear part (f = 0) past the new goal (m)", overshoot,
                      1e-9, reported="critically damped: no overshoot"),
    ]
    measured = {
        "rms_error_over_range": rms_rel.tolist(),
        "time_scaling_deviation_over_range": scaled_dev.tolist(),
        "final_goal_error_m": final_error,
        "goal_overshoot_linear_m": overshoot,
        "goal_overshoot_imitated_after_tau_m": overshoot_imitated,
        "execution_time_s": tau,
    }
    notes = (
        "The recorded demonstration is smoothed (Savitzky-Golay) before imitation, as one does "
        "with real recordings; the forcing term is not scaled with the goal (G1), so an imitated "
        "movement to a shifted goal may pass it slightly while f decays "
        f"({overshoot_imitated * 1e3:.2f} mm here)."
    )
    figures = _figures(T, Y_recorded, Y_fit, T_slow, Y_slow, T_goal, Y_goal, goal)
    return ExperimentResult(measured, checks, notes=notes, figures=figures)


def _smooth(Y: np.ndarray, window: int) -> np.ndarray:
    from scipy.signal import savgol_filter

    if window < 5:
        return Y
    window = min(window | 1, len(Y) - (1 - len(Y) % 2))
    return savgol_filter(Y, window, polyorder=3, axis=0)


def _overshoot(path: np.ndarray, goal: np.ndarray, start: np.ndarray) -> float:
    """Largest excursion beyond the goal, along each DOF's direction of approach (m)."""
    direction = np.sign(goal - start)
    beyond = (path - goal) * direction
    return float(max(0.0, beyond.max()))


def _figures(T, Y, Y_fit, T_slow, Y_slow, T_goal, Y_goal, goal) -> dict[str, Any]:
    labels = ("x", "y", "z")
    fig, axes = new_figure(3, 1, sharex=False)
    for d in range(3):
        ax = axes[d, 0]
        ax.plot(T, Y[:, d], ".", ms=2, color="0.6", label="demonstration")
        ax.plot(T[: len(Y_fit)], Y_fit[: len(T), d], label="DMP, tau")
        ax.plot(T_slow / 2, Y_slow[:, d], "--", label="DMP, 2 tau (time / 2)")
        ax.set_ylabel(f"{labels[d]} (m)")
    axes[0, 0].legend(fontsize=8)
    axes[-1, 0].set_xlabel("t (s)")
    fig.suptitle("Imitation and temporal scaling")
    fig2, axes2 = new_figure(1, 1)
    ax = axes2[0, 0]
    for d in range(3):
        ax.plot(T_goal, Y_goal[:, d], label=f"{labels[d]}")
        ax.axhline(goal[d], color="0.5", lw=0.8, ls=":")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("position (m)")
    ax.set_title("Goal change: converges to the new goal (dotted)")
    ax.legend(fontsize=8)
    return {"imitation": fig, "goal_change": fig2}

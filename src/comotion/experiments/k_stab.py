"""K-stab: the passive spring-coupled pair settles at FP1; critical damping along the spring (K5).

Two agents with f = 0 (zero DMP weights), no sensors and no learning, coupled by the paper's
spring, are simulated until they settle; the settled half-distance r_y and the centre of mass
are compared with the fixed point FP1 of the appendix, once with the paper's per-sample gains
(alpha = 0.75, beta = alpha / 4, dt = 1 sample: the paper's own discretisation) and once close
to continuous time (dt = 0.05 samples). The paper's alpha is below alpha_min = sqrt(8 k / m), so
no positive beta damps its spring critically (beta_c^y < 0: the pair oscillates along the
spring, as the paper says). The damping claim is therefore measured with a chosen alpha above
alpha_min: beta = beta_c^y must approach FP1 along the spring without overshoot, the standard
beta = alpha / 4 with overshoot. Start and goal geometry are chosen, not given.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..analysis import spring_stability
from ..dmp import TimeDMP
from ..interaction import CoupledAgents, InteractiveAgent, Spring
from . import Check, ExperimentResult, RunContext, register
from ._params import param
from ._plotting import new_figure


@dataclass(frozen=True)
class KStabParams:
    """Parameters of K-stab; their meaning and source are in the module docstring."""

    alpha: float = param(0.75, gt=0.0, le=10.0, unit="1/sample")
    m: float = param(1.0, gt=0.0, le=10000.0, unit="1")
    k: float = param(0.95, gt=0.0, le=10000.0, unit="1")
    d: float = param(50.0, ge=0.0, le=10000.0, unit="1")
    a: float = param(40.0, ge=0.0, le=10000.0, unit="1")
    goal_x: float = param(10.0, ge=-1000.0, le=1000.0, unit="cm")
    goal_z: float = param(2.0, ge=-1000.0, le=1000.0, unit="cm")
    settle_samples: int = param(3000, ge=1, le=1000000, unit="samples")
    damping_alpha: float = param(3.2, gt=0.0, le=100.0, unit="1/sample")
    damping_dt: float = param(0.002, gt=0.0, le=1.0, unit="samples")
    damping_time: float = param(12.0, gt=0.0, le=1000000.0, unit="samples")


def pair(alpha: float, beta: float, m: float, k: float, d: float, a: float, *,
         starts: np.ndarray, goal_x: float, goal_z: float, dt: float, duration: float
         ) -> CoupledAgents:
    """Two passive agents (zero weights, no sensors) with goals at (g_x, +-a/2, g_z)."""
    agents = []
    for sign, start in zip((1.0, -1.0), starts, strict=True):
        dmp = TimeDMP(3, execution_time=duration, dt=dt, n_weights_per_dim=10, alpha=alpha,
                      beta=beta)
        dmp.configure(start_y=start, goal_y=[goal_x, sign * a / 2, goal_z])
        dmp.reset()
        agent = InteractiveAgent(dmp, mass=m)
        agents.append(agent)
    return CoupledAgents(agents, Spring(k, d))


def half_distance_y(trial: Any) -> np.ndarray:
    """r_y = (y_1 - y_2) / 2 along the trial."""
    return 0.5 * (trial.actual[0, :, 1] - trial.actual[1, :, 1])


@register(
    "K-stab",
    title="Passive spring-coupled pair settles at FP1; critical damping along the spring",
    source="K5 (appendix A, eqs A.3-A.5)",
    params=KStabParams(),
    quick=replace(KStabParams(), settle_samples=2000, damping_time=10.0),
    reported={"FP1": "r_y* = (a m alpha beta + 2 d k) / (2 m alpha beta + 4 k), stable",
              "beta_c_y": "(m alpha^2 - 8 k) / (4 m alpha): no oscillation along the spring",
              "alpha_over_4": "oscillates along the spring"},
)
def run(params: KStabParams, ctx: RunContext) -> ExperimentResult:
    alpha, m, k, d, a = (float(getattr(params, n)) for n in ("alpha", "m", "k", "d", "a"))
    beta = alpha / 4.0
    theory = spring_stability(alpha, beta, m, k, d, a)
    starts = np.array([[0.0, 20.0, 5.0], [3.0, -20.0, -5.0]])
    settled = {}
    for label, dt in (("per_sample", 1.0), ("fine", 0.05)):
        system = pair(alpha, beta, m, k, d, a, starts=starts, goal_x=params.goal_x,
                      goal_z=params.goal_z, dt=dt, duration=100.0)
        n_steps = int(round((100.0 + params.settle_samples) / dt))
        trial = system.run_trial(learn=False, n_steps=n_steps)
        centre = trial.actual[:, -1].mean(axis=0)
        settled[label] = (trial, float(half_distance_y(trial)[-1]), centre)
        ctx.progress(len(settled), 4)
    # Damping along the spring with alpha above alpha_min.
    alpha_d = float(params.damping_alpha)
    damping = spring_stability(alpha_d, alpha_d / 4.0, m, k, d, a)
    runs = {}
    for label, b in (("beta_c_y", damping.beta_c_y), ("alpha_over_4", alpha_d / 4.0)):
        fp1 = spring_stability(alpha_d, b, m, k, d, a).fp1_ry
        system = pair(alpha_d, b, m, k, d, a, starts=np.array([[0.0, a / 2, 0.0],
                                                               [0.0, -a / 2, 0.0]]),
                      goal_x=0.0, goal_z=0.0, dt=float(params.damping_dt), duration=1e-3)
        n_steps = int(round(params.damping_time / params.damping_dt))
        trial = system.run_trial(learn=False, n_steps=n_steps)
        r_y = half_distance_y(trial)
        overshoot = float(np.max(r_y - fp1) / abs(fp1 - r_y[0]))
        runs[label] = (trial, r_y, fp1, max(0.0, overshoot))
        ctx.progress(2 + len(runs), 4)
    centre_error = {key: float(np.linalg.norm(v[2] - [params.goal_x, 0.0, params.goal_z]))
                    for key, v in settled.items()}
    measured = {
        "fp1_ry_theory": theory.fp1_ry,
        "fp2_ry_theory": theory.fp2_ry,
        "settled_ry_per_sample": settled["per_sample"][1],
        "settled_ry_fine": settled["fine"][1],
        "centre_error_per_sample": centre_error["per_sample"],
        "centre_error_fine": centre_error["fine"],
        "beta_c_y_paper_gains": theory.beta_c_y,
        "alpha_min": theory.alpha_min,
        "damping_alpha": alpha_d,
        "beta_c_y_damping": damping.beta_c_y,
        "overshoot_fraction_beta_c_y": runs["beta_c_y"][3],
        "overshoot_fraction_alpha_over_4": runs["alpha_over_4"][3],
    }
    checks = [
        Check.close("settled r_y, per-sample gains (cm)", settled["per_sample"][1], theory.fp1_ry,
                    atol=1e-3),
        Check.close("settled r_y, dt = 0.05 samples (cm)", settled["fine"][1], theory.fp1_ry,
                    atol=1e-3),
        Check.at_most("centre of mass at (g_x, 0, g_z), per-sample gains (cm)",
                      centre_error["per_sample"], 1e-3, reported="R* = (g_x, 0, g_z)"),
        Check.true("paper's alpha below alpha_min: beta_c^y < 0 (spring oscillates)",
                   theory.beta_c_y < 0.0 and alpha < theory.alpha_min,
                   reported="alpha > sqrt(8k/m) needed"),
        Check.at_most("overshoot along the spring at beta = beta_c^y (fraction of the approach)",
                      runs["beta_c_y"][3], 1e-3, reported="critically damped: none"),
        Check.at_least("overshoot along the spring at beta = alpha / 4",
                       runs["alpha_over_4"][3], 0.01, reported="oscillates"),
    ]
    notes = (f"FP1 r_y* = {theory.fp1_ry:.4f} cm; FP2 r_y* = {theory.fp2_ry}. With the paper's "
             f"gains beta_c^y = {theory.beta_c_y:.3f} < 0 (alpha_min = {theory.alpha_min:.3f}), "
             f"so the damping comparison uses alpha = {alpha_d:g} (chosen).")
    return ExperimentResult(measured, checks, _figures(settled, runs, theory.fp1_ry), notes=notes)


def _figures(settled: dict[str, Any], runs: dict[str, Any], fp1: float) -> dict[str, Any]:
    fig, axes = new_figure(2, 1)
    trial = settled["per_sample"][0]
    ax = axes[0, 0]
    ax.plot(trial.t, half_distance_y(trial), label="r_y, per-sample gains")
    ax.axhline(fp1, color="0.4", ls=":", label="FP1")
    ax.set_xlabel("t (samples)")
    ax.set_ylabel("r_y (cm)")
    ax.legend(fontsize=8)
    ax = axes[1, 0]
    for label, (trial_d, r_y, fp, _) in runs.items():
        ax.plot(trial_d.t, r_y - fp, label=label)
    ax.axhline(0.0, color="0.4", ls=":")
    ax.set_xlabel("t (time units of alpha)")
    ax.set_ylabel("r_y - FP1 (cm)")
    ax.legend(fontsize=8)
    return {"settling": fig}

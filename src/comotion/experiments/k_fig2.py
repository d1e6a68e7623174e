"""K-fig2: interaction learning with obstacle avoidance; free roles vs fixed master/slave (Fig. 2).

The agents have the same straight planned paths (200 cm along x in 1000 samples, 50 cm apart
along y) and each meets an obstacle on its path: P early (avoiding towards +y), Q late (towards
-y), with the paper's gains (Gamma^P = 2 / 5, Gamma^Q = -2 / -5, mu = 0.4). The obstacles are
spheres of radius 9 cm on the paths at x = 35 and 185 cm (chosen: each agent alone would pass
its obstacle without touching, the coupled pair before learning touches). Free roles: both
learn; master/slave: only Q (the slave) learns, P (the master) keeps rho = 0.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..interaction import SensorSettings, Spring, learn_interaction
from . import Check, ExperimentResult, RunContext, register
from ._k_scenarios import fig2_system
from ._params import param
from ._plotting import new_figure
from .k_fig1 import TRIAL_COUNT_FACTOR, trial_count_check


@dataclass(frozen=True)
class KFig2Params:
    """Parameters of K-fig2; their meaning and source are in the module docstring."""

    learning_rate: float = param(0.4, ge=0.0, le=10.0, unit="1")
    obstacle_radius: float = param(9.0, gt=0.0, le=1000.0, unit="cm")
    max_trials: int = param(100, ge=1, le=10000, unit="trials")
    shown_trials: int = param(3, ge=1, le=1000, unit="trials")


REPORTED: dict[str, Any] = {"weights_stable_after_trials": {"P": 16, "Q": 17},
                           "free_roles": "touch stops after learning; roles swap by situation",
                           "master_slave": "Q (slave) never avoids its obstacle"}


@register(
    "K-fig2",
    title="Interaction learning with obstacles: free roles vs master/slave",
    source="K6, Fig. 2",
    params=KFig2Params(),
    quick=replace(KFig2Params(), max_trials=40),
    reported=REPORTED,
)
def run(params: KFig2Params, ctx: RunContext) -> ExperimentResult:
    mu, radius = params.learning_rate, params.obstacle_radius
    alone = fig2_system(mu, mu, obstacle_radius=radius,
                        spring=Spring(0.0, 50.0)).run_trial(interaction=False)
    free = fig2_system(mu, mu, obstacle_radius=radius)
    control = free.run_trial(interaction=False)
    free_result = learn_interaction(free, max_trials=params.max_trials, keep_trials=True)
    free_after = free.run_trial(learn=False)
    ctx.progress(1, 2)
    slave = fig2_system(0.0, mu, obstacle_radius=radius)
    slave_result = learn_interaction(slave, max_trials=params.max_trials)
    slave_after = slave.run_trial(learn=False)
    ctx.progress(2, 2)
    literal = fig2_system(mu, mu, obstacle_radius=radius)
    for agent in literal.agents:
        agent.sensors = SensorSettings(literal_seed=True)
    literal_result = learn_interaction(literal, max_trials=params.max_trials)
    literal_after = literal.run_trial(learn=False)
    counts = dict(zip("PQ", free_result.trials_to_learn.tolist(), strict=True))
    leader_p = _leader_times(control, 0)
    leader_q = _leader_times(control, 1)
    measured = {
        "alone_min_distance_cm": alone.distance.min(axis=1).tolist(),
        "control_touched": control.touched.tolist(),
        "control_min_distance_cm": control.distance.min(axis=1).tolist(),
        "free_status": free_result.status,
        "free_trials_to_learn": free_result.trials_to_learn.tolist(),
        "free_weights": free.weights[:, 1].tolist(),
        "free_after_touched": free_after.touched.tolist(),
        "free_after_min_distance_cm": free_after.distance.min(axis=1).tolist(),
        "master_slave_status": slave_result.status,
        "master_slave_trials_to_learn": slave_result.trials_to_learn.tolist(),
        "master_slave_weights": slave.weights[:, 1].tolist(),
        "master_slave_after_touched": slave_after.touched.tolist(),
        "master_slave_after_min_distance_cm": slave_after.distance.min(axis=1).tolist(),
        "leader_window_P_samples": leader_p,
        "leader_window_Q_samples": leader_q,
        "literal_seed_reading": {"status": literal_result.status,
                                 "n_trials": literal_result.n_trials,
                                 "after_touched": literal_after.touched.tolist()},
    }
    checks = [
        Check.true("alone, neither agent touches its obstacle", not np.any(alone.touched),
                   reported="obstacle avoidance works for a single agent"),
        Check.true("coupled, before learning, an agent touches", bool(np.any(control.touched)),
                   reported="pushed into the obstacles before learning"),
        Check.true("free roles: learning converges", free_result.converged,
                   reported="weights stable"),
        trial_count_check("free roles: trials until the weights are stable", counts,
                          REPORTED["weights_stable_after_trials"]),
        Check.true("free roles: no touch after learning", not np.any(free_after.touched),
                   reported="touch stops"),
        Check.true("roles swap: P leads first, Q later (eta windows)",
                   leader_p[0] < leader_q[0], reported="the agent meeting an obstacle leads"),
        Check.true("master/slave: the slave still touches its obstacle after learning",
                   bool(slave_after.touched[1]), reported="Q never avoids its obstacle"),
    ]
    notes = (f"Free roles: {free_result.message}; master/slave: {slave_result.message}. Read "
             "literally (A_V = delta / Theta_V, D only where |y_a - y_p| < Theta_D), free roles "
             f"end '{literal_result.status}' and touch {literal_after.touched.tolist()}.")
    if not checks[3].holds:
        notes += (f" Trial count does not reproduce: the weights are stable after {counts['P']} "
                  f"(P) and {counts['Q']} (Q) trials against the paper's 16 and 17 (tolerance: "
                  f"a factor of {TRIAL_COUNT_FACTOR:g}). The count depends on the obstacle "
                  "geometry (size and position), the path speed and how deep the unlearned pair "
                  "is pushed into the obstacles, none of which the paper gives (the 9 cm "
                  "spheres at x = 35 / 185 cm are chosen). The qualitative claims (touch stops, "
                  "roles swap, the slave keeps touching) are checked separately.")
    return ExperimentResult(measured, checks,
                            _figures(control, free_result, free_after, slave_after,
                                     params.shown_trials, free.obstacles), notes=notes)


def _leader_times(trial: Any, agent: int) -> list[int]:
    """First and last sample with eta = 0 (the agent avoids and leads), or [-1, -1]."""
    busy = np.flatnonzero(trial.eta[agent] == 0.0)
    return [int(busy[0]), int(busy[-1])] if busy.size else [-1, -1]


def _figures(control: Any, result: Any, free_after: Any, slave_after: Any, shown: int,
             obstacles: Any) -> dict[str, Any]:
    from matplotlib.patches import Circle

    trials = [control, *result.trials[:shown]]
    t = np.concatenate([tr.t + i * (tr.t[-1] + 1) for i, tr in enumerate(trials)])
    fig, axes = new_figure(5, 1, height_per_row=1.6)
    rows = (("displacement", "D (cm)"), ("force", "F"), ("u_interact", "u^I"),
            ("weights", "rho"))
    for ax, (name, label) in zip(axes[:4, 0], rows, strict=True):
        for j, who in enumerate("PQ"):
            ax.plot(t, np.concatenate([getattr(tr, name)[j, :, 1] for tr in trials]), lw=0.8,
                    label=who)
        ax.set_ylabel(label)
    axes[0, 0].legend(fontsize=8)
    ax = axes[4, 0]
    for j, who in enumerate("PQ"):
        ax.plot(t, np.concatenate([tr.touch[j] for tr in trials]) * (1 - 0.1 * j), lw=0.8,
                label=f"A_T {who}")
    ax.set_ylabel("touch")
    ax.set_xlabel("t (samples)")
    traj, axes_t = new_figure(2, 1, height_per_row=3.0)
    for ax, after, title in ((axes_t[0, 0], free_after, "free roles"),
                             (axes_t[1, 0], slave_after, "master (P) / slave (Q)")):
        for j, colour in enumerate(("C0", "C3")):
            ax.plot(control.actual[j, :, 0], control.actual[j, :, 1], "--", color=colour)
            ax.plot(after.actual[j, :, 0], after.actual[j, :, 1], color=colour)
        for obstacle in obstacles:
            ax.add_patch(Circle(tuple(obstacle.center), obstacle.radius, color="0.6"))
        ax.set_title(f"{title}: dashed before, solid after learning", fontsize=9)
        ax.set_ylabel("y (cm)")
        ax.set_aspect("equal")
    axes_t[1, 0].set_xlabel("x (cm)")
    return {"signals": fig, "trajectories": traj}

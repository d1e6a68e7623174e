"""K-fig1: interaction learning without obstacles, different paths, y learned (K6, Fig. 1).

Two agents travel 200 cm along x in one 5 s trial (1000 samples), 50 cm apart along y; their
planned paths differ (P bulges towards +y, Q towards -y: hand-set DMP weights, chosen, as the
paper's were "generated manually"). A control trial (no learning, u^I = 0) gives the passive
equilibrium; learning trials follow with mu = 0.04 until the paper's stopping rule holds.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..interaction import SensorSettings, learn_interaction
from . import Check, ExperimentResult, RunContext, register
from ._k_scenarios import fig1_system
from ._params import param
from ._plotting import new_figure

TRIAL_COUNT_FACTOR = 2.0  # tolerance of the trial-count checks of K-fig1, K-fig2 and K-fig3


def trial_count_check(name: str, measured: Mapping[str, int], reported: Mapping[str, int], *,
                      factor: float = TRIAL_COUNT_FACTOR) -> Check:
    """Holds when every agent's trial count is within ``factor`` of the paper's, both ways.

    ``measured`` and ``reported`` map an agent name (or "P and Q" when the paper gives one
    count for both) to trials until its weights are stable; a count far below the paper's
    does not reproduce it any more than one above.
    """
    counts = {key: int(measured[key]) for key in reported}
    holds = all(reported[key] / factor <= counts[key] <= factor * reported[key]
                for key in reported)
    return Check(name, dict(reported), counts, bool(holds),
                 f"each: reported / {factor:g} <= measured <= {factor:g} reported")


@dataclass(frozen=True)
class KFig1Params:
    """Parameters of K-fig1; their meaning and source are in the module docstring."""

    learning_rate: float = param(0.04, ge=0.0, le=10.0, unit="1")
    bump_p: float = param(3.0, ge=-1000.0, le=1000.0, unit="1")
    bump_q: float = param(-1.5, ge=-1000.0, le=1000.0, unit="1")
    max_trials: int = param(100, ge=1, le=10000, unit="trials")
    shown_trials: int = param(5, ge=1, le=1000, unit="trials")


REPORTED: dict[str, Any] = {
    "forces": "much lower from the first learning trial", "D": "vanishes",
    "weights_stable_after_trials": 8,
    "paths": "converge to the passive equilibrium, with low force",
}


@register(
    "K-fig1",
    title="Interaction learning without obstacles (1-D, different paths)",
    source="K6, Fig. 1",
    params=KFig1Params(),
    quick=replace(KFig1Params(), max_trials=40),
    reported=REPORTED,
)
def run(params: KFig1Params, ctx: RunContext) -> ExperimentResult:
    system = fig1_system(params.learning_rate, params.bump_p, params.bump_q)
    control = system.run_trial(interaction=False)
    result = learn_interaction(
        system, max_trials=params.max_trials, keep_trials=True,
        on_trial=lambda i, _: ctx.progress(i, params.max_trials),
    )
    after = system.run_trial(learn=False)
    first = result.trials[0] if result.trials else control
    control_force = float(np.mean(control.mean_force))
    first_force = float(np.mean(first.mean_force))
    after_force = float(np.mean(after.mean_force))
    path_gap = float(np.max(np.abs(control.actual - after.actual)))
    planned_gap = float(np.max(np.abs(control.planned[0, :, 1] - control.planned[1, :, 1]) -
                               50.0))
    trials = int(np.max(result.trials_to_learn))
    literal = _literal_seed_run(params)
    measured = {
        "status": result.status,
        "trials_to_learn": result.trials_to_learn.tolist(),
        "weights": system.weights[:, 1].tolist(),
        "mean_force_control": control_force,
        "mean_force_first_learning_trial": first_force,
        "mean_force_after_learning": after_force,
        "max_force_control": float(np.max(control.max_force)),
        "max_force_after_learning": float(np.max(after.max_force)),
        "displacement_triggered_after": bool(np.any(after.displaced)),
        "max_path_difference_learned_vs_passive_cm": path_gap,
        "max_planned_separation_change_cm": planned_gap,
        "literal_seed_reading": literal,
    }
    checks = [
        Check.at_most("mean |F^S| first learning trial / control", first_force / control_force,
                      0.5, reported="much lower from the first learning trial"),
        Check.true("learning converged (no D, weights unchanged for 5 trials)",
                   result.converged, reported="D vanishes"),
        trial_count_check("trials until the weights are stable (larger of P, Q)",
                          {"P and Q": trials},
                          {"P and Q": REPORTED["weights_stable_after_trials"]}),
        Check.at_most("mean |F^S| after learning / control", after_force / control_force, 0.25,
                      reported="low force"),
        Check.at_most("learned paths vs passive equilibrium, max gap (cm)", path_gap, 2.0,
                      reported="converge to the passive equilibrium"),
    ]
    notes = ("Read literally (A_V = delta / Theta_V, D only where |y_a - y_p| < Theta_D) the "
             f"same run ends '{literal['status']}' after {literal['n_trials']} trials. " +
             f"Paths chosen (P bump weight {params.bump_p:g}, Q {params.bump_q:g}; the "
             f"planned separation changes by up to {planned_gap:.1f} cm). {result.message}. The "
             f"weights are stable after {trials} trials (P {result.trials_to_learn[0]}, Q "
             f"{result.trials_to_learn[1]}); the check asks for the paper's 8 within a factor "
             f"of {TRIAL_COUNT_FACTOR:g}"
             + ("" if checks[2].holds else ", and the count does not reproduce it")
             + ". The trial count depends on the path difference, which the paper does not "
             "give.")
    return ExperimentResult(measured, checks,
                            _figures(control, result, after, params.shown_trials), notes=notes)


def _literal_seed_run(params: KFig1Params) -> dict[str, Any]:
    """The same learning with the seed text's sensor formulas as printed (for comparison)."""
    system = fig1_system(params.learning_rate, params.bump_p, params.bump_q)
    for agent in system.agents:
        agent.sensors = SensorSettings(literal_seed=True)
    result = learn_interaction(system, max_trials=params.max_trials)
    return {"status": result.status, "n_trials": result.n_trials,
            "weights": system.weights[:, 1].tolist()}


def _figures(control: Any, result: Any, after: Any, shown: int) -> dict[str, Any]:
    trials = [control, *result.trials[:shown]]
    t = np.concatenate([tr.t + i * (tr.t[-1] + 1) for i, tr in enumerate(trials)])
    fig, axes = new_figure(4, 1, height_per_row=1.8)
    rows = (("displacement", "D (cm)"), ("force", "F"), ("u_interact", "u^I"),
            ("weights", "rho"))
    for ax, (name, label) in zip(axes[:, 0], rows, strict=True):
        ax.plot(t, np.concatenate([getattr(tr, name)[1, :, 1] for tr in trials]), lw=0.8)
        ax.set_ylabel(label)
    axes[0, 0].set_title("Agent Q: control trial, then learning trials")
    axes[-1, 0].set_xlabel("t (samples)")
    traj, ax = new_figure(1, 1, height_per_row=3.2)
    ax = ax[0, 0]
    for j, colour in enumerate(("C0", "C3")):
        ax.plot(control.planned[j, :, 0], control.planned[j, :, 1], ":", color=colour,
                label="planned" if j == 0 else None)
        ax.plot(control.actual[j, :, 0], control.actual[j, :, 1], "--", color=colour,
                label="passive equilibrium" if j == 0 else None)
        ax.plot(after.actual[j, :, 0], after.actual[j, :, 1], color=colour,
                label="after learning" if j == 0 else None)
        ax.plot(*control.actual[j, 0], "o", color="green")
        ax.plot(*control.actual[j, -1], "o", color="red")
    ax.set_xlabel("x (cm)")
    ax.set_ylabel("y (cm)")
    ax.legend(fontsize=8)
    return {"signals": fig, "trajectories": traj}

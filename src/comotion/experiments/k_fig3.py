"""K-fig3: interaction learning in 3-D with obstacles, all coordinates learned (K6, Fig. 3A-C).

P's planned path bulges in z, Q's in y, and their goals are not 50 cm apart (the spring ends
stretched and tilted), so forces act along every axis; P meets an obstacle early and avoids
upwards, Q one late and avoids outwards (-y); mu = 0.2 (the paper's). Geometry chosen (see
:mod:`comotion.experiments._k_scenarios`).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..interaction import Spring, learn_interaction
from . import Check, ExperimentResult, RunContext, register
from ._k_scenarios import fig3_system
from ._params import param
from ._plotting import new_figure
from .k_fig1 import TRIAL_COUNT_FACTOR, trial_count_check


@dataclass(frozen=True)
class KFig3Params:
    """Parameters of K-fig3; their meaning and source are in the module docstring."""

    learning_rate: float = param(0.2, ge=0.0, le=10.0, unit="1")
    max_trials: int = param(100, ge=1, le=10000, unit="trials")
    shown_trials: int = param(4, ge=1, le=1000, unit="trials")


REPORTED: dict[str, Any] = {
    "weights_stable_after_trials": {"P": 17, "Q": 9},
    "displacement": "decreases in all three coordinates as learning proceeds",
}


@register(
    "K-fig3",
    title="Interaction learning in 3-D with obstacles",
    source="K6, Fig. 3A-C",
    params=KFig3Params(),
    quick=replace(KFig3Params(), max_trials=40),
    reported=REPORTED,
)
def run(params: KFig3Params, ctx: RunContext) -> ExperimentResult:
    mu = params.learning_rate
    alone = fig3_system(mu, spring=Spring(0.0, 50.0)).run_trial(interaction=False)
    system = fig3_system(mu)
    control = system.run_trial(interaction=False)
    result = learn_interaction(system, max_trials=params.max_trials, keep_trials=True,
                               on_trial=lambda i, _: ctx.progress(i, params.max_trials))
    after = system.run_trial(learn=False)
    control_disp = np.max(np.abs(control.actual - control.planned), axis=1)
    learned_axes = np.abs(system.weights) > 0.0
    control_force = float(np.mean(control.mean_force))
    after_force = float(np.mean(after.mean_force))
    measured = {
        "status": result.status,
        "trials_to_learn": result.trials_to_learn.tolist(),
        "weights": system.weights.tolist(),
        "coordinates_with_learned_weight": learned_axes.tolist(),
        "control_max_displacement_cm": control_disp.tolist(),
        "control_touched": control.touched.tolist(),
        "after_touched": after.touched.tolist(),
        "alone_touched": alone.touched.tolist(),
        "mean_force_control": control_force,
        "mean_force_after": after_force,
        "fraction_of_control_trial_not_inhibited": np.mean(control.eta, axis=1).tolist(),
    }
    all_axes = bool(np.all(learned_axes))
    counts = dict(zip("PQ", result.trials_to_learn.tolist(), strict=True))
    checks = [
        Check.true("learning converges", result.converged, reported="weights stable"),
        trial_count_check("trials until the weights are stable", counts,
                          REPORTED["weights_stable_after_trials"]),
        Check.true("no touch after learning", not np.any(after.touched),
                   reported="obstacles avoided"),
        Check.at_most("mean |F^S| after learning / control", after_force / control_force, 0.5,
                      reported="forces reduced"),
        Check.true("weights learned on all three coordinates", all_axes,
                   reported="x, y and z weights (Fig. 3B)"),
    ]
    notes = result.message + "."
    if not checks[1].holds:
        notes += (f" Trial count does not reproduce: the weights are stable after {counts['P']} "
                  f"(P) and {counts['Q']} (Q) trials against the paper's 17 and 9 (tolerance: a "
                  f"factor of {TRIAL_COUNT_FACTOR:g}). The paper gives neither the paths nor the "
                  "obstacles' size and position, and with the chosen geometry (see "
                  "comotion.experiments._k_scenarios) the displacement stays below Theta_D after "
                  "a few trials.")
    if not all_axes:
        notes += (" Not every coordinate learned. Two causes, both measured here: an agent that "
                  "has seen an obstacle stays inhibited (eta = 0) until u^A has decayed below "
                  "epsilon = 1e-4, about 400-500 samples with a = 0.98, so P may learn only in "
                  f"{100 * np.mean(control.eta[0]):.0f}% of the trial and Q in "
                  f"{100 * np.mean(control.eta[1]):.0f}%; and a nearly relaxed spring has "
                  "almost no stiffness across its axis (k (d - L) / L ~ 0): learning along y "
                  "relaxes the spring within the first trials, and the x/z forces vanish with "
                  "the tension before x/z displacements exceed Theta_D = 1 cm. The paper's "
                  "paths are not given and may have coupled the axes more strongly.")
    return ExperimentResult(measured, checks, _figures(control, result, after,
                                                       params.shown_trials), notes=notes)


def _figures(control: Any, result: Any, after: Any, shown: int) -> dict[str, Any]:
    trials = [control, *result.trials[:shown]]
    t = np.concatenate([tr.t + i * (tr.t[-1] + 1) for i, tr in enumerate(trials)])
    fig, axes = new_figure(4, 1, height_per_row=1.7)
    rows = (("displacement", "D (cm)"), ("force", "F"), ("u_interact", "u^I"),
            ("weights", "rho"))
    for ax, (name, label) in zip(axes[:, 0], rows, strict=True):
        for i, axis in enumerate("XYZ"):
            ax.plot(t, np.concatenate([getattr(tr, name)[0, :, i] for tr in trials]), lw=0.8,
                    label=f"{axis} coord.")
        ax.set_ylabel(label)
    axes[0, 0].set_title("Agent P: control trial, then learning trials")
    axes[0, 0].legend(fontsize=7)
    axes[-1, 0].set_xlabel("t (samples)")
    traj, axes_t = new_figure(1, 3, width=10.0, height_per_row=3.0)
    for ax, (i, j) in zip(axes_t[0], ((0, 1), (0, 2), (1, 2)), strict=True):
        for agent, colour in enumerate(("C0", "C3")):
            ax.plot(control.planned[agent, :, i], control.planned[agent, :, j], ":",
                    color=colour)
            ax.plot(control.actual[agent, :, i], control.actual[agent, :, j], "--",
                    color=colour)
            ax.plot(after.actual[agent, :, i], after.actual[agent, :, j], color=colour)
        ax.set_xlabel("xyz"[i] + " (cm)")
        ax.set_ylabel("xyz"[j] + " (cm)")
    axes_t[0, 0].set_title("dotted planned, dashed before, solid after", fontsize=8)
    return {"signals": fig, "trajectories": traj}

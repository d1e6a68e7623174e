"""K-stats: 100 runs of the 3-D scene with random start and end; trials-to-learn vs mu (Fig. 3D).

Each run shifts the pair's start and, independently, its end by offsets drawn from
U[-5, 5] cm per axis (one draw each for the pair, so the spring starts relaxed; the obstacles
stay where they are), then learns with every learning rate of the sweep from zero weights.
A run succeeds when the paper's rule holds within ``max_trials``: no displacement and
unchanged weights for five consecutive trials. Run r draws its offsets from its own generator
``default_rng([seed, r])``, so the result does not depend on how runs are spread over workers.

The sweep runs on local processes (``workers``; 0 = one per CPU) or, when a Dask scheduler is
named (``--scheduler ADDR`` or ``COMOTION_DASK_SCHEDULER``), on that cluster.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from scipy import stats

from ..interaction import learn_interaction
from . import Check, ExperimentResult, RunContext, register
from ._k_scenarios import fig3_system
from ._parallel import map_runs
from ._params import param
from ._plotting import new_figure


@dataclass(frozen=True)
class KStatsParams:
    """Parameters of K-stats; their meaning and source are in the module docstring."""

    runs: int = param(100, ge=1, le=100000, unit="runs")
    learning_rates: list[float] = param([0.05, 0.1, 0.2, 0.4, 0.8], ge=0.0, le=10.0, unit="1")
    paper_learning_rate: float = param(0.2, ge=0.0, le=10.0, unit="1")
    shift_cm: float = param(5.0, ge=-1000.0, le=1000.0, unit="cm")
    max_trials: int = param(100, ge=1, le=10000, unit="trials")
    workers: int = param(0, ge=0, le=256, unit="processes")
    seed: int = param(2013, ge=0, le=4294967295, unit="1")
    obstacle_x: list[float] = param([30.0, 195.0], ge=-10000.0, le=10000.0, unit="cm")


def stats_run(task: tuple[int, int, Sequence[float], float, int, Sequence[float]]
              ) -> dict[str, Any]:
    """One run of the sweep: ``(seed, run, learning_rates, shift_cm, max_trials, obstacle_x)``.

    Returns the shifts drawn and, per learning rate, the status and trials to learn (the
    larger of the two agents').
    """
    seed, index, rates, shift, max_trials, obstacle_x = task
    obstacles = ((obstacle_x[0], 25.0, -4.0, 7.0), (obstacle_x[1], -21.0, 0.0, 7.0))
    rng = np.random.default_rng([seed, index])
    start_shift = rng.uniform(-shift, shift, 3)
    goal_shift = rng.uniform(-shift, shift, 3)
    outcomes = []
    for rate in rates:
        system = fig3_system(rate, start_shift=start_shift, goal_shift=goal_shift,
                             obstacles=obstacles)
        result = learn_interaction(system, max_trials=max_trials)
        outcomes.append({"status": result.status,
                         "trials": int(np.max(result.trials_to_learn))})
    return {"run": index, "start_shift": start_shift.tolist(),
            "goal_shift": goal_shift.tolist(), "outcomes": outcomes}


def mean_with_ci(values: Sequence[float], level: float = 0.95) -> tuple[float, float]:
    """Mean and the half-width of its ``level`` confidence interval (Student t)."""
    array = np.asarray(values, dtype=float)
    if array.size == 0:
        return float("nan"), float("nan")
    if array.size == 1:
        return float(array[0]), float("inf")
    half = stats.t.ppf(0.5 + level / 2, array.size - 1) * array.std(ddof=1) / np.sqrt(array.size)
    return float(array.mean()), float(half)


@register(
    "K-stats",
    title="Learning statistics over 100 random starts and ends: trials vs learning rate",
    source="K6, Fig. 3D",
    params=KStatsParams(),
    quick=replace(KStatsParams(), runs=10, learning_rates=[0.2, 0.8], max_trials=60),
    reported={"success": "all 100 runs", "trials_vs_mu": "fall as mu rises (95% CI)"},
)
def run(params: KStatsParams, ctx: RunContext) -> ExperimentResult:
    rates = [float(r) for r in params.learning_rates]
    workers = int(params.workers) or (os.cpu_count() or 1)
    obstacle_x = [float(x) for x in params.obstacle_x]
    tasks = [(int(params.seed), i, rates, float(params.shift_cm),
              int(params.max_trials), obstacle_x) for i in range(int(params.runs))]
    runs = map_runs(stats_run, tasks, scheduler=ctx.scheduler, workers=workers,
                    progress=ctx.progress)
    table = []
    for column, rate in enumerate(rates):
        outcomes = [r["outcomes"][column] for r in runs]
        success = [o for o in outcomes if o["status"] == "converged"]
        mean, half = mean_with_ci([o["trials"] for o in success])
        table.append({"learning_rate": rate, "successes": len(success), "runs": len(outcomes),
                      "diverged": sum(o["status"] == "diverged" for o in outcomes),
                      "mean_trials": mean, "ci95_half_width": half})
    paper = next((row for row in table if row["learning_rate"] == params.paper_learning_rate),
                 None)
    means = [row["mean_trials"] for row in table]
    halves = [row["ci95_half_width"] for row in table]
    order = np.argsort(rates)
    monotone = all(means[order[i + 1]] <= means[order[i]] + halves[order[i]] + halves[order[i + 1]]
                   for i in range(len(rates) - 1))
    checks = []
    if paper is not None:
        checks.append(Check.at_least("success rate at the paper's mu",
                                     paper["successes"] / paper["runs"], 0.98,
                                     reported="100 of 100"))
    checks += [
        Check.true("fewer trials at the highest mu than at the lowest",
                   bool(means[order[-1]] < means[order[0]]), reported="trials fall as mu rises"),
        Check.true("mean trials non-increasing in mu (within the 95% CIs)", monotone,
                   reported="Fig. 3D"),
    ]
    measured = {"table": table, "workers": workers if not ctx.scheduler else "dask",
                "runs": runs}
    notes = ("Obstacles at x = {:g} (P) and {:g} cm (Q), chosen so that P's inhibition (eta = 0 "
             "until u^A < 1e-4, ~700 samples) ends before Q starts avoiding. When the windows "
             "overlap (obstacles at 35 / 185 cm: 66 of 100 runs succeed at mu = 0.2 in our "
             "measurement), an agent re-enabled while its partner is already avoiding finds a "
             "displacement above Theta_D at once, before u^I can act, and never stops learning. "
             .format(*obstacle_x)
             + "Success: the paper's rule (no displacement, weights unchanged for 5 trials) within "
             f"{params.max_trials} trials. Trials counted up to the last one that changed a "
             "weight (the larger of the two agents).")
    return ExperimentResult(measured, checks, _figure(table), notes=notes)


def _figure(table: list[dict[str, Any]]) -> dict[str, Any]:
    fig, axes = new_figure(1, 1, height_per_row=3.0)
    ax = axes[0, 0]
    rates = [row["learning_rate"] for row in table]
    means = [row["mean_trials"] for row in table]
    halves = [row["ci95_half_width"] for row in table]
    ax.errorbar(rates, means, yerr=halves, marker="o", capsize=3)
    ax.set_xscale("log")
    ax.set_xlabel("learning rate mu")
    ax.set_ylabel("learning trials (mean, 95% CI)")
    return {"trials_vs_mu": fig}

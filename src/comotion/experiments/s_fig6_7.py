"""S-fig6-7: grounding ``fridge`` in simulated exploration of a fridge and a table (S4).

Eight objects (beer, bread, coffee, cup, dough, juice, milk, pot) are moved between random
poses in a fridge and on a table; every pickup and putdown is stored in the object-location
memory (positions in metres). All support locations are generalised by mixture reduction with
a maximum deviation M = 400 mm within a cluster, and P(fridge | cluster) is the linear opinion
pool of the members' Table I P_L(fridge | label).

Units: the paper gives M = 400 without a unit. ARMAR-III's memory works in millimetres, and 400
must be a standard deviation in mm (0.4 m): in metres it would merge the whole kitchen into one
cluster, and as a variance in mm^2 (a 20 mm deviation) it would split every shelf. Here M is
the square root of the largest eigenvalue of a cluster's covariance.

Chosen, not given (the paper only says "at random in the fridge and on the table"): the scene
(a 0.5 x 0.5 m fridge with three shelves 2.5 m from a 1.2 x 0.8 m table), 3 moves per object,
1 cm localisation noise, and the placement: beer, dough, juice and milk go to the fridge with
probability p_home = 0.8, the others with 0.2. A placement independent of the label (0.5 for
all) is run as a control: with it the two clusters cannot differ in expectation, so the
paper's contrast needs label-dependent placement. The paper reports one exploration; here the
reported probabilities are means over ``n_trials`` explorations.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from . import Check, ExperimentResult, RunContext, register
from ._params import param
from ._s_common import ExplorationParams, explore, ground_kitchen, plot_grounding


@dataclass(frozen=True)
class SFig67Params(ExplorationParams):
    """Parameters of S-fig6-7; their meaning and source are in the module docstring."""

    n_trials: int = param(20, ge=1, le=10000, unit="trials")
    p_control: float = param(0.5, ge=0.0, le=1.0, unit="1")


def _trial(params: SFig67Params, rng: np.random.Generator, p_home: float,
           method: str | None = None) -> dict[str, Any]:
    memory, _, _ = explore(params, rng, p_home)
    grounding = ground_kitchen(memory, params, method)
    fridge = grounding.cluster_of("fridge")
    table = grounding.cluster_of("table")
    return {
        "grounding": grounding,
        "n_clusters": grounding.clusters.n_components,
        "p_fridge_fridge": grounding.probability("fridge", fridge),
        "p_fridge_table": grounding.probability("fridge", table),
    }


def _summary(trials: list[dict[str, Any]]) -> dict[str, Any]:
    ff = np.array([t["p_fridge_fridge"] for t in trials])
    ft = np.array([t["p_fridge_table"] for t in trials])
    return {
        "p_fridge_given_fridge_cluster_mean": float(ff.mean()),
        "p_fridge_given_fridge_cluster_std": float(ff.std()),
        "p_fridge_given_table_cluster_mean": float(ft.mean()),
        "p_fridge_given_table_cluster_std": float(ft.std()),
        "fraction_two_clusters": float(np.mean([t["n_clusters"] == 2 for t in trials])),
        "fraction_fridge_above_table": float(np.mean(ff > ft)),
    }


REPORTED: dict[str, Any] = {"n_clusters": 2, "p_fridge_given_O1_fridge_cluster": 0.53,
                           "p_fridge_given_O2_table_cluster": 0.15}


@register(
    "S-fig6-7",
    title="Grounding 'fridge' from simulated exploration and Table I (M = 400 mm)",
    source="S4, Figs. 6-7",
    params=SFig67Params(),
    quick=replace(SFig67Params(), n_trials=4),
    reported=REPORTED,
)
def run(params: SFig67Params, ctx: RunContext) -> ExperimentResult:
    trials = []
    for i in range(params.n_trials):
        trials.append(_trial(params, ctx.rng, params.p_home))
        ctx.progress(i + 1, 2 * params.n_trials)
    control = []
    for i in range(params.n_trials):
        control.append(_trial(params, ctx.rng, params.p_control))
        ctx.progress(params.n_trials + i + 1, 2 * params.n_trials)
    first = trials[0]
    others = {m: _trial(params, np.random.default_rng(ctx.seed), params.p_home, m)
              for m in ("west", "runnalls", "williams")}
    main = _summary(trials)
    measured: dict[str, Any] = {
        **main,
        "first_trial_n_clusters": first["n_clusters"],
        "first_trial_p_fridge_given_fridge_cluster": first["p_fridge_fridge"],
        "first_trial_p_fridge_given_table_cluster": first["p_fridge_table"],
        "control_label_independent": _summary(control),
        "by_method_same_exploration": {
            m: {k: v for k, v in t.items() if k != "grounding"} for m, t in others.items()},
    }
    checks = [
        Check.at_least("fraction of explorations giving two clusters at M = 400 mm",
                       main["fraction_two_clusters"], 1.0, reported=2),
        Check.at_least("P(fridge|fridge cluster) > P(fridge|table cluster), fraction of runs",
                       main["fraction_fridge_above_table"], 1.0,
                       reported="O1 much higher than O2"),
        Check.close("mean P(fridge | O1 = fridge cluster)",
                    main["p_fridge_given_fridge_cluster_mean"],
                    REPORTED["p_fridge_given_O1_fridge_cluster"], atol=0.1),
        Check.close("mean P(fridge | O2 = table cluster)",
                    main["p_fridge_given_table_cluster_mean"],
                    REPORTED["p_fridge_given_O2_table_cluster"], atol=0.1),
    ]
    figures = {"fig7_clusters": plot_grounding(
        first["grounding"], "S-fig7: clusters at M = 400 mm (first exploration)")}
    return ExperimentResult(measured, checks, figures, notes=_notes(main, measured))


def _notes(main: dict[str, Any], measured: dict[str, Any]) -> str:
    control = measured["control_label_independent"]
    return (
        "Placement is chosen (fridge objects in the fridge with p_home, others with 1 - p_home);"
        " the paper does not give its placement, so the absolute probabilities depend on it."
        f" Measured {main['p_fridge_given_fridge_cluster_mean']:.2f} and"
        f" {main['p_fridge_given_table_cluster_mean']:.2f} against the reported 0.53 and 0.15."
        " With label-independent placement (control) both clusters pool the same labels:"
        f" {control['p_fridge_given_fridge_cluster_mean']:.2f} and"
        f" {control['p_fridge_given_table_cluster_mean']:.2f}. A fridge holding beer, dough,"
        " juice and milk equally often pools to 0.49 (mean of their Table I P_L(fridge)), so"
        " the reported 0.53 implies more beer and juice than milk and dough in the paper's"
        " fridge, and 0.15 some fridge objects left on its table."
        f" Two clusters in {100 * main['fraction_two_clusters']:.0f}% of explorations: the"
        " 1.2 m table has a 0.35 m deviation under uniform placement, so when its sampled"
        " spread exceeds M = 0.4 m no merge of its two halves is admissible and it stays split."
    )

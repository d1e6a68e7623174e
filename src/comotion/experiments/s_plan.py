"""S-plan: ground ``fridge`` and ``table``, plan with pyperplan, and put the milk away (S4).

After the simulated exploration of S-fig6-7, the milk is left on the table and every object is
looked at once. The central executive turns this into a PDDL world state: each object is at
the grounded location whose cluster is most responsible for its observed position. The goal
``(at milk fridge)`` is planned with a real planner (unified-planning, pyperplan engine) in the
kitchen domain (pickup/putdown ?x ?location ?hand); each ``putdown`` is parameterised with a
position drawn from the explored locations of the grounded cluster, and executed
kinematically (the object goes where the hand puts it). Success is checked in the scene: the
milk must end on a fridge shelf (within 5 cm), and re-observed it must be ``at milk fridge``.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..spatial import KITCHEN_REGIONS, parameterise, plan, world_state
from . import Check, ExperimentResult, RunContext, register
from ._params import param
from ._s_common import ExplorationParams, explore, ground_kitchen


@dataclass(frozen=True)
class SPlanParams(ExplorationParams):
    """Parameters of S-plan; their meaning and source are in the module docstring."""

    n_trials: int = param(10, ge=1, le=10000, unit="trials")
    goal_object: str = "milk"


def _observed(position: np.ndarray, noise: float, rng: np.random.Generator) -> np.ndarray:
    return position + noise * rng.standard_normal(3)


def _episode(params: SPlanParams, rng: np.random.Generator) -> dict[str, Any]:
    memory, _, final = explore(params, rng)
    grounding = ground_kitchen(memory, params)
    scene = dict(final)
    goal = params.goal_object
    scene[goal] = KITCHEN_REGIONS["table"].sample(rng)  # the milk was left on the table
    noise = params.noise_m
    located = {o: grounding.locate(_observed(p, noise, rng)) for o, p in scene.items()}
    facts = {o: loc for o, loc in located.items() if loc is not None}
    problem = world_state(facts, list(grounding.constants), [(goal, "fridge")])
    steps = plan(problem)
    for step in steps:
        action = parameterise(step, grounding, rng)
        if action.position is not None:
            scene[step.parameters[0]] = action.position
    return {
        "plan": [f"{s.action} {' '.join(s.parameters)}" for s in steps],
        "milk_start": located[goal],
        "milk_final_position_m": scene[goal].tolist(),
        "milk_on_fridge_shelf": KITCHEN_REGIONS["fridge"].contains(scene[goal]),
        "milk_reobserved_at": grounding.locate(_observed(scene[goal], noise, rng)),
        "state_facts": len(facts),
        "problem": problem,
    }


@register(
    "S-plan",
    title="Grounded symbols in a PDDL plan: put the milk into the fridge",
    source="S4 (grounded constants in planning: at ?x fridge, putdown ?x fridge ?z)",
    params=SPlanParams(),
    quick=replace(SPlanParams(), n_trials=2),
    reported={"goal": "(at milk fridge)", "putdown parameterised from the fridge cluster": True},
)
def run(params: SPlanParams, ctx: RunContext) -> ExperimentResult:
    episodes = []
    for i in range(params.n_trials):
        episodes.append(_episode(params, ctx.rng))
        ctx.progress(i + 1, params.n_trials)
    first = episodes[0]
    on_shelf = float(np.mean([e["milk_on_fridge_shelf"] for e in episodes]))
    reobserved = float(np.mean([e["milk_reobserved_at"] == "fridge" for e in episodes]))
    starts = float(np.mean([e["milk_start"] == "table" for e in episodes]))
    plans_ok = all(e["plan"][-1].startswith("putdown milk fridge") for e in episodes)
    measured = {
        "first_plan": first["plan"],
        "first_problem_pddl": first["problem"],
        "first_milk_final_position_m": first["milk_final_position_m"],
        "fraction_milk_located_on_table_before": starts,
        "fraction_milk_on_fridge_shelf_after": on_shelf,
        "fraction_reobserved_at_fridge": reobserved,
        "plan_lengths": [len(e["plan"]) for e in episodes],
    }
    checks = [
        Check.at_least("milk is grounded at the table before planning (fraction)", starts, 1.0,
                       reported="(at milk table)"),
        Check.true("every plan ends with putdown milk fridge <hand>", plans_ok,
                   reported="putdown ?x fridge ?z"),
        Check.at_least("milk ends on a fridge shelf after execution (fraction)", on_shelf, 1.0,
                       reported=True),
        Check.at_least("re-observed milk is at fridge (fraction)", reobserved, 1.0,
                       reported="(at milk fridge)"),
    ]
    return ExperimentResult(measured, checks, notes=(
        "The paper describes this use of grounded constants but reports no numbers; the checks"
        " are the task's own success criteria in the simulated scene."))

"""The kitchen's symbolic side: its PDDL domain, ontology, action table, failure kinds, and the
executive set up with them."""

from __future__ import annotations

from collections.abc import Sequence
from functools import cache
from importlib import resources
from typing import Any

from ...spatial import CommonSense, ObjectLocationMemory, Ontology
from ...task import ActionSpec, ActionTable, Executive, Skill, TaskDomain

__all__ = ["FAILURES", "GOAL", "kitchen_action_table", "kitchen_domain", "kitchen_executive",
           "kitchen_ontology", "kitchen_task_domain"]

GOAL = "(and (at milk fridge) (has partner tray))"
"""The kitchen episode's goal: the milk in the fridge, the tray handed to the person."""

FAILURES = ("object_not_found", "grasp_missed", "force_limit", "command_refused",
            "learner_diverged", "misplaced")
"""The kitchen's failure kinds besides the standard ones: the object is not where it was seen,
the grasp missed, the carry's peak wrist force exceeded the force limit, the plant refused a
command (out of reach, a safety limit), the carry learner's weights diverged, and (an episode's
verdict) the executive reached its goal but the true world disagrees."""


def kitchen_task_domain() -> str:
    """The PDDL kitchen task domain (pickup, putdown, handover) shipped with the kitchen."""
    return resources.files("comotion.tasks.kitchen").joinpath(
        "data/kitchen_task.pddl").read_text()


@cache
def kitchen_domain() -> TaskDomain:
    """The kitchen task domain, parsed (once)."""
    return TaskDomain.parse(kitchen_task_domain())


def kitchen_ontology() -> Ontology:
    """The kitchen ontology of :mod:`comotion.spatial` with the tray as kitchenware."""
    children = dict(Ontology.kitchen().children)
    children["kitchenware"] = (*children["kitchenware"], "tray")
    return Ontology(children, "kitchen")


def kitchen_action_table(pickup: Skill, putdown: Skill, handover: Skill) -> ActionTable:
    """The table of the kitchen task domain (:func:`kitchen_task_domain`)."""
    return ActionTable({
        "pickup": ActionSpec(pickup, ("item", "location", "hand")),
        "putdown": ActionSpec(putdown, ("item", "location", "hand")),
        "handover": ActionSpec(handover, ("item", "hand", "person")),
    })


def kitchen_executive(actions: ActionTable, memory: ObjectLocationMemory,
                      common_sense: CommonSense, symbols: Sequence[str] = ("fridge", "table"),
                      *, hands: Sequence[str] = ("left", "right"),
                      persons: Sequence[str] = ("partner",), **options: Any) -> Executive:
    """An :class:`~comotion.task.Executive` on the kitchen domain: ``hands`` and ``persons``
    are its constants, every hand is free when an episode starts, and its skills may report
    :data:`FAILURES`; ``options`` are the executive's other keywords (``max_replans`` ...)."""
    hands = tuple(hands)
    return Executive(actions, memory, common_sense, symbols,
                     domain=options.pop("domain", kitchen_domain()),
                     constants={"hand": hands, "person": tuple(persons)},
                     initial_facts=[("free", h) for h in hands if isinstance(h, str)],
                     failures=FAILURES, **options)

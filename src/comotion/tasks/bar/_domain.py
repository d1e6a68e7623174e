"""The bar task's symbolic side: its PDDL domain, ontology, common sense, action table, failure
kinds, and the executive set up with them."""

from __future__ import annotations

from collections.abc import Sequence
from functools import cache
from importlib import resources
from typing import Any

import numpy as np

from ...spatial import CommonSense, ObjectLocationMemory, Ontology
from ...task import ActionSpec, ActionTable, Executive, Skill, TaskDomain

__all__ = ["FAILURES", "GOAL", "LOCATIONS", "MAX_DEVIATION", "OBJECTS", "bar_action_table",
           "bar_common_sense", "bar_domain", "bar_executive", "bar_ontology", "bar_task_domain"]

GOAL = "(at bar fixture)"
"""The episode's goal: the bar released with its end in the fixture (only an inserted bar can
be released there)."""

OBJECTS = ("bar", "tube", "rail")
"""The workshop's long parts: the bar the task moves, and a tube and a rail that live on the
stands (explored there, never moved by the task)."""

LOCATIONS = ("stands", "fixture")
"""The task's location symbols."""

MAX_DEVIATION = 0.08
"""Cluster deviation of the grounding, m: larger than the spread of the bar's placements at
either location (a few cm), smaller than the 0.25 m between them."""

FAILURES = ("grasp_missed", "collision", "jammed", "dropped", "command_refused", "misplaced")
"""The bar task's failure kinds besides the standard ones: a grasp the plant refused (the tool
too far from the grasp point), the bar touched the post or the fixture's outside during the
carry, the insertion jammed (axial force beyond the limit, or no progress), the bar is not held
any more or did not stay in the socket after the release, the plant refused a command (out of
reach, a safety limit), and (an episode's verdict) the executive reached its goal but the bar's
true end is not in the socket."""

# P_L(location | object): where a workshop's long parts are found. Chosen, not counted: a bar
# spends more of its life mounted in a fixture than waiting on stands; tubes and rails are stock
# kept on stands.
_P_L = np.array([[0.3, 0.7], [0.9, 0.1], [0.85, 0.15]])


def bar_task_domain() -> str:
    """The PDDL domain (pickup-bar, carry-bar, insert-bar, release-bar) of the bar task."""
    return resources.files("comotion.tasks.bar").joinpath("data/bar_task.pddl").read_text()


@cache
def bar_domain() -> TaskDomain:
    """The bar task's domain, parsed (once)."""
    return TaskDomain.parse(bar_task_domain())


def bar_ontology() -> Ontology:
    """The workshop ontology: the long parts are stock."""
    return Ontology({"object": ["stock"], "stock": list(OBJECTS)}, "workshop")


def bar_common_sense() -> CommonSense:
    """The workshop's common sense over :data:`OBJECTS` and :data:`LOCATIONS`."""
    return CommonSense(OBJECTS, LOCATIONS, _P_L.copy(), {"rack": "stands", "socket": "fixture"},
                       "a workshop's habits (chosen)")


def bar_action_table(pickup: Skill, carry: Skill, insert: Skill, release: Skill) -> ActionTable:
    """The table of the bar domain (:func:`bar_task_domain`)."""
    return ActionTable({
        "pickup-bar": ActionSpec(pickup, ("item", "location", "arms")),
        "carry-bar": ActionSpec(carry, ("item", "location", "location", "arms")),
        "insert-bar": ActionSpec(insert, ("item", "location", "arms")),
        "release-bar": ActionSpec(release, ("item", "location", "arms")),
    })


def bar_executive(actions: ActionTable, memory: ObjectLocationMemory,
                  common_sense: CommonSense, *, arms: Sequence[str] = ("pair",),
                  **options: Any) -> Executive:
    """An :class:`~comotion.task.Executive` on the bar domain: ``arms`` are its constants (the
    two arms act as one), free when an episode starts; its skills may report
    :data:`FAILURES`; ``options`` are the executive's other keywords (``max_replans`` ...).

    The grounding's cluster deviation is :data:`MAX_DEVIATION`: the stands and the fixture are
    a bench apart, not a kitchen's fridge and table (the executive's 0.4 m merges them)."""
    arms = tuple(arms)
    options.setdefault("max_deviation", MAX_DEVIATION)
    return Executive(actions, memory, common_sense, LOCATIONS, domain=bar_domain(),
                     constants={"arms": arms}, initial_facts=[("free", a) for a in arms],
                     failures=FAILURES, **options)

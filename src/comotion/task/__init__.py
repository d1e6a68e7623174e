"""The central executive: goals grounded, planned and executed as skills.

The executive links the task-planning level to the sensorimotor level (the CEA of the
grounding paper, Fig. 2.1): it grounds planning constants in the object-location memory and
common sense (:mod:`comotion.spatial`), plans with unified-planning/pyperplan, instantiates
each plan step as a skill call with grounded parameters, monitors the outcome, updates the
memory and re-plans.

Example, with skills ``pickup``, ``putdown`` and ``handover`` (``SkillCall -> StepOutcome``)::

    executive = Executive(ActionTable.kitchen(pickup, putdown, handover), memory,
                          CommonSense.table_i(), ("fridge", "table"))
    result = executive.run("put the drink in the fridge", sightings, np.random.default_rng(0))
    result.status, result.plan, result.replans, result.log

A new action needs a PDDL action in the domain text and one table entry,
``table.with_action("wipe", wipe, ("location", "hand"))``; the executive is unchanged.
"""

from ._actions import BINDINGS, ActionSpec, ActionTable, Skill
from ._domain import DomainAction, Fact, TaskDomain, check_pddl_name, kitchen_task_domain
from ._executive import (
    DEFAULT_MAX_REPLANS,
    STATUSES,
    EpisodeResult,
    Executive,
    StepRecord,
)
from ._goals import parse_goal
from ._outcomes import FAILURES, GroundedConstant, Sighting, SkillCall, StepOutcome

__all__ = [
    "BINDINGS",
    "DEFAULT_MAX_REPLANS",
    "FAILURES",
    "STATUSES",
    "ActionSpec",
    "ActionTable",
    "DomainAction",
    "EpisodeResult",
    "Executive",
    "Fact",
    "GroundedConstant",
    "Sighting",
    "Skill",
    "SkillCall",
    "StepOutcome",
    "StepRecord",
    "TaskDomain",
    "check_pddl_name",
    "kitchen_task_domain",
    "parse_goal",
]

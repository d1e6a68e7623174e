"""The central executive: goals grounded, planned and executed as skills; tasks as packages.

The executive links the task-planning level to the sensorimotor level (the CEA of the
grounding paper, Fig. 2.1): it grounds planning constants in the object-location memory and
common sense (:mod:`comotion.spatial`), plans with unified-planning/pyperplan, instantiates
each plan step as a skill call with grounded parameters, monitors the outcome, updates the
memory and re-plans. It knows no domain: a task declares its domain, the constants of its
binding kinds, the initial facts and its failure kinds.

Example, with skills ``pickup`` and ``putdown`` (``SkillCall -> StepOutcome``)::

    executive = Executive(table, memory, common_sense, ("shelf", "bench"), domain=pddl,
                          constants={"hand": ("gripper",)},
                          initial_facts=[("free", "gripper")], failures=("grasp_missed",))
    result = executive.run("put the bolt on the shelf", sightings, np.random.default_rng(0))
    result.status, result.plan, result.replans, result.log

A new action needs a PDDL action in the domain text and one table entry,
``table.with_action("wipe", wipe, ("location", "hand"))``; the executive is unchanged.

A task is a :class:`Task` registered under the entry-point group ``comotion.tasks``
(:func:`available_tasks`, :func:`load_task`); the built-in kitchen is
:mod:`comotion.tasks.kitchen`.
"""

from ._actions import GROUNDED_BINDINGS, ActionSpec, ActionTable, Skill
from ._domain import DomainAction, Fact, TaskDomain, check_pddl_name
from ._executive import (
    DEFAULT_MAX_REPLANS,
    STATUSES,
    EpisodeResult,
    Executive,
    StepRecord,
)
from ._goals import parse_goal
from ._outcomes import STANDARD_FAILURES, GroundedConstant, Sighting, SkillCall, StepOutcome
from ._tasks import (
    ENTRY_POINT_GROUP,
    Task,
    TaskEpisode,
    available_tasks,
    episode_failure,
    load_task,
)

__all__ = [
    "DEFAULT_MAX_REPLANS",
    "ENTRY_POINT_GROUP",
    "GROUNDED_BINDINGS",
    "STANDARD_FAILURES",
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
    "Task",
    "TaskDomain",
    "TaskEpisode",
    "available_tasks",
    "check_pddl_name",
    "episode_failure",
    "load_task",
    "parse_goal",
]

"""The bar insertion task: its scene, domain, ontology, skills and carry learner.

Two arms pick a 1 m bar off two stands, carry it over a post and insert its right end into a
fixture's socket (2.5 mm clearance), then let go (``(at bar fixture)``): sightings fill the
object-location memory that grounds ``stands`` and ``fixture``; the executive of
:mod:`comotion.task` plans and commands the task's skills (run-time grasps of the MuJoCo scene
``bar``, a carry whose lift over the post is a via-point DMP and whose coupling along the bar
G's ILC learns across episodes (:class:`BarCarry`), a compliant, force-guided insertion
(:func:`insert`), a release after which the bar rests by physics). What each episode does and
every chosen number is in :class:`BarEpisodes`' module.

``TASK`` is the :class:`comotion.task.Task` registered as the entry point ``bar``:
``comotion task run bar --episodes 3``; ``comotion reproduce X-bar`` measures it.
"""

from ._carry import BarCarry, internal_force
from ._domain import (
    FAILURES,
    GOAL,
    LOCATIONS,
    OBJECTS,
    bar_action_table,
    bar_common_sense,
    bar_domain,
    bar_executive,
    bar_ontology,
    bar_task_domain,
)
from ._insert import InsertionGains, InsertionLog, insert
from ._task import TASK, BarTask, bar_media, run_episodes
from ._world import (
    BAR_REST,
    FRAME_PERIODS,
    GRASPS,
    MOUTH,
    SCENE,
    BarConfig,
    BarEpisode,
    BarEpisodes,
    restore,
)

__all__ = [
    "BAR_REST",
    "FAILURES",
    "FRAME_PERIODS",
    "GOAL",
    "GRASPS",
    "LOCATIONS",
    "MOUTH",
    "OBJECTS",
    "SCENE",
    "TASK",
    "BarCarry",
    "BarConfig",
    "BarEpisode",
    "BarEpisodes",
    "BarTask",
    "InsertionGains",
    "InsertionLog",
    "bar_action_table",
    "bar_common_sense",
    "bar_domain",
    "bar_executive",
    "bar_media",
    "bar_ontology",
    "bar_task_domain",
    "insert",
    "internal_force",
    "restore",
    "run_episodes",
]

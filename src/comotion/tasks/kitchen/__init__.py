"""The cooperative kitchen task: its world, scene, domain, ontology, skills and carry learners.

The robot puts the milk the person left on the table into the fridge and carries the tray with
the person (``(and (at milk fridge) (has partner tray))``): stereo sightings of a head-eye
model fill the object-location memory that grounds ``fridge`` and ``table``; the executive of
:mod:`comotion.task` plans and commands the kitchen's skills (gaze-guided grasps judged on the
true hand-object error, a putdown at a target drawn from the grounded cluster, both by physics in
the MuJoCo scene ``kitchen-hand`` (:class:`KitchenHand`), the tray carried
in the MuJoCo scene ``kitchen`` with the simulated person by cooperative DMPs whose coupling G's
ILC or K's Hebbian rule learns across episodes). What each episode does and every chosen number
is in :class:`KitchenEpisodes`' module; the carry learners are :class:`ILCCarry` and
:class:`HebbianCarry` behind :class:`CarryLearner`, driven by :func:`run_carry`.

``TASK`` is the :class:`comotion.task.Task` registered as the entry point ``kitchen``:
``comotion task run kitchen --episodes 3``; ``comotion reproduce X-kitchen`` measures it.
"""

from ._carry import CarryGains, CarryLearner, CarryPath, HebbianCarry, ILCCarry, arm_view, run_carry
from ._domain import (
    FAILURES,
    GOAL,
    kitchen_action_table,
    kitchen_domain,
    kitchen_executive,
    kitchen_ontology,
    kitchen_task_domain,
)
from ._hand import HAND_SCENE, KitchenHand, PickResult
from ._task import MOVED_EPISODE, TASK, KitchenTask, episodes_of, kitchen_media, run_episodes
from ._world import (
    CARRY_LEARNERS,
    HANDLES,
    KITCHEN_REGIONS,
    NECK,
    SCENE,
    KitchenConfig,
    KitchenEpisode,
    KitchenEpisodes,
    uniform_common_sense,
)

__all__ = [
    "CARRY_LEARNERS",
    "FAILURES",
    "GOAL",
    "HANDLES",
    "HAND_SCENE",
    "KITCHEN_REGIONS",
    "MOVED_EPISODE",
    "NECK",
    "SCENE",
    "TASK",
    "CarryGains",
    "CarryLearner",
    "CarryPath",
    "HebbianCarry",
    "ILCCarry",
    "KitchenConfig",
    "KitchenEpisode",
    "KitchenEpisodes",
    "KitchenHand",
    "KitchenTask",
    "PickResult",
    "arm_view",
    "episodes_of",
    "kitchen_action_table",
    "kitchen_domain",
    "kitchen_executive",
    "kitchen_media",
    "kitchen_ontology",
    "kitchen_task_domain",
    "run_carry",
    "run_episodes",
    "uniform_common_sense",
]

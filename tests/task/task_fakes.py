"""A fake kitchen for the executive: a true scene, fake skills acting on it, a filled memory."""

from __future__ import annotations

import numpy as np

from comotion.spatial import ObjectLocationMemory
from comotion.task import ActionTable, Sighting, SkillCall, StepOutcome
from comotion.tasks.kitchen import kitchen_action_table

COV = 1e-4 * np.eye(3)  # 1 cm localisation noise
FRIDGE = np.array([2.45, 0.0, 0.85])
TABLE = np.array([0.0, 0.0, 0.75])
COUNTER = np.array([0.0, 2.0, 0.9])  # explored (a knife); Table I's knife is on a table
AWAY = np.array([0.0, -2.0, 0.9])  # never explored: no cluster, no symbol
FRIDGE_OBJECTS = ("beer", "dough", "juice", "milk")
TABLE_OBJECTS = ("bread", "coffee", "cup", "pot")
REACH_M = 0.05  # a grasp at the commanded position finds the object within this distance


def explored_memory(seed: int = 0) -> ObjectLocationMemory:
    """Pickups and putdowns of each object around its home (fridge, table; knife: counter)."""
    rng = np.random.default_rng(seed)
    memory = ObjectLocationMemory()
    homes = [(o, FRIDGE) for o in FRIDGE_OBJECTS] + [(o, TABLE) for o in TABLE_OBJECTS]
    homes += [("knife", COUNTER)]
    for label, home in homes:
        for action in ("pickup", "putdown", "putdown"):
            offset = rng.uniform([-0.2, -0.2, 0.0], [0.2, 0.2, 0.0])
            memory.observe(label, action, home + offset, COV)
    return memory


def inside(position: np.ndarray, centre: np.ndarray, half_width: float = 0.3) -> bool:
    return bool(np.all(np.abs(np.asarray(position) - centre) <= half_width))


class FakeKitchen:
    """The true scene; its skills move objects kinematically and record every call.

    ``grasp_misses`` and ``force_trips`` make that many of the next grasps / putdowns fail.
    """

    def __init__(self, positions: dict[str, np.ndarray]) -> None:
        self.world = {label: np.asarray(p, dtype=float) for label, p in positions.items()}
        self.held: dict[str, str] = {}
        self.given: dict[str, list[str]] = {}
        self.calls: list[SkillCall] = []
        self.grasp_misses = 0
        self.force_trips = 0

    def seen(self) -> list[Sighting]:
        return [Sighting(label, p, COV) for label, p in self.world.items()]

    def table(self) -> ActionTable:
        return kitchen_action_table(self.pickup, self.putdown, self.handover)

    def pickup(self, call: SkillCall) -> StepOutcome:
        self.calls.append(call)
        item, hand = call.parameter("item"), call.parameter("hand")
        true = self.world[item.name]
        seen = (Sighting(item.name, true, COV),)
        if np.linalg.norm(item.position - true) > REACH_M:
            return StepOutcome("object_not_found", seen, "nothing at the commanded position")
        if self.grasp_misses:
            self.grasp_misses -= 1
            return StepOutcome("grasp_missed", seen)
        assert hand.name not in self.held, "commanded a grasp with a full hand"
        del self.world[item.name]
        self.held[hand.name] = item.name
        return StepOutcome(sightings=seen)

    def putdown(self, call: SkillCall) -> StepOutcome:
        self.calls.append(call)
        item, place, hand = (call.parameter(k) for k in ("item", "location", "hand"))
        assert self.held.get(hand.name) == item.name, "commanded a putdown of an object not held"
        if self.force_trips:
            self.force_trips -= 1
            return StepOutcome("force_limit", message="contact force above the limit")
        del self.held[hand.name]
        self.world[item.name] = place.position
        return StepOutcome(sightings=(Sighting(item.name, place.position, COV),))

    def handover(self, call: SkillCall) -> StepOutcome:
        self.calls.append(call)
        item, hand, person = (call.parameter(k) for k in ("item", "hand", "person"))
        assert self.held.pop(hand.name) == item.name, "handed over an object not held"
        self.given.setdefault(person.name, []).append(item.name)
        return StepOutcome()



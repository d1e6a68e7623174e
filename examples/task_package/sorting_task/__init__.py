"""Sorting fasteners: a comotion task that lives in its own package.

A workshop bench (x 0-0.6 m, y -0.3-0.3 m, top at 0.80 m) and a bin beyond it (x 1.4-1.6 m,
y -0.15-0.15 m, floor at 0.60 m). The robot has one gripper and one skill, ``transfer``: it
moves an object from where it was seen to a target drawn from the grounded location. Sightings
carry 1 cm of noise; the gripper finds nothing when the object is more than 5 cm from where it
was seen, and slips with probability ``slip_probability``, dropping the object back onto the
bench. Exploration before the first episode moves every object about its usual place (the
memory merges nearby observations of one label, so an object explored at both places would give
both clusters the same mix of labels, which common sense cannot tell apart); the memory grounds
``bench`` and ``bin`` from it with the task's common sense (fasteners in the bin, tools on the
bench).

Each episode lays every object on the bench, glances at them and runs the goal (default: the
fasteners into the bin); an episode succeeds when the goal holds of the true positions.
"""

from __future__ import annotations

import io
from collections.abc import Iterator, Mapping, Sequence
from types import MappingProxyType
from typing import Any

import numpy as np

from comotion.spatial import CommonSense, ObjectLocationMemory, Ontology, Region
from comotion.task import (
    ActionSpec,
    ActionTable,
    Executive,
    Sighting,
    SkillCall,
    StepOutcome,
    Task,
    TaskDomain,
    TaskEpisode,
    episode_failure,
)

__all__ = ["TASK", "SortingTask"]

DOMAIN = """
(define (domain sorting)
  (:requirements :strips :typing)
  (:types item location)
  (:predicates (at ?x - item ?y - location) (gripper-empty))
  (:action transfer
    :parameters (?x - item ?from - location ?to - location)
    :precondition (and (at ?x ?from) (gripper-empty))
    :effect (and (not (at ?x ?from)) (at ?x ?to))))
"""
REGIONS = {"bench": Region((0.0, 0.6), (-0.3, 0.3), (0.80,)),
           "bin": Region((1.4, 1.6), (-0.15, 0.15), (0.60,))}
HOMES = {"bolt": "bin", "nut": "bin", "screw": "bin", "wrench": "bench"}
COV = 1e-4 * np.eye(3)  # 1 cm sighting noise, m^2
REACH = 0.05  # m
EXPLORATION_MOVES = 12  # per object: fewer leave the bench cluster short of the bench's corners


class SortingWorld:
    """The true positions, the memory, the executive and the ``transfer`` skill."""

    def __init__(self, task: SortingTask, rng: np.random.Generator, slip: float) -> None:
        self.rng, self.slip = rng, slip
        self.world = {label: REGIONS[home].sample(rng) for label, home in HOMES.items()}
        self.memory = ObjectLocationMemory(ontology=task.ontology())
        for label, home in HOMES.items():  # explore: each object moved about its place
            for _ in range(EXPLORATION_MOVES):
                self.world[label] = REGIONS[home].sample(rng)
                for action in ("pickup", "putdown"):
                    self.memory.observe(label, action, self.sight(label).mean, COV)
        table = ActionTable({"transfer": ActionSpec(self.transfer,
                                                    ("item", "location", "location"))})
        self.executive = Executive(table, self.memory, task.common_sense(), task.locations,
                                   domain=task.domain(), initial_facts=task.initial_facts(),
                                   failures=task.failures)

    def sight(self, label: str) -> Sighting:
        return Sighting(label, self.world[label] + self.rng.normal(0.0, 0.01, 3), COV)

    def transfer(self, call: SkillCall) -> StepOutcome:
        item, target = call.parameter("item"), call.parameter("location", 1)
        if np.linalg.norm(item.position - self.world[item.name]) > REACH:
            return StepOutcome("object_not_found", (self.sight(item.name),), "looked again")
        if self.rng.random() < self.slip:
            self.world[item.name] = REGIONS["bench"].sample(self.rng)
            return StepOutcome("slipped", (self.sight(item.name),), "dropped on the bench")
        region = REGIONS[target.name]  # it comes to rest on the location's support surface
        self.world[item.name] = np.array([np.clip(target.position[0], *region.x),
                                          np.clip(target.position[1], *region.y),
                                          region.heights[0]])
        return StepOutcome(None, (self.sight(item.name),))

    def episode(self, goal: str) -> tuple[Any, bool, dict[str, Any]]:
        for label in HOMES:
            self.world[label] = REGIONS["bench"].sample(self.rng)
        start = {label: p.copy() for label, p in self.world.items()}
        seen = [self.sight(label) for label in sorted(self.world)]
        result = self.executive.run(goal, seen, self.rng)
        truly = all(REGIONS[f[2]].contains(self.world[f[1]]) for f in result.goal if f[0] == "at")
        end = {label: p.copy() for label, p in self.world.items()}
        return result, result.status == "success" and truly, {"start": start, "end": end}


class SortingTask(Task):
    """Sort fasteners into the bin with one gripper (an external task package)."""

    name = "sorting"
    description = "fasteners sorted from a bench into a bin by one gripper whose grasps slip"
    objects = tuple(HOMES)
    locations = tuple(REGIONS)
    failures = ("object_not_found", "slipped", "misplaced")
    default_goal = "put the fasteners in the bin"
    options = MappingProxyType({"slip_probability": 0.2})

    def domain(self) -> TaskDomain:
        return TaskDomain.parse(DOMAIN)

    def ontology(self) -> Ontology:
        return Ontology({"object": ["fastener", "tool"], "fastener": ["bolt", "nut", "screw"],
                         "tool": ["wrench"]}, "workshop")

    def common_sense(self) -> CommonSense:
        p_l = np.array([[0.1, 0.9] if HOMES[o] == "bin" else [0.8, 0.2] for o in HOMES])
        return CommonSense(tuple(HOMES), self.locations, p_l, {}, "the workshop's rules")

    def initial_facts(self) -> tuple[tuple[str, ...], ...]:
        return (("gripper-empty",),)

    def episodes(self, n: int, seed: int, *, goal: str | None = None,
                 options: Mapping[str, Any] | None = None) -> Iterator[TaskEpisode]:
        values = {**self.options, **(options or {})}
        world = SortingWorld(self, np.random.default_rng(seed), values["slip_probability"])
        for _ in range(n):
            result, success, poses = world.episode(goal or self.default_goal)
            failure = None if success else (
                "misplaced" if result.status == "success" else episode_failure(result))
            slips = sum(r.outcome.failure == "slipped" for r in result.steps)
            yield TaskEpisode(result, success, failure, f"{slips} slip(s)",
                              {"slips": slips, "end_positions_m": poses["end"]}, poses)

    def media(self, episodes: Sequence[TaskEpisode], seed: int, *,
              options: Mapping[str, Any] | None = None) -> dict[str, bytes]:
        """A top view (PNG) of the first and last episode: where each object started and ended."""
        shown = {1: episodes[0], len(episodes): episodes[-1]}
        return {f"episode_{i}.png": _top_view(e.record, i) for i, e in shown.items()}


def _top_view(poses: Mapping[str, Mapping[str, np.ndarray]], number: int) -> bytes:
    from matplotlib.figure import Figure

    figure = Figure(figsize=(4, 3))
    ax = figure.subplots()
    for name, region in REGIONS.items():
        ax.fill_between(region.x, *region.y, alpha=0.2, label=name)
    for label in HOMES:
        (x0, y0), (x1, y1) = poses["start"][label][:2], poses["end"][label][:2]
        ax.annotate("", (x1, y1), (x0, y0), arrowprops={"arrowstyle": "->"})
        ax.text(x1, y1, label, fontsize=7)
    ax.set(xlabel="x [m]", ylabel="y [m]", title=f"episode {number}", aspect="equal")
    ax.legend(fontsize=7)
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=80)
    return buffer.getvalue()


TASK = SortingTask()
"""The entry point ``sorting`` of the group ``comotion.tasks``."""

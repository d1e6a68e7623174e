"""The kitchen as a :class:`comotion.task.Task`: seeded episodes, their media, the entry point."""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
from dataclasses import fields
from types import MappingProxyType
from typing import Any

import numpy as np

from ...sim.mujoco import MujocoPlant
from ...spatial import Ontology
from ...task import Task, TaskDomain, TaskEpisode, episode_failure
from ...validation import check_int
from ._domain import FAILURES, GOAL, kitchen_domain, kitchen_ontology
from ._world import EXPLORED, KITCHEN_REGIONS, SCENE, KitchenConfig, KitchenEpisode, KitchenEpisodes

__all__ = ["MOVED_EPISODE", "TASK", "KitchenTask", "episodes_of", "kitchen_media",
           "run_episodes"]

MOVED_EPISODE = 2
"""The person always moves the milk after the robot's glance in this episode (1-based)."""


def episodes_of(runner: KitchenEpisodes, n: int, goal: str | None = None
                ) -> Iterator[KitchenEpisode]:
    """``n`` episodes of ``runner`` (the person moves the milk in :data:`MOVED_EPISODE`)."""
    for i in range(check_int("n", n, minimum=1)):
        yield runner.run_episode(move_milk=True if i + 1 == MOVED_EPISODE else None, goal=goal)


def seeded_runner(config: KitchenConfig, seed: int) -> KitchenEpisodes:
    """The kitchen of ``seed`` in-process: one generator for the person and the episodes."""
    rng = np.random.default_rng(seed)
    person = KitchenEpisodes.make_person(config, rng)
    return KitchenEpisodes(config, rng, plant=MujocoPlant(SCENE, person=person), person=person)


def run_episodes(config: KitchenConfig, n: int, seed: int, *,
                 goal: str | None = None) -> list[KitchenEpisode]:
    """``n`` seeded kitchen episodes in-process (the person moves the milk in episode 2)."""
    return list(episodes_of(seeded_runner(config, seed), n, goal))


def kitchen_media(episodes: Sequence[KitchenEpisode], config: KitchenConfig, seed: int
                  ) -> dict[str, bytes]:
    """Key frames of the first and last episode's carry and a video of the last (GL only;
    none when no carry ran). The replay's person follows the episodes' path with a new draw
    of their deviation."""
    from ...render import Camera, gl_available, render_epochs

    carried = [(i + 1, e.carry_commands) for i, e in enumerate(episodes)
               if e.carry_commands is not None]
    if not gl_available() or not carried:
        return {}
    shown = [carried[0], carried[-1]] if len(carried) > 1 else carried
    rng = np.random.default_rng(seed)

    def plant() -> MujocoPlant:
        return MujocoPlant(SCENE, person=KitchenEpisodes.make_person(config, rng))

    return render_epochs(plant, [c for _, c in shown],
                         labels=[f"episode {i}" for i, _ in shown],
                         camera=Camera((1.0, -0.35, 0.85), 2.8, -50.0, -28.0))


_OPTIONS = ("carry_learner", "carry_s", "move_probability")


class KitchenTask(Task):
    """The cooperative kitchen: the milk into the fridge, the tray carried with the person."""

    name = "kitchen"
    description = ("milk into the fridge and a tray carried with a simulated person"
                   " (stereo gaze, grounding, MuJoCo carry learned by ILC or Hebbian)")
    objects = (*EXPLORED, "tray")
    locations = tuple(KITCHEN_REGIONS)
    failures = FAILURES
    default_goal = GOAL
    options = MappingProxyType({f.name: f.default for f in fields(KitchenConfig)
                                if f.name in _OPTIONS})

    def domain(self) -> TaskDomain:
        return kitchen_domain()

    def ontology(self) -> Ontology:
        return kitchen_ontology()

    def initial_facts(self) -> tuple[tuple[str, ...], ...]:
        return (("free", "arms"),)

    def configure(self, options: Mapping[str, str]) -> dict[str, Any]:
        values = super().configure(options)
        self.config(values)  # every value checked before an episode runs
        return values

    def config(self, options: Mapping[str, Any] | None) -> KitchenConfig:
        """The :class:`KitchenConfig` of the task's ``options`` (defaults for the others)."""
        return KitchenConfig(**{**self.options, **(options or {})})

    def episodes(self, n: int, seed: int, *, goal: str | None = None,
                 options: Mapping[str, Any] | None = None) -> Iterator[TaskEpisode]:
        config = self.config(options)
        for episode in episodes_of(seeded_runner(config, seed), n, goal):
            yield _task_episode(episode)

    def media(self, episodes: Sequence[TaskEpisode], seed: int, *,
              options: Mapping[str, Any] | None = None) -> dict[str, bytes]:
        return kitchen_media([e.record for e in episodes], self.config(options), seed)


def _task_episode(episode: KitchenEpisode) -> TaskEpisode:
    result = episode.result
    failure = None if episode.success else (
        "misplaced" if result.status == "success" else episode_failure(result))
    summary = (f"head movements {episode.head_movements}, RMS force {episode.wrench_rms:.2f} N,"
               f" peak {episode.wrench_peak:.2f} N"
               + (", the person moved the milk" if episode.person_moved else ""))
    values = {
        "person_moved": episode.person_moved,
        "head_movements": episode.head_movements,
        "grasp_errors_m": list(episode.grasp_errors),
        "wrench_rms_N": episode.wrench_rms,
        "wrench_peak_N": episode.wrench_peak,
        "tray_error_m": episode.tray_error,
        "milk_position_m": episode.milk_position,
    }
    return TaskEpisode(result, episode.success, failure, summary, values, episode)


TASK = KitchenTask()
"""The kitchen task, registered as the ``comotion.tasks`` entry point ``kitchen``."""

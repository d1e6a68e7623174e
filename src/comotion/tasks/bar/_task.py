"""The bar insertion as a :class:`comotion.task.Task`: seeded episodes, their media, the entry
point."""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
from dataclasses import fields
from types import MappingProxyType
from typing import Any

import numpy as np

from ...spatial import Ontology
from ...task import Task, TaskDomain, TaskEpisode, episode_failure
from ...validation import check_int
from ._domain import FAILURES, GOAL, LOCATIONS, OBJECTS, bar_domain, bar_ontology
from ._world import SCENE, BarConfig, BarEpisode, BarEpisodes

__all__ = ["TASK", "BarTask", "bar_media", "run_episodes"]


def run_episodes(config: BarConfig, n: int, seed: int, *,
                 goal: str | None = None) -> list[BarEpisode]:
    """``n`` seeded bar episodes in-process, one generator for everything random."""
    runner = BarEpisodes(config, np.random.default_rng(seed))
    return [runner.run_episode(goal) for _ in range(check_int("n", n, minimum=1))]


def bar_media(episodes: Sequence[BarEpisode]) -> dict[str, bytes]:
    """Key frames of the first and last episode that moved the bar and a video of the last
    (GL only; none when no episode moved it). The replay runs the recorded commands through a
    new plant with the bar placed and grasped as in the episode."""
    from ...render import Camera, gl_available, render_epochs
    from ...sim.mujoco import MujocoPlant

    moved = [(i + 1, e) for i, e in enumerate(episodes) if e.commands is not None]
    if not gl_available() or not moved:
        return {}
    shown = [moved[0], moved[-1]] if len(moved) > 1 else moved

    def plant() -> MujocoPlant:
        return MujocoPlant(SCENE)

    return render_epochs(plant, [e.commands for _, e in shown],
                         labels=[f"episode {i}" for i, _ in shown],
                         camera=Camera((0.75, -0.1, 0.9), 2.2, -130.0, -25.0))


_OPTIONS = ("carry_s", "couple", "learn_coupling", "guided", "spread")


class BarTask(Task):
    """Two arms carry a long bar over a post and insert its end into a fixture."""

    name = "bar"
    description = ("two arms carry a 1 m bar over a post and insert it into a fixture"
                   " (via-point DMP, ILC-learned coupling, compliant insertion in MuJoCo)")
    objects = OBJECTS
    locations = LOCATIONS
    failures = FAILURES
    default_goal = GOAL
    options = MappingProxyType({f.name: f.default for f in fields(BarConfig)
                                if f.name in _OPTIONS})

    def domain(self) -> TaskDomain:
        return bar_domain()

    def ontology(self) -> Ontology:
        return bar_ontology()

    def initial_facts(self) -> tuple[tuple[str, ...], ...]:
        return (("free", "pair"),)

    def configure(self, options: Mapping[str, str]) -> dict[str, Any]:
        values = super().configure(options)
        self.config(values)  # every value checked before an episode runs
        return values

    def config(self, options: Mapping[str, Any] | None) -> BarConfig:
        """The :class:`BarConfig` of the task's ``options`` (defaults for the others)."""
        return BarConfig(**{**self.options, **(options or {})})

    def episodes(self, n: int, seed: int, *, goal: str | None = None,
                 options: Mapping[str, Any] | None = None) -> Iterator[TaskEpisode]:
        runner = BarEpisodes(self.config(options), np.random.default_rng(seed))
        for _ in range(check_int("n", n, minimum=1)):
            yield _task_episode(runner.run_episode(goal))

    def media(self, episodes: Sequence[TaskEpisode], seed: int, *,
              options: Mapping[str, Any] | None = None) -> dict[str, bytes]:
        return bar_media([e.record for e in episodes])


def _task_episode(episode: BarEpisode) -> TaskEpisode:
    result = episode.result
    failure = None if episode.success else (
        "misplaced" if result.status == "success" else episode_failure(result))
    summary = (f"depth {1e3 * episode.depth:.1f} mm, internal force RMS"
               f" {episode.internal_rms:.2f} N, insertion peak {episode.insertion_peak:.1f} N")
    values = {
        "depth_m": episode.depth,
        "lateral_error_m": episode.lateral_error,
        "internal_rms_N": episode.internal_rms,
        "internal_peak_N": episode.internal_peak,
        "insertion_peak_N": episode.insertion_peak,
        "correction_m": list(episode.correction),
        "fixture_error_m": episode.fixture_error,
        "collided": episode.collided,
        "bar_start_m": episode.bar_start,
        "mouth_m": episode.mouth,
    }
    return TaskEpisode(result, episode.success, failure, summary, values, episode)


TASK = BarTask()
"""The bar task, registered as the ``comotion.tasks`` entry point ``bar``."""

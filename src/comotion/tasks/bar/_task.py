"""The bar insertion as a :class:`comotion.task.Task`: seeded episodes, their media, the entry
point."""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import fields
from types import MappingProxyType
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ...sim.mujoco import MujocoPlant
from ...spatial import Ontology
from ...task import Task, TaskDomain, TaskEpisode
from ...validation import check_choice, check_int
from ._domain import FAILURES, GOAL, LOCATIONS, OBJECTS, bar_domain, bar_ontology
from ._world import FRAME_PERIODS, SCENE, BarConfig, BarEpisode, BarEpisodes, restore

__all__ = ["TASK", "BarTask", "bar_media", "run_episodes"]


def run_episodes(config: BarConfig, n: int, seed: int, *, goal: str | None = None,
                 plant: MujocoPlant | None = None,
                 progress: Callable[[int, int], None] | None = None) -> list[BarEpisode]:
    """``n`` seeded bar episodes in-process, one generator for everything random, on
    ``plant`` (a plant of the ``bar`` scene, reused between series; default: a new one);
    ``progress(done, n)`` after each."""
    n = check_int("n", n, minimum=1)
    runner = BarEpisodes(config, np.random.default_rng(seed), plant=plant)
    episodes = []
    for i in range(n):
        episodes.append(runner.run_episode(goal))
        if progress is not None:
            progress(i + 1, n)
    return episodes


KEYFRAMES = 4
"""Key frames of each shown episode."""
FRAME_SIZE = (320, 240)  # width, height of a frame, pixels
CAMERA = (0.83, -0.15, 0.88), 1.7, 120.0, -35.0  # lookat (m), distance (m), az, el (deg)


def bar_media(episodes: Sequence[BarEpisode], *,
              video_formats: Sequence[str] = ("mp4",)) -> dict[str, bytes]:
    """Key frames (PNG) of the first and last episode that picked the bar up and a video of
    the last, drawn from the states the episodes recorded (GL only; none without).

    ``keyframes.png`` holds one row of :data:`KEYFRAMES` frames per episode shown (evenly
    spaced from the pickup to the end), ``last_episode.<format>`` the last episode in real
    time (a frame every :data:`FRAME_PERIODS` control periods), in each of ``video_formats``
    (``"mp4"``: H.264, ``"webm"``: VP9).
    """
    from ...render import VIDEO_FORMATS, Camera, Renderer, encode_png, encode_video, gl_available
    from ...render import grid as frame_grid

    formats = [check_choice("video_formats entries", f, tuple(VIDEO_FORMATS))
               for f in video_formats]
    moved = [(i + 1, e) for i, e in enumerate(episodes) if len(e.states)]
    if not gl_available() or not moved:
        return {}
    shown = [moved[0], moved[-1]] if len(moved) > 1 else moved
    plant = MujocoPlant(SCENE)
    fps = 1.0 / (FRAME_PERIODS * plant.dt)
    with Renderer(plant.model, width=FRAME_SIZE[0], height=FRAME_SIZE[1], shadows=False,
                  camera=Camera(*CAMERA)) as renderer:

        def draw(number: int, episode: BarEpisode, k: int) -> NDArray[np.uint8]:
            restore(plant, episode.states[k])
            return renderer.render(plant.data, label=f"episode {number}  t = {k / fps:.2f} s")

        rows = [[draw(number, episode, int(k)) for k in
                 np.round(np.linspace(0, len(episode.states) - 1, KEYFRAMES))]
                for number, episode in shown]
        number, last = shown[-1]
        video = [draw(number, last, k) for k in range(len(last.states))]
    return {"keyframes.png": encode_png(frame_grid(rows)),
            **{f"last_episode.{f}": encode_video(video, fps=fps, video_format=f)
               for f in formats}}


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
    return TaskEpisode(episode.result, episode.success, episode.failure, summary, values,
                       episode)


TASK = BarTask()
"""The bar task, registered as the ``comotion.tasks`` entry point ``bar``."""

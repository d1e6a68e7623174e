"""The kitchen as a :class:`comotion.task.Task`: seeded episodes, their media, the entry point."""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
from dataclasses import fields
from types import MappingProxyType
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ...sim.mujoco import MujocoPlant
from ...spatial import Ontology
from ...task import Task, TaskDomain, TaskEpisode, episode_failure
from ...validation import check_choice, check_int
from ._domain import FAILURES, GOAL, kitchen_domain, kitchen_ontology
from ._hand import CONTROL_DT, FRAME_PERIODS, KitchenHand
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


KEYFRAMES = 3
"""Key frames of each part of a shown episode (the milk's skills, the carry)."""
FRAME_SIZE = (320, 240)  # width, height of a frame, pixels
HAND_CAMERA = (0.8, -0.4, 0.85), 2.0, 35.0, -35.0  # lookat (m), distance (m), az, el (deg)
CARRY_CAMERA = (1.0, -0.35, 0.85), 2.8, -50.0, -28.0


def kitchen_media(episodes: Sequence[KitchenEpisode], config: KitchenConfig, seed: int, *,
                  video_formats: Sequence[str] = ("mp4",)) -> dict[str, bytes]:
    """Key frames (PNG) and a video of the first and last episode (GL only; none without):
    the milk's pickup and putdown, drawn from the states the scene ``kitchen-hand`` recorded,
    then the tray carry, its commands replayed in the scene ``kitchen`` (the replay's person
    follows the episodes' path with a new draw of their deviation).

    ``episode_<k>_keyframes.png`` holds :data:`KEYFRAMES` frames of each part side by side,
    ``episode_<k>.<format>`` the episode at 25 frames per second of simulated time, in each of
    ``video_formats`` (``"mp4"``: H.264, ``"webm"``: VP9, which every browser build plays).
    """
    from ...render import VIDEO_FORMATS, gl_available

    formats = [check_choice("video_formats entries", f, tuple(VIDEO_FORMATS))
               for f in video_formats]
    if not gl_available() or not episodes:
        return {}
    shown = sorted({0, len(episodes) - 1})
    rng = np.random.default_rng(seed)
    media: dict[str, bytes] = {}
    parts = {i: (_hand_frames(episodes[i], f"episode {i + 1}"),
                 _carry_frames(episodes[i], f"episode {i + 1}", config, rng)) for i in shown}
    for i, (hand, carry) in parts.items():
        media.update(_episode_media(f"episode_{i + 1}", hand, carry, formats))
    return media


def _hand_frames(episode: KitchenEpisode, label: str) -> list[NDArray[np.uint8]]:
    """The milk's skills of ``episode``, one frame per recorded state."""
    from ...render import Camera, Renderer

    if episode.hand_states is None:
        return []
    hand = KitchenHand()
    step = FRAME_PERIODS * CONTROL_DT
    frames = []
    with Renderer(hand.plant.model, width=FRAME_SIZE[0], height=FRAME_SIZE[1], shadows=False,
                  camera=Camera(*HAND_CAMERA)) as renderer:
        for k, state in enumerate(episode.hand_states):
            hand.restore(state)
            frames.append(renderer.render(hand.plant.data,
                                          label=f"{label}  milk  t = {k * step:.2f} s"))
    return frames


def _carry_frames(episode: KitchenEpisode, label: str, config: KitchenConfig,
                  rng: np.random.Generator) -> list[NDArray[np.uint8]]:
    """The tray carry of ``episode`` replayed, one frame every :data:`FRAME_PERIODS`."""
    from ...render import Camera, Renderer, replay

    commands = episode.carry_commands
    if commands is None:
        return []
    plant = MujocoPlant(SCENE, person=KitchenEpisodes.make_person(config, rng))
    if np.all(np.isfinite(episode.milk_position)):  # drawn where the episode left it
        plant.model.body_pos[plant.model.body("milk").id] = episode.milk_position
    with Renderer(plant.model, width=FRAME_SIZE[0], height=FRAME_SIZE[1], shadows=False,
                  camera=Camera(*CARRY_CAMERA)) as renderer:
        return replay(plant, commands, renderer, samples=range(0, len(commands), FRAME_PERIODS),
                      label=f"{label}  carry")


def _episode_media(stem: str, hand: list[NDArray[np.uint8]], carry: list[NDArray[np.uint8]],
                   formats: Sequence[str]) -> dict[str, bytes]:
    from ...render import encode_png, encode_video, grid

    frames = hand + carry
    if not frames:
        return {}
    keys = [part[int(k)] for part in (hand, carry) if part
            for k in np.round(np.linspace(0, len(part) - 1, KEYFRAMES))]
    fps = 1.0 / (FRAME_PERIODS * CONTROL_DT)
    return {f"{stem}_keyframes.png": encode_png(grid([keys])),
            **{f"{stem}.{f}": encode_video(frames, fps=fps, video_format=f) for f in formats}}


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

"""Seeded runs of a two-arm skill on a robosuite task: episodes, scores and a summary."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from ..._errors import InvalidInputError
from ...plant import Measurement
from ...validation import check_int
from ._dispatch import SkillConfig, make_skill
from ._scoring import EpisodeScore, LearningCurve, learning_curve, score_episode

__all__ = ["RunResult", "run_episodes"]

#: Called at every control period: (episode index from 0, the plant, its measurement).
StepHook = Callable[[int, Any, Measurement], None]


@dataclass(frozen=True)
class RunResult:
    """A run's configuration, its episodes' scores in order and its learning curve."""

    config: SkillConfig
    scores: tuple[EpisodeScore, ...]
    curve: LearningCurve

    def rows(self) -> list[dict[str, Any]]:
        """One row per episode: its index (from 1) and its scores."""
        return [{"episode": i, **score.to_dict()} for i, score in enumerate(self.scores, 1)]

    def summary(self) -> dict[str, Any]:
        """The run in one JSON-ready mapping (task, robots, episodes first)."""
        c = self.curve
        return {
            "task": self.config.task,
            "robots": list(self.config.robots),
            "episodes": len(self.scores),
            "configuration": self.config.configuration,
            "learner": self.config.learner,
            "seed": self.config.seed,
            "success_rate": c.success_rate,
            "internal_force_rms_N": {"first": c.first_rms_N, "last": c.last_rms_N,
                                     "window": c.window},
            "tilt_deg_max": float(c.tilt_deg_max.max()),
            "reward_mean": sum(s.reward for s in self.scores) / len(self.scores),
            "grippers": None if self.config.grippers is None else list(self.config.grippers),
        }


def run_episodes(task: str, robots: tuple[str, str], *, episodes: int, seed: int = 0,
                 configuration: str = "parallel", learner: str = "ilc",
                 on_step: StepHook | None = None,
                 on_episode: Callable[[int, EpisodeScore], None] | None = None,
                 grippers: tuple[str, str] | None = None) -> RunResult:
    """Run ``episodes`` episodes of the task's skill on a :class:`RobosuitePlant` seeded with
    ``seed`` (robosuite's placement randomisation draws each episode's object poses), learning
    across them, and score each. ``grippers`` names each arm's gripper (robosuite's gripper
    classes, or ``"default"``); None keeps the arms' own.

    Raises
    ------
    UnknownNameError
        For a task without a skill, an unknown robot, gripper, configuration or learner.
    RobosuiteUnavailableError
        When robosuite is not installed here.
    """
    from ...sim.robosuite import RobosuitePlant

    episodes = check_int("episodes", episodes, minimum=1, maximum=10_000)
    seed = check_int("seed", seed, minimum=0)
    if isinstance(robots, str) or len(robots) != 2:
        raise InvalidInputError(f"robots must be two robot names, got {robots!r}")
    if grippers is not None and (isinstance(grippers, str) or len(grippers) != 2):
        raise InvalidInputError(f"grippers must be two gripper names, got {grippers!r}")
    config = SkillConfig(task, (robots[0], robots[1]), configuration, learner, seed,
                         None if grippers is None else (grippers[0], grippers[1]))
    skill = make_skill(config)
    plant = RobosuitePlant(task, config.robots, configuration=configuration, seed=seed,
                           grippers=config.grippers)
    scores = []
    try:
        for episode in range(episodes):
            hook = None if on_step is None else _bound(on_step, episode, plant)
            score = score_episode(skill.run_episode(plant, hook))
            scores.append(score)
            if on_episode is not None:
                on_episode(episode, score)
    finally:
        plant.close()
    return RunResult(config, tuple(scores), learning_curve(scores))


def _bound(hook: StepHook, episode: int, plant: Any) -> Callable[[Measurement], None]:
    return lambda measurement: hook(episode, plant, measurement)

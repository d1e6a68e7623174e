"""The two-arm skills by robosuite task name: the one table the CLI and experiments look up."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol

from ..._errors import UnknownNameError
from ...plant import Measurement
from ._handover import handover_skill
from ._lift import lift_skill
from ._peg_in_hole import peg_in_hole_skill
from ._scoring import EpisodeTrace
from ._skills import LEARNERS

__all__ = ["LEARNERS", "SKILLS", "EpisodeSkill", "SkillConfig", "make_skill"]



@dataclass(frozen=True)
class SkillConfig:
    """What a skill factory is told: the task, the arms, the learner and the seed, and the
    grippers when not the arms' own (None)."""

    task: str
    robots: tuple[str, str]
    configuration: str
    learner: str
    seed: int
    grippers: tuple[str, str] | None = None


class EpisodeSkill(Protocol):
    """A two-arm skill: runs whole episodes on a plant and learns across them."""

    def run_episode(self, plant: Any, on_step: Callable[[Measurement], None] | None = None
                    ) -> EpisodeTrace:
        """Run one episode from ``plant.new_episode()`` on; ``on_step`` sees every
        measurement (e.g. to render frames)."""
        ...


#: Skill factories by robosuite task name (each takes a :class:`SkillConfig`).
SKILLS: dict[str, Callable[[SkillConfig], EpisodeSkill]] = {
    "TwoArmLift": lift_skill,
    "TwoArmPegInHole": peg_in_hole_skill,
    "TwoArmHandover": handover_skill,
}


def make_skill(config: SkillConfig) -> EpisodeSkill:
    """The skill of ``config.task`` (UnknownNameError listing the tasks with a skill)."""
    factory = SKILLS.get(config.task)
    if factory is None:
        raise UnknownNameError(f"no skill for task {config.task!r}; tasks with a skill: "
                               f"{', '.join(SKILLS)}")
    if config.learner not in LEARNERS:
        raise UnknownNameError(f"unknown learner {config.learner!r}; valid learners: "
                               f"{', '.join(LEARNERS)}")
    return factory(config)

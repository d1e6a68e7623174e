"""The TwoArmHandover skill's check-and-retry: a grasp that robosuite's own grasp check finds
failed is let go of and tried again from the hammer measured anew, and the phase an episode
stopped in reaches its row."""

import numpy as np
import pytest

from comotion import InvalidInputError
from comotion.tasks.robosuite import HandoverParameters, HandoverSkill, score_episode

robosuite = pytest.mark.robosuite

SHORT_M = 0.08  # a grasp this far short of the free end closes on air


class _ShortFirst(HandoverSkill):
    """Arm 1's first ``short`` grasps stop ``SHORT_M`` short of the handle's free end (along
    the handle, away from the head); the later ones are the skill's own."""

    def __init__(self, short: int, **kwargs):
        super().__init__(**kwargs)
        self.short = short

    def _arm1_grasp(self, m):
        before, grasp = super()._arm1_grasp(m)
        if self.short > 0:
            self.short -= 1
            back = grasp[:3] - before[:3]
            back *= -SHORT_M / np.linalg.norm(back)
            before, grasp = before.copy(), grasp.copy()
            before[:3] += back
            grasp[:3] += back
        return before, grasp


def _episode(skill, seed):
    from comotion.sim.robosuite import RobosuitePlant

    plant = RobosuitePlant("TwoArmHandover", ("Panda", "Panda"), configuration="opposed",
                           seed=seed)
    try:
        trace = skill.run_episode(plant)
        env = plant.env  # robosuite's own grasp check: both pads on the handle
        held = env._check_grasp(gripper=env.robots[1].gripper["right"],
                                object_geoms=env.hammer.handle_geoms)
    finally:
        plant.close()
    return trace, held, skill.phase_names_[-1]


@robosuite
def test_a_failed_handover_grasp_is_let_go_of_and_the_retry_ends_with_the_hammer_held():
    skill = _ShortFirst(1, learner="ilc", dt=0.05, parameters=HandoverParameters(hold_s=0.5))
    trace, held, names = _episode(skill, seed=1)
    first = names.index("handover grasp")
    assert names[first + 1:first + 3] == ["open after handover grasp",
                                          "back away after handover grasp"]
    assert "handover grasp 2" in names
    assert "handover grasp 3" not in names  # the second try held
    assert held  # robosuite's grasp check: both of arm 1's pads on the handle
    assert trace.success  # arm 1 alone holds it, above the table, after arm 0 let go
    assert trace.held.any()  # the double hold ran after the retry
    assert skill.phases_ == ["release"]


@robosuite
def test_when_every_try_fails_the_episode_stops_there_and_its_row_says_where():
    skill = _ShortFirst(1, learner="coupled", dt=0.05,
                        parameters=HandoverParameters(tries=1, hold_s=0.5))
    trace, held, names = _episode(skill, seed=1)
    row = score_episode(trace).to_dict()
    assert names[-3:] == ["open after handover grasp", "back away after handover grasp",
                          "back away after handover grasp hold"]
    assert "handover grasp 2" not in names  # one try only
    assert row["last_phase"] == "back away after handover grasp hold"
    assert row["success"] is False
    assert not held
    assert not trace.held.any()  # never both holding: no double hold
    assert skill.phases_ == ["meet"]


@pytest.mark.parametrize(("make", "message"), [
    (lambda: HandoverParameters(tries=0), "tries must be an integer >= 1 and <= 10, got 0"),
    (lambda: HandoverParameters(tries=1.5), "tries must be an integer, got 1.5"),
])
def test_bad_numbers_of_tries_are_refused_in_one_line(make, message):
    with pytest.raises(InvalidInputError) as error:
        make()
    assert str(error.value) == message

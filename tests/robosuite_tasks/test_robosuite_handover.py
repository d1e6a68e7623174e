"""The TwoArmHandover skill's check-and-retry: a grasp that robosuite's own grasp check finds
failed is let go of and tried again from the hammer measured anew, and the phase an episode
stopped in reaches its row; its grasps from the measured gripper (the pads on the handle), a
Sawyer handing over to a Panda, and a gripper that cannot hold the handle refused."""

import itertools

import numpy as np
import pytest
import pytransform3d.rotations as pr

from comotion import InvalidInputError
from comotion.tasks.robosuite import (
    GraspGeometryError,
    HandoverParameters,
    HandoverSkill,
    hammer_handle_part,
    measure_gripper,
    score_episode,
)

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
    (lambda: HandoverParameters(arrive_rad=0.0), "arrive_rad must be a number > 0, got 0.0"),
])
def test_bad_parameters_are_refused_in_one_line(make, message):
    with pytest.raises(InvalidInputError) as error:
        make()
    assert str(error.value) == message


# The pads' midpoint from the handle's axis when the grasp first holds, m: arm 0 top down (the
# grip site on the axis, as before, left a Rethink's pads 6.6 mm above it), arm 1 at the end of
# its pitched approach, which a Panda tracks to 5-6 mm.
PADS_ON_AXIS_M = {0: 0.004, 1: 0.010}
# arm 0's wrist behind its commanded orientation in the turn: 107 degrees commanded like a
# spring (measured at a period of the turn, so at least that), 51 degrees slerped by the
# minimum-jerk profile (a Sawyer, this placement)
MAX_LAG_DEG = 75.0


def _pads_off_axis(plant, arm):
    """How far arm ``arm``'s pads' midpoint lies from the handle's axis, m, and whether it lies
    within the handle's length."""
    model, data, env = plant.model, plant.data, plant.env
    groups = env.robots[arm].gripper["right"].important_geoms
    mid = np.mean([np.mean([data.geom_xpos[model.geom(g).id] for g in groups[side]], axis=0)
                   for side in ("left_fingerpad", "right_fingerpad")], axis=0)
    handle = env.hammer_handle_geom_id
    axis = data.geom_xmat[handle].reshape(3, 3)[:, 2]
    along = (mid - data.geom_xpos[handle]) @ axis
    off = np.linalg.norm(mid - data.geom_xpos[handle] - along * axis)
    return float(off), abs(along) < env.hammer.handle_length / 2.0


@pytest.fixture(scope="module")
def sawyer_to_panda():
    """The third placement of seed 7 with a Sawyer as arm 0 and a Panda as arm 1 (the first two
    drawn and skipped): the trace, the skill and each arm's pads at the first period its grasp
    held (robosuite's check)."""
    from comotion.sim.robosuite import RobosuitePlant

    plant = RobosuitePlant("TwoArmHandover", ("Sawyer", "Panda"), configuration="opposed",
                           seed=7)
    skill = HandoverSkill("ilc", 0.05, HandoverParameters(hold_s=0.5))
    pads: dict[int, tuple[float, bool]] = {}
    lags: list[float] = []  # per trace row, arm 0's commanded orientation from its measured, rad

    def on_step(m):
        q = pr.concatenate_quaternions(m.extra["target_orientation"][0],
                                       pr.q_conj(m.extra["orientation"][0]))
        lags.append(pr.axis_angle_from_quaternion(q)[3])
        env = plant.env
        for arm in (0, 1):
            if arm not in pads and env._check_grasp(gripper=env.robots[arm].gripper["right"],
                                                    object_geoms=env.hammer.handle_geoms):
                pads[arm] = _pads_off_axis(plant, arm)
    try:
        for _ in range(2):
            plant.new_episode()
        trace = skill.run_episode(plant, on_step)
    finally:
        plant.close()
    starts = sorted(skill.phase_starts_[-1].items(), key=lambda item: item[1])
    turning = [lags[start:end] for (name, start), (_, end) in itertools.pairwise(starts)
               if name.startswith("turn")]  # the turns and their holds, every try
    return trace, skill, pads, max(max(rows) for rows in turning)


@robosuite
def test_a_sawyer_hands_the_hammer_to_a_panda_after_turning_it_in_place(sawyer_to_panda):
    # the turn was commanded like a spring (most of it in the first periods): the Sawyer's wrist
    # lagged it by up to 107 degrees in this placement and, after two episodes run, its tool
    # ended 25 cm off and 12 cm low, out of the Panda's reach
    trace, skill, _, lag = sawyer_to_panda
    assert np.degrees(lag) < MAX_LAG_DEG
    assert skill.phases_ == ["release"]
    assert trace.success
    names = skill.phase_names_[-1]
    turn = next(n for n in names if n.startswith("turn"))
    assert names[names.index(turn) + 2].startswith("carry")  # turned in place, then carried


@robosuite
def test_both_grippers_close_with_their_pads_on_the_handles_axis(sawyer_to_panda):
    _, _, pads, _ = sawyer_to_panda
    assert set(pads) == {0, 1}  # the Rethink (arm 0) and the Panda's gripper (arm 1)
    for arm, (off, within) in pads.items():
        assert off < PADS_ON_AXIS_M[arm], (arm, off)
        assert within


@robosuite
def test_a_gripper_that_cannot_hold_the_handle_is_refused_before_anything_moves():
    from comotion.sim.robosuite import RobosuitePlant

    plant = RobosuitePlant("TwoArmHandover", ("Panda", "UR5e"), configuration="opposed",
                           seed=7)
    skill = HandoverSkill("ilc", 0.05)
    try:
        with pytest.raises(GraspGeometryError) as error:
            skill.run_episode(plant)
        simulated_s = plant.data.time  # the episode's reset and nothing after it
        robotiq = measure_gripper(plant, 1)
        width = 2000.0 * plant.env.hammer.handle_radius  # the box handle lies on a face
    finally:
        plant.close()
    assert str(error.value) == (
        f"the Robotiq85Gripper cannot hold any part offered: its pads open to "
        f"{1000 * robotiq.open_width_m:.1f} mm and close to "
        f"{1000 * robotiq.closed_width_m:.1f} mm (a part must be at least 4 mm wider than "
        f"closed and 10 mm narrower than open); offered: hammer handle {width:.1f} mm")
    assert skill.phases_ == [] and skill.phase_names_ == []
    assert simulated_s == 0.0


def test_a_handle_part_needs_a_closing_direction():
    with pytest.raises(InvalidInputError, match=r"^closing must be a non-zero direction$"):
        hammer_handle_part(None, np.zeros(3), np.zeros(3))

"""The shared skill parts: a demonstrated move generalised keeps its shape; the object frame;
the lift's parameters and its settle after the grasp."""

import numpy as np
import pytest

from comotion import InvalidInputError
from comotion.plant import Measurement
from comotion.tasks.robosuite import (
    DemonstratedMove,
    LiftParameters,
    LiftSkill,
    ObjectFrame,
    internal_force,
    minimum_jerk,
)


def _line_demo(length=0.3, n=41):
    demo = np.tile([0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0], (n, 1))
    demo[:, 0] = length * minimum_jerk(n)
    return demo


@pytest.mark.parametrize("goal", [
    [-0.05, 0.1, 0.9, 0.0, 1.0, 0.0, 0.0],   # shorter, another direction, turned over
    [0.6, -0.2, 1.0, 1.0, 0.0, 0.0, 0.0],    # longer, along the demonstration
    [-0.4, -0.2, 1.0, 1.0, 0.0, 0.0, 0.0],   # against the demonstration's direction
])
def test_a_generalised_move_follows_the_new_line_with_the_demonstrated_profile(goal):
    move = DemonstratedMove(_line_demo(), 2.0, 0.05)
    start = np.array([0.1, -0.2, 1.0, 1.0, 0.0, 0.0, 0.0])
    goal = np.array(goal)
    path = move.generalise(start, goal)
    line = goal[:3] - start[:3]
    along = (path[:, :3] - start[:3]) @ line / (line @ line)
    across = np.linalg.norm(path[:, :3] - start[:3] - np.outer(along, line), axis=1)
    np.testing.assert_allclose(along, minimum_jerk(len(path)), atol=0.01)
    assert across.max() < 1e-9
    np.testing.assert_allclose(path[-1, :3], goal[:3], atol=0.003)
    assert abs(abs(np.dot(path[-1, 3:], goal[3:])) - 1.0) < 1e-3


def test_a_move_that_goes_nowhere_is_refused():
    with pytest.raises(InvalidInputError) as error:
        DemonstratedMove(np.tile([0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0], (5, 1)), 1.0, 0.05)
    assert str(error.value) == "path must end away from where it starts (a move)"


def test_the_object_frame_moves_poses_and_wrenches_in_and_back_out():
    yaw = np.radians(120.0)
    frame = ObjectFrame.from_pose([0.1, -0.2, 0.9, np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)])
    poses = np.array([[0.3, 0.1, 1.0, 0.0, 1.0, 0.0, 0.0], [-0.2, 0.4, 1.1, 1.0, 0.0, 0.0, 0.0]])
    back = frame.poses_out(frame.poses_in(poses))
    np.testing.assert_allclose(back[:, :3], poses[:, :3], atol=1e-12)
    np.testing.assert_allclose(np.abs(np.sum(back[:, 3:] * poses[:, 3:], axis=1)), 1.0)
    wrench = np.array([[1.0, 0.0, -5.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0, 0.0, 2.0]])
    local = frame.wrenches_in(wrench)
    np.testing.assert_allclose(local[0], [np.cos(yaw), -np.sin(yaw), -5.0, 0, 0, 0], atol=1e-12)
    np.testing.assert_allclose(local[1], wrench[1], atol=1e-12)  # about the vertical
    m = frame.measurement_in(Measurement(0.5, poses, wrench))
    assert m.t == 0.5
    np.testing.assert_allclose(m.force, local)


def test_lift_parameters_name_a_bad_field():
    with pytest.raises(InvalidInputError) as error:
        LiftParameters(settle_gain=-0.001)
    assert str(error.value) == "settle_gain must be a number >= 0, got -0.001"


@pytest.mark.robosuite
def test_the_settle_relieves_the_squeeze_the_grasp_leaves_before_the_lift():
    """Closing the grippers pulls each tool off its commanded pose (the handle centres itself
    between the fingers), a force of up to a few newtons on each; in the settle each tool yields
    to the force on it, and the lift starts from where the handles hold the tools."""
    from comotion.sim.robosuite import RobosuitePlant

    plant = RobosuitePlant("TwoArmLift", ("Panda", "Panda"), seed=3)
    p = LiftParameters(reach_s=1.2, descend_s=0.6, lift_s=0.5, hold_s=0.25, lift_m=0.05)
    skill = LiftSkill("none", plant.dt, p)
    seen: list = []
    trace = skill.run_episode(plant, seen.append)
    closed = next(i for i, m in enumerate(seen) if m.extra["gripper_closed"].all())
    grasped = closed + round(p.grasp_s / plant.dt) - 1  # the grasp's last sample
    settled = grasped + round(p.settle_s / plant.dt)
    squeeze = internal_force(np.array([m.force for m in seen]),
                             np.array([m.position for m in seen]))
    before = np.linalg.norm(seen[grasped].force, axis=1)
    after = np.linalg.norm(seen[settled].force, axis=1)
    # what the lift started with before the settle: 0.5-1.4 N here with the tools aligned to
    # 3 mm before closing (2-4 N without the alignment)
    assert before.min() > 0.4
    assert after.max() < 0.5 and np.all(after < before / 5.0)
    assert abs(squeeze[settled]) < 0.3
    start = seen[settled].extra["target_3d"]
    # each command yielded by its force over the OSC's stiffness (about 1.5 N/mm): 0.2-1 mm
    assert np.linalg.norm(start - seen[grasped].extra["target_3d"], axis=1).min() > 0.0001
    np.testing.assert_allclose(seen[settled + 1].extra["target_3d"][:, :2], start[:, :2],
                               atol=1e-4)  # the lift goes up from there
    assert trace.held.sum() == round((p.lift_s + p.hold_s) / plant.dt)

"""The shared skill parts: a demonstrated move generalised keeps its shape; the object frame."""

import numpy as np
import pytest

from comotion import InvalidInputError
from comotion.plant import Measurement
from comotion.tasks.robosuite import DemonstratedMove, ObjectFrame, minimum_jerk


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

"""A skill moved to a new start and goal keeps its shape (the scaled forcing term of Ijspeert et
al. 2013), a skill moved into another frame moves rigidly, and a DMP fitted with
``end_at_goal`` ends on any new goal at the execution time."""

import math

import numpy as np
import pytest
from pytransform3d import rotations as pr

from comotion import InvalidInputError
from comotion.dmp import DMP, CartesianDMP, forcing_scales, retarget, transform

END_TOLERANCE = 1e-6  # m: the end of a rollout fitted with end_at_goal, at any start and goal


def reach(duration=1.4, dt=0.005, seed=0):
    """The reach of docs/data.md after smoothing and trimming: a minimum-jerk 0.2, 0.4, 0.2 m
    reach with a little noise left, so it does not end exactly at rest."""
    T = np.arange(0.0, duration + 0.5 * dt, dt)
    s = T / duration
    blend = 10 * s**3 - 15 * s**4 + 6 * s**5
    noise = np.random.default_rng(seed).normal(0.0, 2e-4, (len(T), 3))
    return T, np.outer(blend, [0.2, 0.4, 0.2]) + noise


def imitated(end_at_goal=False, integrator="euler"):
    T, Y = reach()
    return DMP(3, T[-1], 0.005, 30, integrator=integrator).imitate(
        T, Y, 1e-6, end_at_goal=end_at_goal)


NEW_START, NEW_GOAL = [0.5, 0.2, 0.3], [0.6, 0.1, 0.35]


def test_configure_keeps_the_forcing_term_as_learned_and_goes_the_wrong_way_first():
    # G1's form stays the default of configure: y from 0.2 to 0.1 first dips far below 0.1
    dmp = imitated()
    dmp.configure(start_y=NEW_START, goal_y=NEW_GOAL)
    _, Y = dmp.open_loop()
    assert Y[:, 1].min() < -0.2


def test_retargeted_skill_keeps_its_shape_scaled_per_dof():
    dmp = imitated()
    _, Y_demo = dmp.open_loop()
    moved = retarget(dmp, start_y=NEW_START, goal_y=NEW_GOAL)
    _, Y = moved.open_loop()
    scales = (np.array(NEW_GOAL) - NEW_START) / (dmp.goal_y - dmp.start_y)
    np.testing.assert_allclose(Y, NEW_START + scales * (Y_demo - dmp.start_y), atol=1e-9)
    assert Y[:, 1].min() >= 0.1 - 2e-3 and Y[:, 1].max() <= 0.2 + 2e-3
    np.testing.assert_array_equal(dmp.start_y, imitated().start_y)  # the original unchanged


def test_retarget_without_scaling_is_configure():
    dmp = imitated()
    moved = retarget(dmp, start_y=NEW_START, goal_y=NEW_GOAL, scaling="none")
    dmp.configure(start_y=NEW_START, goal_y=NEW_GOAL)
    np.testing.assert_array_equal(moved.open_loop()[1], dmp.open_loop()[1])


def test_a_dof_that_ends_where_it_began_keeps_its_forcing_term():
    T = np.linspace(0.0, 1.0, 201)
    s = T
    blend = 10 * s**3 - 15 * s**4 + 6 * s**5
    Y = np.c_[0.3 * blend, 0.05 * np.sin(np.pi * s) ** 2]  # y leaves and comes back
    dmp = DMP(2, 1.0, 0.005, 20).imitate(T, Y, end_at_goal=True)
    scales, degenerate = forcing_scales(dmp.start_y, dmp.goal_y, [0.0, 0.0], [0.6, 0.1])
    np.testing.assert_array_equal(degenerate, [False, True])
    np.testing.assert_allclose(scales, [2.0, 1.0], rtol=1e-9)
    moved = retarget(dmp, goal_y=[0.6, 0.1])
    _, P = moved.open_loop()
    assert np.all(np.isfinite(P))
    np.testing.assert_allclose(P[-1], [0.6, 0.1], atol=END_TOLERANCE)
    np.testing.assert_allclose(moved.weights[1], dmp.weights[1])


@pytest.mark.parametrize("integrator", ["euler", "rk4"])
def test_end_at_goal_ends_on_the_goal_after_configure_and_keeps_the_fit(integrator):
    T, Y_demo = reach()
    plain = imitated(False, integrator)
    dmp = imitated(True, integrator)
    _, Y = dmp.open_loop()
    np.testing.assert_allclose(Y[-1], dmp.goal_y, atol=END_TOLERANCE)
    # the fit is as close to the demonstration as the unconstrained one (0.37 mm RMS)
    rms = np.sqrt(np.mean(np.sum((Y - Y_demo) ** 2, axis=1)))
    rms_plain = np.sqrt(np.mean(np.sum((plain.open_loop()[1] - Y_demo) ** 2, axis=1)))
    assert rms <= 1.1 * rms_plain
    for start, goal in [(NEW_START, NEW_GOAL), ([0.0, 0.0, 0.0], [-0.3, 0.5, 0.0])]:
        dmp.configure(start_y=start, goal_y=goal)
        _, Y = dmp.open_loop()
        np.testing.assert_allclose(Y[-1], goal, atol=END_TOLERANCE)
        _, Y = retarget(dmp, start_y=start, goal_y=goal).open_loop()
        np.testing.assert_allclose(Y[-1], goal, atol=END_TOLERANCE)


def test_cartesian_end_at_goal_constrains_the_position_part():
    T, Y = reach()
    poses = np.c_[Y, np.tile([1.0, 0.0, 0.0, 0.0], (len(T), 1))]
    dmp = CartesianDMP(T[-1], 0.005, 30).imitate(T, poses, 1e-6, end_at_goal=True)
    goal = np.r_[NEW_GOAL, pr.quaternion_from_compact_axis_angle([0.0, 0.0, 0.3])]
    dmp.configure(start_y=np.r_[NEW_START, 1.0, 0.0, 0.0, 0.0], goal_y=goal)
    _, P = dmp.open_loop()
    np.testing.assert_allclose(P[-1, :3], NEW_GOAL, atol=END_TOLERANCE)


def _frame(angle=0.7, axis=(0.3, -0.5, 0.8), translation=(0.4, -0.2, 0.1)):
    axis = np.asarray(axis) / np.linalg.norm(axis)
    q = pr.quaternion_from_compact_axis_angle(angle * axis)
    return np.r_[translation, q], pr.matrix_from_quaternion(q)


def test_transform_moves_a_position_skill_rigidly():
    dmp = imitated()
    _, Y = dmp.open_loop()
    frame, R = _frame()
    _, Y_moved = transform(dmp, frame).open_loop()
    np.testing.assert_allclose(Y_moved, Y @ R.T + frame[:3], atol=1e-12)


def test_transform_moves_a_pose_skill_rigidly():
    T, Y = reach()
    rotvecs = np.outer(10 * (T / T[-1]) ** 3 - 15 * (T / T[-1]) ** 4 + 6 * (T / T[-1]) ** 5,
                       [0.2, 0.5, -0.4])
    poses = np.c_[Y, [pr.quaternion_from_compact_axis_angle(r) for r in rotvecs]]
    dmp = CartesianDMP(T[-1], 0.005, 30).imitate(T, poses, 1e-6)
    _, P = dmp.open_loop()
    frame, R = _frame()
    _, P_moved = transform(dmp, frame).open_loop()
    np.testing.assert_allclose(P_moved[:, :3], P[:, :3] @ R.T + frame[:3], atol=1e-9)
    expected = np.array([pr.concatenate_quaternions(frame[3:], q) for q in P[:, 3:]])
    dots = np.abs(np.sum(expected * P_moved[:, 3:], axis=1))
    np.testing.assert_allclose(dots, 1.0, atol=1e-9)


def test_bad_input_is_refused_with_one_line():
    with pytest.raises(InvalidInputError, match=r"^scaling must be one of"):
        retarget(imitated(), scaling="uniform")
    with pytest.raises(InvalidInputError,
                       match=r"^skill must be a DMP or a CartesianDMP, got str$"):
        retarget("skill")
    with pytest.raises(InvalidInputError, match=r"^skill must move positions \(x, y, z\) to be"
                                                r" transformed, got a DMP of 2 DOFs$"):
        transform(DMP(2), [0, 0, 0, 1, 0, 0, 0])
    with pytest.raises(InvalidInputError, match=r"^frame must hold a unit quaternion"):
        transform(imitated(), [0, 0, 0, 2, 0, 0, 0])
    with pytest.raises(InvalidInputError, match=r"^goal_y must have shape \(3,\)"):
        retarget(imitated(), goal_y=[1.0, 2.0])
    assert math.isfinite(retarget(imitated()).open_loop()[1].sum())

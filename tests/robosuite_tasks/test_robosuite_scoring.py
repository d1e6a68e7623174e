"""The coordination scores on known wrenches and poses (numpy only: runs in every venv)."""

import dataclasses
import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from comotion import InvalidInputError
from comotion.tasks.robosuite import (
    EpisodeTrace,
    internal_force,
    learning_curve,
    relative_pose_error,
    score_episode,
    tilt_deg,
)

vectors = st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3).map(np.array).filter(
    lambda v: np.linalg.norm(v) > 0.1)


@settings(max_examples=50, deadline=None)
@given(direction=vectors, squeeze=st.floats(-50.0, 50.0), load=vectors,
       side=vectors, start=vectors, length=st.floats(0.05, 1.0))
def test_an_antagonistic_pair_is_the_internal_force_and_a_shared_load_is_not(
        direction, squeeze, load, side, start, length):
    """The object pushes gripper 1 back along -u and gripper 2 along +u by ``squeeze`` N;
    a load both carry alike (weight) and forces across the grasp line add nothing."""
    u = direction / np.linalg.norm(direction)
    across = np.cross(u, side)
    points = np.array([[start, start + length * u]])
    forces = np.array([[-squeeze * u + 20.0 * load + across,
                        squeeze * u + 20.0 * load + 2.0 * across]])
    np.testing.assert_allclose(internal_force(forces, points), [squeeze], atol=1e-9)


def test_pulling_apart_is_negative_and_the_sign_follows_the_grasp_line():
    points = np.array([[[0.0, -0.2, 1.0], [0.0, 0.2, 1.0]]])
    apart = np.array([[[0.0, 5.0, -4.9], [0.0, -5.0, -4.9]]])  # object pulls them together
    assert internal_force(apart, points)[0] == pytest.approx(-5.0)
    assert internal_force(apart[:, ::-1], points[:, ::-1])[0] == pytest.approx(-5.0)


def test_coincident_grasp_points_are_refused():
    with pytest.raises(InvalidInputError) as error:
        internal_force(np.zeros((1, 2, 3)), np.zeros((1, 2, 3)))
    assert str(error.value) == ("grasp_points must be apart at every sample (the internal "
                                "force acts along the line between them)")


def test_tilt_of_rotations_about_horizontal_and_vertical_axes():
    def about(axis, degrees):
        half = np.radians(degrees) / 2.0
        return np.concatenate([[np.cos(half)], np.sin(half) * np.asarray(axis, float)])

    q = np.array([about([1, 0, 0], 25.0), about([0, 0, 1], 70.0), about([1, 1, 0] / np.sqrt(2),
                                                                         40.0)])
    np.testing.assert_allclose(tilt_deg(q), [25.0, 0.0, 40.0], atol=1e-9)


def test_relative_pose_error_ignores_a_common_motion_and_sees_a_drift():
    n = 4
    poses = np.zeros((n, 2, 7))
    poses[:, :, 3] = 1.0
    poses[:, 1, 1] = 0.4
    poses[:, :, 2] += np.linspace(0.0, 0.3, n)[:, None]  # both lift together
    poses[3, 1, 1] += 0.02  # tool 2 drifts 2 cm away at the end
    position, angle = relative_pose_error(poses)
    np.testing.assert_allclose(position, [0.0, 0.0, 0.0, 0.02], atol=1e-12)
    np.testing.assert_allclose(angle, 0.0, atol=1e-6)


def _trace(n=6, held_from=2, squeeze=3.0, success=True):
    t = np.arange(n) * 0.05
    poses = np.zeros((n, 2, 7))
    poses[:, :, 3] = 1.0
    poses[:, 0, 1], poses[:, 1, 1] = -0.15, 0.15
    wrenches = np.zeros((n, 2, 6))
    wrenches[:, 0, 1], wrenches[:, 1, 1] = -squeeze, squeeze
    wrenches[:, :, 2] = -5.0
    held = np.arange(n) >= held_from
    objects = np.tile([0.0, 0.0, 0.9, 1.0, 0.0, 0.0, 0.0], (n, 1))
    return EpisodeTrace(t, poses, wrenches, objects, held, np.ones(n), success)


def test_score_of_a_steady_squeeze_over_the_held_samples():
    score = score_episode(_trace())
    assert score.success is True
    assert score.reward == pytest.approx(6.0)
    assert score.held_s == pytest.approx(4 * 0.05)
    assert score.internal_force_rms_N == pytest.approx(3.0)
    assert score.internal_force_peak_N == pytest.approx(3.0)
    assert score.tilt_deg_max == pytest.approx(0.0)


def test_learning_curve_averages_the_first_and_last_five():
    scores = [score_episode(_trace(squeeze=s, success=s < 5)) for s in
              (10.0, 8.0, 6.0, 4.0, 2.0, 1.0, 1.0, 1.0, 1.0, 1.0)]
    curve = learning_curve(scores)
    assert curve.first_rms_N == pytest.approx(6.0)
    assert curve.last_rms_N == pytest.approx(1.0)
    assert curve.success_rate == pytest.approx(0.7)


def test_a_trace_of_the_wrong_shape_names_the_field():
    with pytest.raises(InvalidInputError) as error:
        EpisodeTrace(np.zeros(3), np.zeros((3, 2, 6)), np.zeros((3, 2, 6)), np.zeros((3, 7)),
                     np.zeros(3, bool), np.zeros(3), True)
    assert str(error.value) == "tool_poses must have shape (3, 2, 7), got (3, 2, 6)"


def test_where_an_episode_stopped_and_its_task_measures_reach_the_row():
    trace = dataclasses.replace(_trace(held_from=6), last_phase="handover grasp",
                                task_measures={"t": 0.02, "d": 0.01})
    row = score_episode(trace).to_dict()
    assert row["last_phase"] == "handover grasp"
    assert row["task_measures"] == {"t": 0.02, "d": 0.01}
    assert row["held_s"] == 0.0
    json.dumps(row)


def test_a_task_measure_that_is_not_finite_is_refused():
    with pytest.raises(InvalidInputError) as error:
        dataclasses.replace(_trace(), task_measures={"t": float("nan")})
    assert str(error.value) == "task_measures['t'] must be a finite number, got nan"

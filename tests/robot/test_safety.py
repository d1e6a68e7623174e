"""The safety filter: commanded motion never exceeds the velocity and acceleration limits."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from comotion import InvalidInputError, SafetyError
from comotion.robot import (
    Flag,
    SafePlant,
    SafetyFilter,
    SafetyLimits,
    check_unit_quaternions,
    quaternion_conjugate,
    quaternion_log,
    quaternion_multiply,
)
from comotion.sim import Measurement

LIMITS = SafetyLimits(max_velocity=0.5, max_acceleration=5.0, max_force=50.0)
DT = 0.005


@settings(max_examples=60, deadline=None)
@given(st.lists(st.lists(st.floats(-2.0, 2.0), min_size=3, max_size=3), min_size=2,
                max_size=40))
def test_applied_motion_respects_the_limits(commands: list[list[float]]) -> None:
    safety = SafetyFilter(LIMITS, DT)
    safety.reset(np.zeros((1, 3)))
    positions = [np.zeros((1, 3))]
    for command in commands:
        for _ in range(5):  # hold each command a few periods
            applied, _ = safety.filter(np.array([command]))
            positions.append(applied)
    trace = np.array(positions)[:, 0, :]
    velocity = np.diff(trace, axis=0) / DT
    acceleration = np.diff(np.vstack([np.zeros(3), velocity]), axis=0) / DT
    assert np.max(np.linalg.norm(velocity, axis=1)) <= LIMITS.max_velocity * (1 + 1e-6)
    assert np.max(np.linalg.norm(acceleration, axis=1)) <= LIMITS.max_acceleration * (1 + 1e-6)


def test_a_far_target_is_reached_slowly_without_overshoot_and_flagged() -> None:
    safety = SafetyFilter(LIMITS, DT)
    safety.reset(np.zeros((1, 1)))
    target = np.array([[0.3]])
    trace, flags = [], Flag.NONE
    for _ in range(400):
        applied, acted = safety.filter(target)
        trace.append(applied[0, 0])
        flags |= acted
    assert flags & Flag.VELOCITY_CLAMPED and flags & Flag.ACCELERATION_CLAMPED
    assert max(trace) <= 0.3 + 1e-3  # no overshoot beyond 1 mm
    assert trace[-1] == pytest.approx(0.3, abs=1e-3)
    assert safety.counts["velocity_clamped"] > 0


def test_slow_commands_pass_unchanged() -> None:
    safety = SafetyFilter(LIMITS, DT)
    safety.reset(np.zeros((2, 3)))
    for k in range(1, 50):
        command = np.full((2, 3), 0.07 * k * DT)  # 0.12 m/s, from rest with a small step
        applied, acted = safety.filter(command)
    np.testing.assert_allclose(applied, command, atol=1e-4)


class _PushPlant:
    """A 1-D plant whose force is a spring at 0.5 m, stiffness 1000 N/m."""

    dt = DT
    n_agents = 1
    n_dims = 1

    def reset(self, position):
        self.y = np.array(position, dtype=float)
        return self._measure()

    def step(self, command):
        self.y = np.array(command, dtype=float)
        return self._measure()

    def _measure(self):
        force = np.where(self.y < 0.5, 1000.0 * (0.5 - self.y), 0.0)
        return Measurement(0.0, self.y.copy(), force)


def test_force_limit_stops_the_arm_and_says_so() -> None:
    plant = SafePlant(_PushPlant(), LIMITS, workspace=None)
    plant.reset([[0.6]])
    with pytest.raises(SafetyError, match="stopped after a force above 50 N"):
        for k in range(400):
            measurement = plant.step([[0.6 - 0.001 * k]])
            stopped_at = measurement.position[0, 0]
    assert measurement.extra["flags"] & Flag.FORCE_STOP
    assert 0.5 - stopped_at <= 0.05 / 0.5 * 1.0  # stopped within 5 cm of contact
    plant.reset([[0.6]])  # a reset clears the stop
    assert plant.step([[0.6]]).extra["flags"] == Flag.NONE


def test_limits_are_validated() -> None:
    with pytest.raises(InvalidInputError) as info:
        SafetyLimits(max_velocity=0.0)
    assert str(info.value) == "limits.max_velocity must be a number > 0, got 0.0"
    with pytest.raises(InvalidInputError, match="has not been reset"):
        SafetyFilter(LIMITS, DT).filter(np.zeros((1, 1)))


def test_the_emergency_deceleration_is_at_least_the_acceleration_limit() -> None:
    with pytest.raises(InvalidInputError) as info:
        SafetyLimits(max_acceleration=20.0, emergency_deceleration=10.0)
    assert str(info.value) == ("limits.emergency_deceleration must be >= "
                               "limits.max_acceleration (20 m/s^2), got 10")
    with pytest.raises(InvalidInputError, match="limits.max_seq_jump must be"):
        SafetyLimits(max_seq_jump=0)


# -- orientations (protocol version 2) -----------------------------------------------------------

POSE_LIMITS = SafetyLimits(max_velocity=0.5, max_acceleration=5.0, max_angular_velocity=1.5,
                           max_angular_acceleration=30.0)
unit_vectors = st.lists(st.floats(-1.0, 1.0), min_size=4, max_size=4).filter(
    lambda q: np.linalg.norm(q) > 0.1).map(lambda q: list(np.array(q) / np.linalg.norm(q)))


def _angular_velocities(orientations: list[np.ndarray], dt: float) -> np.ndarray:
    """(periods, agents, 3) angular velocities from consecutive unit quaternions, rad/s."""
    q = np.array(orientations)
    turns = [quaternion_log(quaternion_multiply(b, quaternion_conjugate(a)))
             for a, b in itertools.pairwise(q)]
    return np.array(turns) / dt


@settings(max_examples=60, deadline=None)
@given(start=st.lists(unit_vectors, min_size=2, max_size=2),
       stream=st.lists(st.tuples(st.lists(unit_vectors, min_size=2, max_size=2),
                                 st.integers(1, 12)), min_size=1, max_size=12),
       stop_after=st.integers(0, 60))
def test_filtered_poses_are_unit_quaternions_within_the_angular_limits(
        start, stream, stop_after) -> None:
    safety = SafetyFilter(POSE_LIMITS, DT)
    safety.reset(np.zeros((2, 3)), np.array(start))
    orientations = [safety.orientation]
    for command, periods in stream:
        for _ in range(periods):
            _, orientation, _ = safety.filter_pose(np.zeros((2, 3)), np.array(command))
            orientations.append(orientation)
    for _ in range(stop_after + 80):  # a stop the server makes: brake to rest
        safety.hold()
        orientations.append(safety.orientation)
    norms = np.linalg.norm(np.array(orientations), axis=-1)
    np.testing.assert_allclose(norms, 1.0, atol=1e-12)
    omega = _angular_velocities(orientations, DT)
    speed = np.linalg.norm(omega, axis=-1)
    alpha = np.linalg.norm(np.diff(np.concatenate([np.zeros((1, 2, 3)), omega]), axis=0),
                           axis=-1) / DT
    assert np.max(speed) <= POSE_LIMITS.max_angular_velocity * (1 + 1e-6)
    assert np.max(alpha) <= POSE_LIMITS.max_angular_acceleration * (1 + 1e-6)
    assert np.max(speed[-1]) < 1e-9  # at rest after braking


def test_a_far_turn_is_reached_without_overshoot_and_flagged() -> None:
    safety = SafetyFilter(POSE_LIMITS, DT)
    identity = np.array([[1.0, 0.0, 0.0, 0.0]])
    safety.reset(np.zeros((1, 1)), identity)
    half = np.radians(60.0) / 2
    target = np.array([[np.cos(half), 0.0, 0.0, np.sin(half)]])
    flags, angles = Flag.NONE, []
    for _ in range(400):
        _, orientation, acted = safety.filter_pose(np.zeros((1, 1)), target)
        flags |= acted
        angles.append(np.degrees(np.linalg.norm(quaternion_log(orientation))))
    assert flags & Flag.ANGULAR_VELOCITY_CLAMPED and flags & Flag.ANGULAR_ACCELERATION_CLAMPED
    assert max(angles) <= 60.0 + 0.01  # no overshoot
    assert angles[-1] == pytest.approx(60.0, abs=0.01)


def test_a_force_stop_brakes_the_turn_at_the_emergency_deceleration() -> None:
    limits = SafetyLimits(max_force=50.0, max_angular_velocity=1.5,
                          max_angular_acceleration=30.0, emergency_angular_deceleration=150.0)
    safety = SafetyFilter(limits, DT)
    safety.reset(np.zeros((1, 1)), np.array([[1.0, 0.0, 0.0, 0.0]]))
    far = np.array([[0.0, 0.0, 0.0, 1.0]])
    orientations = [safety.orientation]
    for _ in range(30):
        orientations.append(safety.filter_pose(np.zeros((1, 1)), far)[1])
    pushed = Measurement(0.0, np.zeros((1, 1)), np.zeros((1, 1)), {"force_3d": [[80.0, 0, 0]]})
    assert safety.check_force(pushed)
    for _ in range(10):
        _, orientation, flags = safety.filter_pose(np.zeros((1, 1)), far)
        assert flags & Flag.FORCE_STOP
        orientations.append(orientation)
    omega = np.linalg.norm(_angular_velocities(orientations, DT), axis=-1)[:, 0]
    assert omega[29] == pytest.approx(1.5, rel=1e-6)  # it was turning at full speed
    assert np.max(np.abs(np.diff(omega[29:]))) / DT <= 150.0 * (1 + 1e-6)
    assert omega[-1] < 1e-9


def test_angular_limits_and_orientations_are_validated() -> None:
    with pytest.raises(InvalidInputError) as info:
        SafetyLimits(max_angular_acceleration=30.0, emergency_angular_deceleration=10.0)
    assert str(info.value) == ("limits.emergency_angular_deceleration must be >= "
                               "limits.max_angular_acceleration (30 rad/s^2), got 10")
    safety = SafetyFilter(POSE_LIMITS, DT)
    safety.reset(np.zeros((1, 3)))
    with pytest.raises(InvalidInputError, match=r"^the safety filter was reset without an "):
        safety.filter_pose(np.zeros((1, 3)), [[1.0, 0.0, 0.0, 0.0]])
    safety.reset(np.zeros((1, 3)), [[1.0, 0.0, 0.0, 0.0]])
    with pytest.raises(InvalidInputError) as info:
        safety.filter_pose(np.zeros((1, 3)), [[0.5, 0.0, 0.0, 0.0]])
    assert str(info.value) == ("orientation of arm 0 must be a unit quaternion (qw, qx, qy, qz), "
                               "got norm 0.5")


def test_the_in_process_safe_plant_filters_poses_like_the_server() -> None:
    from scipy.spatial.transform import Rotation

    from comotion.sim.mujoco import MujocoPlant

    plant = SafePlant(MujocoPlant("table-contact"), POSE_LIMITS)
    home = np.array(plant.plant.scene.home)
    scene = Rotation.from_matrix(plant.plant.scene.rotation())
    with pytest.raises(InvalidInputError, match=r"^reset\(position, orientations\) before"):
        plant.reset(home)
        plant.step(home, [[1.0, 0.0, 0.0, 0.0]])
    plant.reset(home, scene.as_quat(scalar_first=True)[None])
    target = (Rotation.from_euler("z", -20.0, degrees=True) * scene).as_quat(scalar_first=True)
    applied = [plant.plant.target_rotation[0]]
    flags = Flag.NONE
    for _ in range(100):
        flags |= plant.step(home, target[None]).extra["flags"]
        applied.append(plant.plant.target_rotation[0])
    turns = [Rotation.from_matrix(b @ a.T).magnitude() for a, b in itertools.pairwise(applied)]
    assert flags & Flag.ANGULAR_VELOCITY_CLAMPED
    assert max(turns) <= POSE_LIMITS.max_angular_velocity * DT * (1 + 1e-6)
    assert Rotation.from_matrix(applied[-1] @ Rotation.from_quat(
        target, scalar_first=True).as_matrix().T).magnitude() < 1e-3


@pytest.mark.parametrize(("value", "message"), [
    ([[np.nan, 0.0, 0.0, 0.0]], "^q must contain only finite values, found 1 NaN or inf$"),
    ([1.0, 0.0, 0.0], r"^q must be an array of shape \(\.\.\., 4\), got an array of shape"
                      r" \(3,\)$"),
    ([[1.0, 1.0, 0.0, 0.0]], "^q of arm 0 must be a unit quaternion"),
])
def test_check_unit_quaternions_refuses_what_is_not_a_unit_quaternion(value, message):
    # before: a NaN quaternion passed (its norm compares false) and came back as NaN
    with pytest.raises(InvalidInputError, match=message):
        check_unit_quaternions("q", value)
    np.testing.assert_allclose(check_unit_quaternions("q", [[2e-4 + 1.0, 0, 0, 0]]),
                               [[1.0, 0, 0, 0]])


def test_a_snapshot_outlives_the_steps_after_its_restore() -> None:
    # the filter steps its arrays in place: restoring a snapshot must not hand them over
    rest = np.array([[0.1, 0.2, 0.3], [0.4, 0.5, 0.6]])
    quaternions = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]])
    turned = np.array([[0.9, 0.0, 0.0, np.sqrt(0.19)], [0.0, 1.0, 0.0, 0.0]])
    filt = SafetyFilter(SafetyLimits(), 0.005)
    filt.reset(rest, quaternions)
    snapshot = filt.snapshot()
    for _ in range(2):
        filt.restore(snapshot)
        for _ in range(5):
            filt.filter_pose(rest + 0.1, turned)
        assert np.all(filt.position != rest)
        filt.hold()
    filt.restore(snapshot)
    np.testing.assert_array_equal(filt.position, rest)
    np.testing.assert_array_equal(filt.velocity, np.zeros((2, 3)))
    np.testing.assert_array_equal(filt.orientation, quaternions)
    assert not filt.moving


def test_filter_checks_its_command() -> None:
    filt = SafetyFilter(SafetyLimits(), 0.005)
    filt.reset(np.zeros((2, 3)))
    with pytest.raises(InvalidInputError) as info:
        filt.filter(np.zeros((3, 2)))
    assert str(info.value) == "command must have shape (2, 3), got (3, 2)"
    with pytest.raises(InvalidInputError):
        filt.filter(np.full((2, 3), np.nan))
    np.testing.assert_array_equal(filt.position, np.zeros((2, 3)))


def test_a_nan_force_reading_stops_the_arms() -> None:
    safety = SafetyFilter(LIMITS, DT)
    safety.reset(np.zeros((1, 3)))
    reading = Measurement(0.0, np.zeros((1, 3)), np.array([[np.nan, 0.0, 0.0]]))
    assert safety.check_force(reading) and safety.counts["force_stops"] == 1


def test_stepping_a_safe_plant_before_its_reset_is_refused_with_one_line() -> None:
    plant = SafePlant(_PushPlant(), LIMITS, workspace=None)
    with pytest.raises(InvalidInputError, match="^the safety filter has not been reset$"):
        plant.step([[0.6]])


def test_a_reset_the_workspace_does_not_fit_changes_nothing() -> None:
    safety = SafetyFilter(LIMITS, DT, workspace=([-1.0, -1.0, -1.0], [1.0, 1.0, 1.0]))
    safety.reset(np.zeros((1, 3)))
    safety.filter(np.full((1, 3), 0.2))
    before = safety.snapshot()
    with pytest.raises(InvalidInputError, match="does not fit positions of shape"):
        safety.reset(np.zeros((2, 2)))
    after = safety.snapshot()
    assert all(np.array_equal(a, b) for a, b in zip(before, after, strict=True))
    applied, _ = safety.filter(np.full((1, 3), 0.2))  # still the filter it was
    assert applied.shape == (1, 3)

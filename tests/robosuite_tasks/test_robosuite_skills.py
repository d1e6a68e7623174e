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
    PlacementFit,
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


# -- the learned term over placements ------------------------------------------------------
def _grasps_at(yaw):
    """World grasp poses on handles 0.3 m apart, the pot turned by ``yaw`` rad."""
    turn = np.array([[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]])
    grasps = np.tile([0.0, 0.0, 0.9, 0.0, 1.0, 0.0, 0.0], (2, 1))
    grasps[:, :2] = (turn @ np.array([[0.0, -0.15], [0.0, 0.15]]).T).T
    return grasps


def _lift_on_springs(skill, yaw, stiffness=750.0):
    """One lift of ``skill`` on two arms joined by the pot, modelled in the pot's frame: as
    the handles take the weight the arms pull on them along the grasp line by an amount that
    grows with the square of the placement's yaw (like the OSC's compliance changing with the
    arms' configuration), and the squeeze changes by ``stiffness`` (N/m) times how far the
    coupling moves the tools apart. Returns the internal force's RMS, N."""
    p = skill.parameters
    local = np.tile([0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0], (2, 1))
    local[:, 1] = [-0.15, 0.15]
    features = skill.begin_lift(_grasps_at(yaw))
    for dmp, grasp in zip(skill.coupled.dmps, local, strict=True):
        dmp.start_y, dmp.start_yd = grasp, np.zeros(6)
        dmp.goal_y = np.concatenate([grasp[:3] + [0.0, 0.0, p.lift_m], grasp[3:]])
    n = skill.coupled.n_steps
    pull = (0.2 + 0.8 * yaw ** 2) * np.sin(np.pi * np.minimum(np.arange(n + 1) / (0.6 * n),
                                                              1.0)) ** 2
    pull[int(0.6 * n):] = 0.2 + 0.8 * yaw ** 2  # the weight held
    skill.ilc.begin_epoch()
    poses, squeezes = local.copy(), []
    for j in range(n + 1):
        apart = (poses[1, 1] - local[1, 1]) - (poses[0, 1] - local[0, 1])
        e = -pull[j] + stiffness * apart  # W1 - W2 along the line: the pull on arm 1 is -y
        wrench = np.zeros((2, 6))
        wrench[0, 1], wrench[1, 1] = e / 2.0, -e / 2.0
        squeezes.append(-e / 2.0)
        measurement = Measurement(j * skill.dt, poses.copy(), wrench)
        if j < n:
            poses = skill.ilc.step(measurement)
    skill.ilc.finish_epoch(measurement)
    skill.end_lift(features)
    return float(np.sqrt(np.mean(np.square(squeezes))))


def _learned_pull(skill, yaw):
    """RMS of the learned term's component along the grasp line (m) that the skill's placement
    fit gives a placement of ``yaw`` (rad) over the lift."""
    learned = skill.coupled.learned
    weights = skill.placement.predict([1.0, yaw, yaw ** 2])
    x = learned.phase(np.arange(skill.coupled.n_steps + 1) * skill.dt)
    return float(np.sqrt(np.mean((learned.features(x) @ weights.T)[:, 1] ** 2)))


def test_what_is_learned_over_placements_carries_over_to_a_new_one():
    """Trained on eight placements, the ILC's first lift at a yaw it has not seen squeezes
    less than half as much as a fresh ILC's first lift there, and the learned term grows with
    the yaw as the pull does (a single term for every placement could not)."""
    p = LiftParameters(lift_s=1.0, hold_s=0.5, lift_m=0.1)
    trained = LiftSkill("ilc", 0.05, p)
    for yaw in (0.0, 0.6, -0.6, 0.3, -0.3, 0.5, -0.1, 0.1):
        _lift_on_springs(trained, yaw)
    assert _learned_pull(trained, 0.6) > 1.3 * _learned_pull(trained, 0.0)
    fresh = LiftSkill("ilc", 0.05, p)
    fresh.placement_features(_grasps_at(0.0))  # the same reference yaw
    new = -0.55
    assert _lift_on_springs(trained, new) < 0.5 * _lift_on_springs(fresh, new)


def test_the_placement_fit_recovers_weights_linear_in_the_features():
    rng = np.random.default_rng(3)
    truth = rng.normal(size=(3, 2, 4))
    fit = PlacementFit((2, 4), 3, forgetting=0.9)
    first = np.array([1.0, 0.0, 0.0])
    fit.update(first, truth[0])
    np.testing.assert_allclose(fit.predict(first), truth[0], rtol=1e-2)  # the first in full
    for yaw in rng.uniform(-0.8, 0.8, 60):
        features = np.array([1.0, yaw, yaw ** 2])
        fit.update(features, np.tensordot(features, truth, axes=1))
    np.testing.assert_allclose(fit.coefficients, truth, atol=1e-3)


def test_the_placement_fit_refuses_misshapen_weights_before_changing():
    fit = PlacementFit((2, 4), 3, forgetting=0.9)
    with pytest.raises(InvalidInputError) as error:
        fit.update([1.0, 0.0, 0.0], np.zeros((4, 2)))
    assert str(error.value) == "weights must have shape (2, 4), got (4, 2)"
    np.testing.assert_array_equal(fit.coefficients, 0.0)
    with pytest.raises(InvalidInputError) as error:
        PlacementFit((2, 4), 3, forgetting=1.5)
    assert str(error.value) == "forgetting must be a number > 0 and <= 1, got 1.5"

"""RobosuitePlant: the Plant contract, measured wrenches against applied ones, validation."""

import numpy as np
import pytest

from comotion import InvalidInputError, UnknownNameError
from comotion.sim import check_plant, takes_poses
from comotion.sim.robosuite import RobosuitePlant

pytestmark = pytest.mark.robosuite


@pytest.fixture(scope="module")
def lift():
    plant = RobosuitePlant("TwoArmLift", ("Panda", "Panda"), seed=3)
    yield plant
    plant.close()


def _centre(plant):
    low, high = plant.workspace
    return (low + high) / 2.0


def test_check_plant_passes_on_two_pandas(lift):
    assert takes_poses(lift)
    check_plant(lift)


@pytest.mark.slow
@pytest.mark.parametrize(("task", "robots", "configuration"), [
    ("TwoArmLift", ("Sawyer", "UR5e"), "opposed"),
    ("TwoArmPegInHole", ("Panda", "Panda"), "parallel"),
    ("TwoArmHandover", ("IIWA", "Kinova3"), "opposed"),
])
def test_check_plant_passes_on_other_tasks_arms_and_configurations(task, robots, configuration):
    plant = RobosuitePlant(task, robots, configuration=configuration, seed=0)
    try:
        check_plant(plant, n_steps=2)
    finally:
        plant.close()


def test_reset_places_the_tools_at_the_pose(lift):
    target = _centre(lift) + [[0.05, 0.0, -0.05], [-0.05, 0.0, 0.05]]
    down = np.array([[0.0, 1.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]])  # tool z pointing down
    m = lift.reset(target, orientations=down)
    assert m.t == 0.0
    assert np.all(np.linalg.norm(m.position - target, axis=1) < 0.015)
    dots = np.abs(np.sum(m.extra["orientation"] * down, axis=1))
    assert np.all(2.0 * np.degrees(np.arccos(np.clip(dots, 0, 1))) < 5.0)


def test_the_measured_wrench_is_the_applied_external_one(lift):
    """A force pushed onto arm 0's gripper (at its centre of mass) is what the plant measures,
    in the world frame, with the gripper's weight tared; arm 1 measures nothing."""
    m = lift.reset(_centre(lift))
    body = lift._ft_bodies[0]
    applied = np.array([3.0, -4.0, -10.0])
    lift.data.xfrc_applied[body, :3] = applied
    try:
        for _ in range(30):
            m = lift.step(m.extra["target_3d"])
    finally:
        lift.data.xfrc_applied[body] = 0.0
    np.testing.assert_allclose(m.force[0], applied, atol=0.05)
    np.testing.assert_allclose(m.force[1], 0.0, atol=0.05)
    lever = lift.data.xipos[body] - lift.data.site_xpos[lift._ft_sites[0]]
    np.testing.assert_allclose(m.extra["torque_3d"][0], np.cross(lever, applied), atol=0.01)


def test_a_free_gripper_at_rest_measures_no_wrench():
    plant = RobosuitePlant("TwoArmLift", ("Panda", "Panda"), seed=3)  # grippers never closed
    try:
        m = plant.reset(_centre(plant))
        for _ in range(20):  # the reset's last motion dies out (its inertia is not tared)
            m = plant.step(m.extra["target_3d"])
        np.testing.assert_allclose(m.force, 0.0, atol=0.1)
        np.testing.assert_allclose(m.extra["torque_3d"], 0.0, atol=0.01)
    finally:
        plant.close()


def test_extra_holds_the_task_objects_reward_and_success(lift):
    m = lift.new_episode()
    assert set(m.extra["objects"]) == {"pot"}
    assert {"pot/handle0", "pot/handle1"} <= set(m.extra["sites"])
    pot = m.extra["objects"]["pot"]
    np.testing.assert_allclose(np.linalg.norm(pot[3:]), 1.0)
    np.testing.assert_allclose(m.extra["object_position"], pot[:3])
    assert m.extra["reward"] == 0.0
    assert m.extra["success"] is False
    assert m.extra["gripper_closed"].tolist() == [False, False]


def test_grip_closes_the_gripper_over_the_next_steps(lift):
    m = lift.reset(_centre(lift))
    lift.grip(0, True)
    for _ in range(10):
        m = lift.step(m.extra["target_3d"])
    assert m.extra["gripper_closed"].tolist() == [True, False]
    open_width = np.abs(lift.env._observables["robot1_gripper_qpos"].obs).sum()
    closed_width = np.abs(lift.env._observables["robot0_gripper_qpos"].obs).sum()
    assert closed_width < 0.5 * open_width


def test_new_episodes_draw_new_object_poses_reproducibly():
    def pots(seed):
        plant = RobosuitePlant("TwoArmLift", ("Panda", "Panda"), seed=seed)
        try:
            return [plant.new_episode().extra["object_position"][:2] for _ in range(2)]
        finally:
            plant.close()

    first, again = pots(5), pots(5)
    np.testing.assert_array_equal(first, again)
    assert not np.allclose(first[0], first[1])


def test_step_before_a_reset_says_so():
    plant = RobosuitePlant("TwoArmLift", ("Panda", "Panda"))
    try:
        with pytest.raises(InvalidInputError) as error:
            plant.step(np.zeros((2, 3)))
        assert str(error.value) == ("reset(position) or new_episode() must be called before "
                                    "step(command)")
    finally:
        plant.close()


def test_bad_commands_change_nothing_and_name_the_problem(lift):
    m = lift.reset(_centre(lift))
    outside = m.position.copy()
    outside[1, 2] = 5.0
    with pytest.raises(InvalidInputError) as error:
        lift.step(outside)
    low, high = lift.workspace
    assert str(error.value) == (
        f"command for arm 1 (Panda) is outside its workspace [{low[1].tolist()}, "
        f"{high[1].tolist()}] m, got {np.round(outside[1], 4).tolist()}")
    with pytest.raises(InvalidInputError) as error:
        lift.step(m.position, orientations=[[1.0, 0, 0, 0], [2.0, 0, 0, 0]])
    assert str(error.value) == ("orientations for arm 1 (Panda) must be a unit quaternion "
                                "(qw, qx, qy, qz), got norm 2")
    with pytest.raises(InvalidInputError) as error:
        lift.step(m.position, joints=np.full((2, 7), 10.0))
    assert str(error.value).startswith("joints for arm 0 (Panda) joint 0 must be within its "
                                       "limits [")
    with pytest.raises(InvalidInputError) as error:
        lift.grip(2, True)
    assert str(error.value) == "arm must be an integer >= 0 and <= 1, got 2"
    assert lift.time == m.t  # nothing moved


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"task": "TwoArmTransport"}, "unknown task 'TwoArmTransport'; valid tasks: TwoArmLift, "
     "TwoArmPegInHole, TwoArmHandover"),
    ({"robots": ("Panda", "Baxter")}, "unknown robot 'Baxter'; valid robots: Panda, Sawyer, "
     "IIWA, UR5e, Kinova3, Jaco"),
    ({"configuration": "bimanual"}, "unknown configuration 'bimanual'; valid configurations: "
     "parallel, opposed"),
])
def test_unknown_names_list_the_valid_ones(kwargs, message):
    with pytest.raises(UnknownNameError) as error:
        RobosuitePlant(**kwargs)
    assert str(error.value) == message


def test_joint_targets_need_arms_of_equal_joint_counts():
    plant = RobosuitePlant("TwoArmLift", ("Panda", "UR5e"))
    try:
        m = plant.new_episode()
        with pytest.raises(InvalidInputError) as error:
            plant.step(m.position, joints=np.zeros((2, 7)))
        assert str(error.value) == ("joints targets need arms with equal joint counts, got "
                                    "Panda (7) and UR5e (6)")
    finally:
        plant.close()


def test_a_diverged_simulation_ends_the_episode_with_the_reason():
    """MuJoCo resets a state whose accelerations blow up and carries on; the plant must not
    score that jump back to the start posture as part of the episode."""
    from comotion import ConvergenceError

    plant = RobosuitePlant("TwoArmLift", ("Panda", "Panda"), seed=1)
    try:
        m = plant.new_episode()
        plant.data.qvel[:] = 1e12  # far beyond anything integrable in one period
        with pytest.raises(ConvergenceError, match=r"^the simulation diverged \(bad "):
            plant.step(m.position, orientations=m.extra["orientation"])
        with pytest.raises(InvalidInputError):  # no step before a new episode
            plant.step(m.position, orientations=m.extra["orientation"])
    finally:
        plant.close()


def test_another_gripper_on_an_arm_and_the_refusals():
    plant = RobosuitePlant("TwoArmLift", ("UR5e", "Panda"), seed=0,
                           grippers=("Robotiq140Gripper", "default"))
    try:
        names = [type(r.gripper["right"]).__name__ for r in plant.env.robots]
        assert names == ["Robotiq140Gripper", "PandaGripper"]  # the Panda keeps its own
        assert plant.grippers == ("Robotiq140Gripper", "default")
    finally:
        plant.close()
    with pytest.raises(UnknownNameError) as error:
        RobosuitePlant("TwoArmLift", ("UR5e", "UR5e"), grippers=("Robotiq141Gripper", "default"))
    message = str(error.value)
    assert message.startswith("unknown gripper 'Robotiq141Gripper'; valid grippers: default, ")
    assert "Robotiq140Gripper, Robotiq85Gripper" in message
    with pytest.raises(InvalidInputError) as error:
        RobosuitePlant("TwoArmPegInHole", ("Panda", "Panda"), grippers=("default", "default"))
    assert str(error.value) == ("TwoArmPegInHole takes no grippers (robosuite fixes the peg and "
                                "the plate to the hands), got ['default', 'default']")
    with pytest.raises(InvalidInputError) as error:
        RobosuitePlant("TwoArmLift", ("Panda", "Panda"), grippers="PandaGripper")
    assert str(error.value) == "grippers must be two gripper names, got 'PandaGripper'"

"""Grasp geometry measured from robosuite's grippers in the live model, the grasp chosen from
it, and a lift with an IIWA (Robotiq 140 gripper) whose pads now close on the pot's handle bar
(its pads lie 3 cm above its grip site: a grip site on the bar held it by the pads' edges); the
open gripper's shape, the approach height it needs over the pot and the outer tracking loop
that takes a Sawyer as arm 1 onto its grasp."""

import numpy as np
import pytest
import pytransform3d.rotations as pr

from comotion import InvalidInputError
from comotion.plant import Measurement
from comotion.sim.robosuite import RobosuitePlant
from comotion.tasks.robosuite import (
    GraspGeometryError,
    GripperGeometry,
    LiftSkill,
    TrackingCorrection,
    choose_grasp,
    clearance_height,
    measure_gripper,
    pad_gap,
    pot_handle_parts,
    tilt_deg,
)

pytestmark = pytest.mark.robosuite

DOWN = np.array([0.0, 0.0, -1.0])


@pytest.fixture(scope="module")
def plant():
    """An IIWA (Robotiq 140 gripper) as arm 0 beside a Panda (Panda gripper) as arm 1."""
    plant = RobosuitePlant("TwoArmLift", ("IIWA", "Panda"), seed=1)
    plant.new_episode()
    yield plant
    plant.close()


def test_two_grippers_measured_from_the_live_model_without_moving_it(plant):
    before = plant.data.qpos.copy()
    robotiq, panda = measure_gripper(plant, 0), measure_gripper(plant, 1)
    np.testing.assert_array_equal(plant.data.qpos, before)  # a scratch copy closed
    assert (robotiq.gripper, panda.gripper) == ("Robotiq140Gripper", "PandaGripper")
    for geometry in (robotiq, panda):
        assert np.linalg.norm(geometry.pad_axis) == pytest.approx(1.0)
        assert abs(geometry.pad_axis[2]) < 0.02  # the pads close across the tool's z axis
        assert geometry.closed_width_m < 0.003  # the fingers close on each other
    assert 0.070 < panda.open_width_m < 0.085
    assert 0.115 < robotiq.open_width_m < 0.135
    # the Panda's pads slide straight, just above the grip site; the Robotiq's linkage
    # carries its pads 3 cm above the grip site open and swings them 5-10 mm down as it closes
    np.testing.assert_allclose(panda.centres_m[:, 2], panda.centres_m[0, 2], atol=1e-4)
    assert -0.005 < panda.centres_m[0, 2] < 0.0
    assert -0.035 < robotiq.centres_m[0, 2] < -0.025
    assert 0.005 < robotiq.centres_m[-1, 2] - robotiq.centres_m[0, 2] < 0.012
    # robosuite ramps both grippers' commands from open to closed over 10 periods
    assert (robotiq.closing_periods, panda.closing_periods) == (10, 10)
    # the open gripper's shape: the Panda's fingertips 12.5 mm beyond its grip site, the
    # Robotiq's 5.6 mm; the Robotiq's open fingers reach 75 mm from the tool's axis
    assert 0.010 < panda.finger_depth_m < 0.015
    assert 0.003 < robotiq.finger_depth_m < 0.008
    for geometry, reach in ((panda, (0.05, 0.065)), (robotiq, (0.07, 0.08))):
        fingers = geometry.open_extent_m[geometry.open_extent_m[:, 1] > -0.02]
        assert reach[0] < fingers[:, 0].max() < reach[1]
    assert measure_gripper(plant, 0) is robotiq  # measured once per gripper


def test_the_pads_midpoint_goes_on_the_bar_and_the_fingers_close_across_it(plant):
    geometry = measure_gripper(plant, 0)
    bar = pot_handle_parts(plant, 0)[0]
    start = plant.measure().extra["orientation"][0]
    choice = choose_grasp(geometry, pot_handle_parts(plant, 0), DOWN, start)
    assert choice.part.name == "handle bar"
    assert choice.part.width_m == pytest.approx(0.02)
    rotation = pr.matrix_from_quaternion(choice.pose[3:])
    np.testing.assert_allclose(rotation[:, 2], DOWN, atol=1e-9)
    assert abs(rotation @ geometry.pad_axis @ bar.closing) == pytest.approx(1.0, abs=1e-3)
    midpoint = choice.pose[:3] + rotation @ geometry.centre_at(bar.width_m)
    np.testing.assert_allclose(midpoint, bar.centre, atol=1e-9)


def test_a_gripper_that_closes_wider_than_every_part_is_refused(plant):
    # the widths robosuite's Robotiq 85 reaches (its own links stop its fingers 56 mm apart)
    geometry = GripperGeometry("Robotiq85Gripper", np.array([1.0, 0.0, 0.0]),
                               np.array([0.106, 0.0557]), np.zeros((2, 3)), 0.033)
    with pytest.raises(GraspGeometryError) as error:
        choose_grasp(geometry, pot_handle_parts(plant, 0), DOWN, np.array([0.0, 1.0, 0.0, 0.0]))
    assert str(error.value) == (
        "the Robotiq85Gripper cannot hold any part offered: its pads open to 106.0 mm and close "
        "to 55.7 mm (a part must be at least 4 mm wider than closed and 10 mm narrower than "
        "open); offered: handle bar 20.0 mm, handle's side bars, from outside 110.0 mm")
    with pytest.raises(InvalidInputError) as error:
        choose_grasp(geometry, [], DOWN, np.array([1.0, 0.0, 0.0, 0.0]))
    assert str(error.value) == "parts must name at least one part to grasp"
    with pytest.raises(InvalidInputError) as error:
        pot_handle_parts(plant, 2)
    assert str(error.value) == "handle must be 0 or 1, got 2"
    with pytest.raises(InvalidInputError):
        measure_gripper(plant, True)


def test_an_iiwa_beside_a_panda_lifts_the_pot_its_pads_on_the_bar(plant):
    skill = LiftSkill("ilc", plant.dt)
    seen = {"n": 0}

    def on_step(m):
        seen["n"] += 1
        if m.extra["gripper_closed"].all() and "closed" not in seen:
            seen["closed"] = seen["n"]  # the grasp's first period (15 in all)
        if "closed" in seen and seen["n"] == seen["closed"] + 14:
            env = plant.env
            seen["held"] = [env._check_grasp(gripper=env.robots[arm].gripper["right"],
                                             object_geoms=getattr(env.pot, f"handle{arm}_geoms"))
                            for arm in range(2)]
            seen["gaps"] = [pad_gap(plant, arm) for arm in range(2)]
            rotations = [pr.matrix_from_quaternion(q) for q in m.extra["orientation"]]
            seen["off_bar"] = [np.linalg.norm(m.position[arm] + rotations[arm]
                                              @ plant.pad_offsets()[arm]
                                              - pot_handle_parts(plant, arm)[0].centre)
                               for arm in range(2)]

    trace = skill.run_episode(plant, on_step)
    assert seen["held"] == [True, True]  # robosuite's check: both pads of each on its bar
    assert seen["gaps"][1] == pytest.approx(0.02, abs=0.001)  # the Panda's on the 20 mm bar
    # the pads' midpoint at the bar's centre (the grip site on the bar: 22 mm for the Robotiq)
    assert max(seen["off_bar"]) < 0.01
    assert trace.success
    assert tilt_deg(trace.object_poses[:, 3:]).max() < 30.0


def test_the_lift_refuses_a_ur5e_whose_robotiq_85_stops_wider_than_the_bar():
    plant = RobosuitePlant("TwoArmLift", ("UR5e", "Panda"), seed=1)
    try:
        plant.new_episode()
        robotiq = measure_gripper(plant, 0)
        # robosuite's Robotiq 85 model: its own links collide 55 mm apart
        assert 0.100 < robotiq.open_width_m < 0.110 and 0.050 < robotiq.closed_width_m < 0.060
        with pytest.raises(GraspGeometryError) as error:
            LiftSkill("ilc", plant.dt).run_episode(plant)
        assert str(error.value).startswith(
            f"the Robotiq85Gripper cannot hold any part offered: its pads open to "
            f"{1000 * robotiq.open_width_m:.1f} mm and close to "
            f"{1000 * robotiq.closed_width_m:.1f} mm")
        assert str(error.value).endswith(
            "offered: handle bar 20.0 mm, handle's side bars, from outside 110.0 mm")
    finally:
        plant.close()


def test_the_clearance_height_keeps_each_corner_over_the_boxes_it_passes():
    # one corner 10 mm beyond the grip site at 50 mm from the axis, one 20 mm above at 100 mm
    geometry = GripperGeometry("G", np.array([1.0, 0.0, 0.0]), np.array([0.1, 0.0]),
                               np.zeros((2, 3)), 0.02,
                               open_extent_m=np.array([[0.05, 0.01], [0.1, -0.02]]))
    box = np.concatenate([[0.0, 0.0, 0.9], np.eye(3).ravel(), [0.01, 0.05, 0.01]])[None]
    start, goal = np.array([-0.3, 0.0, 1.0]), np.array([0.0, 0.0, 1.0])
    # over the box's top (0.91 m), each corner 1 cm clear: 0.93 for the fingertip corner
    assert clearance_height(geometry, start, goal, box) == pytest.approx(0.93)
    # a move ending 8 cm beside the box passes it with the far corner only
    assert clearance_height(geometry, start, np.array([-0.09, 0.0, 1.0]), box) == (
        pytest.approx(0.91 + 0.01 - 0.02))
    assert clearance_height(geometry, start, np.array([-0.2, 0.0, 1.0]), box) == -np.inf


def test_the_iiwa_pre_grasp_keeps_its_open_fingers_off_the_pot_until_it_closes():
    """Two IIWAs start with their tools about 2 cm below the handles' tops, 11 cm from them:
    a straight reach to the pre-grasp swept a handle with the open fingers' tips (arm 0 from
    period 12 on in this placement); they rise first, to the height the measured fingers
    need, and touch the pot only once the grasp begins."""
    plant = RobosuitePlant("TwoArmLift", ("IIWA", "IIWA"), seed=7)
    try:
        model = plant.model
        pot = {model.geom(g).id for g in plant.env.pot.contact_geoms}
        grippers = [{model.geom(g).id for g in r.gripper["right"].contact_geoms}
                    for r in plant.env.robots]
        touched = []

        def on_step(m):
            if m.extra["gripper_closed"].any():
                return
            for c in plant.data.contact[:plant.data.ncon]:
                pair = {int(c.geom1), int(c.geom2)}
                touched.extend(arm for arm in range(2) if pair & pot and pair & grippers[arm])

        trace = LiftSkill("ilc", plant.dt).run_episode(plant, on_step)
        assert touched == []
        assert trace.success
    finally:
        plant.close()


def test_the_tracking_loop_takes_a_sawyer_arm_1_to_its_grasp_target():
    """As arm 1 the Sawyer's OSC leaves its tool 4-7 cm off a still target; the lift's outer
    loop integrates the error at rest, above the handle and at the grasp pose, to under 3 mm
    (robosuite's grasp check then holds, and the pot is lifted)."""
    plant = RobosuitePlant("TwoArmLift", ("Panda", "Sawyer"), seed=7)
    try:
        errors = []
        trace = LiftSkill("ilc", plant.dt).run_episode(
            plant, lambda m: errors.append(np.linalg.norm(m.extra["target_3d"][1]
                                                          - m.position[1])))
        reach_end = 40  # no rise: the Sawyer and the Panda start above the handles
        assert errors[reach_end] > 0.04  # no correction yet (the offsets start at zero)
        assert trace.task_measures["tracking_error_m"] < 0.003
        assert trace.success
    finally:
        plant.close()


def _measurement(position, force):
    return Measurement(0.0, np.asarray(position, float), np.asarray(force, float), {})


def test_the_tracking_correction_integrates_a_steady_error_only_at_rest_and_free():
    tracking = TrackingCorrection(n_agents=2, gain=0.5, bound_m=0.05, window=3)
    target = np.tile([0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0], (2, 1))
    still = [[0.0, 0.02, 1.0], [0.0, -0.1, 1.0]]  # 2 cm and 10 cm short, at rest
    for _ in range(3):
        tracking.update(target, _measurement(still, np.zeros((2, 3))))
    # integrated once the window is full; arm 1's offset bounded at 5 cm
    np.testing.assert_allclose(tracking.offsets, [[0.0, -0.01, 0.0], [0.0, 0.05, 0.0]])
    np.testing.assert_allclose(tracking.corrected(target)[:, :3],
                               [[0.0, -0.01, 1.0], [0.0, 0.05, 1.0]])
    # in contact (3 N on arm 0), nothing is added to its offset
    tracking.update(target, _measurement(still, [[3.0, 0.0, 0.0], [0.0, 0.0, 0.0]]))
    np.testing.assert_allclose(tracking.offsets[0], [0.0, -0.01, 0.0])
    # a tool moving (here 4 cm in a period) is not integrated either
    tracking.update(target, _measurement([[0.0, 0.06, 1.0], [0.0, -0.1, 1.0]], np.zeros((2, 3))))
    np.testing.assert_allclose(tracking.offsets[0], [0.0, -0.01, 0.0])
    tracking.freeze()
    for _ in range(4):
        tracking.update(target, _measurement(still, np.zeros((2, 3))))
    np.testing.assert_allclose(tracking.offsets[0], [0.0, -0.01, 0.0])
    with pytest.raises(InvalidInputError, match=r"^gain must be a number > 0 and <= 1, got 0\.0$"):
        TrackingCorrection(gain=0.0)
    offsets = tracking.offsets.copy()
    with pytest.raises(InvalidInputError, match=r"^poses must have shape \(2, 7\), got \(1, 7\)$"):
        tracking.update(target[:1], _measurement(still, np.zeros((2, 3))))
    np.testing.assert_array_equal(tracking.offsets, offsets)  # nothing changed
    with pytest.raises(InvalidInputError, match=r"^tolerance_m must be a number > 0, got -1\.0$"):
        tracking.settled(target, -1.0)

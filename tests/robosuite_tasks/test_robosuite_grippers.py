"""Grasp geometry measured from robosuite's grippers in the live model, the grasp chosen from
it, and a lift with an IIWA (Robotiq 140 gripper) whose pads now close on the pot's handle bar
(its pads lie 3 cm above its grip site: a grip site on the bar held it by the pads' edges)."""

import numpy as np
import pytest
import pytransform3d.rotations as pr

from comotion import InvalidInputError
from comotion.sim.robosuite import RobosuitePlant
from comotion.tasks.robosuite import (
    GraspGeometryError,
    GripperGeometry,
    LiftSkill,
    choose_grasp,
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
    grasp_end = 40 + 20 + 15  # the reach's, the descent's and the grasp's periods
    seen = {"n": 0}

    def on_step(m):
        seen["n"] += 1
        if seen["n"] == grasp_end:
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

"""The Cartesian impedance controller tracks commanded tool orientations (full pose targets)."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pybullet_data
import pytest
from scipy.spatial.transform import Rotation

from comotion import InvalidInputError
from comotion.sim.mujoco import MujocoPlant

PANDA = Path(pybullet_data.getDataPath()) / "franka_panda"
YAW_DEG = 20.0
ANGLE_TOLERANCE_DEG = 1.0  # tool orientation from the commanded one after settling
POSITION_TOLERANCE_M = 3e-3  # the tool tip stays at its commanded position while it turns


def _panda_scene(folder: Path) -> Path:
    """The Franka Panda arms of tests/sim/test_scenes.py, without the stick they hold there (a
    stick welded to both tools would forbid turning them independently)."""
    arms = "".join(f"""
[[arms]]
name = "{name}"
model = "{PANDA / 'panda.urdf'}"
position = [0.0, {y}, 0.0]
end_effector = "panda_grasptarget"
home = [0.5, {y - np.sign(y) * 0.05}, 0.45]
ik_seed = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
gains = {{ stiffness = 1000.0, damping = 60.0 }}
""" for name, y in (("left", 0.35), ("right", -0.35)))
    path = folder / "pandas.toml"
    path.write_text(f"""
description = "two Franka Panda arms (pybullet_data URDF), free tools"
tool_rotation = [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]]
[workspace]
low = [0.3, -0.6, 0.3]
high = [0.8, 0.6, 0.9]
{arms}
""", encoding="utf-8")
    return path


def _yawed(plant: MujocoPlant, degrees: np.ndarray | list[float]) -> np.ndarray:
    """The scene's tool orientation turned about the world vertical by ``degrees`` per arm."""
    scene = Rotation.from_matrix(plant.scene.rotation())
    turns = Rotation.from_euler("z", np.reshape(degrees, (-1, 1)), degrees=True)
    return (turns * scene).as_quat(scalar_first=True)


def _angles_deg(measured: np.ndarray, target: np.ndarray) -> np.ndarray:
    error = Rotation.from_quat(target, scalar_first=True) * Rotation.from_quat(
        measured, scalar_first=True).inv()
    return np.degrees(error.magnitude())


def _track_yaw(plant: MujocoPlant, yaws: list[float]) -> tuple[np.ndarray, np.ndarray]:
    home = np.array(plant.scene.home)
    start = plant.reset(home)
    target = _yawed(plant, yaws)
    for k in range(300):  # a 0.5 s ramp of the yaw, then 1 s holding
        ramp = min(1.0, (k + 1) / 100)
        measurement = plant.step(home, orientations=_yawed(plant, np.multiply(yaws, ramp)))
    np.testing.assert_allclose(measurement.extra["target_orientation"], target, atol=1e-9)
    assert np.max(np.abs(measurement.position - start.position)) < POSITION_TOLERANCE_M
    return measurement.extra["orientation"], target


def test_lwr_tool_reaches_a_commanded_yaw_of_20_degrees() -> None:
    plant = MujocoPlant("table-contact")
    # clockwise: at home the LWR's last joint is 7 degrees from its limit the other way round
    measured, target = _track_yaw(plant, [-YAW_DEG] * plant.n_agents)
    start = _angles_deg(measured, _yawed(plant, [0.0] * plant.n_agents))
    assert np.all(_angles_deg(measured, target) < ANGLE_TOLERANCE_DEG)
    assert np.all(np.abs(start - YAW_DEG) < ANGLE_TOLERANCE_DEG)  # it did turn by 20 degrees


def test_panda_tools_reach_opposite_commanded_yaws(tmp_path: Path) -> None:
    plant = MujocoPlant(_panda_scene(tmp_path), package_paths=[PANDA])
    measured, target = _track_yaw(plant, [YAW_DEG, -YAW_DEG])
    assert np.all(_angles_deg(measured, target) < ANGLE_TOLERANCE_DEG)


def test_position_only_steps_keep_the_scene_orientation_and_a_reset_restores_it() -> None:
    plant = MujocoPlant("table-contact")
    home = np.array(plant.scene.home)
    plant.reset(home, orientations=_yawed(plant, [10.0]))
    np.testing.assert_allclose(plant.target_rotation[0],
                               Rotation.from_quat(_yawed(plant, [10.0])[0],
                                                  scalar_first=True).as_matrix(), atol=1e-9)
    plant.step(home)  # no orientation: keeps the last one
    assert _angles_deg(plant.measure().extra["target_orientation"], _yawed(plant, [10.0]))[0] < 1e-6
    plant.reset(home)
    np.testing.assert_allclose(plant.target_rotation[0], plant.scene.rotation(), atol=1e-12)


def test_joint_targets_set_the_null_space_posture() -> None:
    plant = MujocoPlant("table-contact")
    home = np.array(plant.scene.home)
    plant.reset(home)
    posture = plant.posture
    assert posture.shape == (1, plant.n_joints)
    plant.step(home, joints=posture + 0.05)
    np.testing.assert_allclose(plant.posture, posture + 0.05)


def test_bad_pose_targets_are_refused_before_anything_moves() -> None:
    plant = MujocoPlant("table-contact")
    home = np.array(plant.scene.home)
    plant.reset(home)
    before = plant.measure().extra["joint_position"].copy()
    with pytest.raises(InvalidInputError) as info:
        plant.step(home, orientations=[[2.0, 0.0, 0.0, 0.0]])
    assert str(info.value) == (f"orientations for arm {plant.scene.arms[0].name!r} must be a unit "
                               "quaternion (qw, qx, qy, qz), got norm 2")
    with pytest.raises(InvalidInputError, match=r"orientations must have shape \(1, 4\)"):
        plant.step(home, orientations=[[1.0, 0.0, 0.0]])
    with pytest.raises(InvalidInputError,
                       match=r"^joints for arm '\w+' joint '\w+/\w+' must be within"):
        plant.step(home, joints=np.full((1, plant.n_joints), 100.0))
    np.testing.assert_array_equal(plant.measure().extra["joint_position"], before)


def test_joint_targets_by_differential_ik_put_the_tool_at_the_pose() -> None:
    plant = MujocoPlant("table-contact")
    home = np.array(plant.scene.home)
    plant.reset(home)
    target = home + [[0.05, -0.04, -0.03]]
    orientation = _yawed(plant, [-15.0])
    joints = plant.joint_targets(target, orientation)
    before = plant.measure().extra["joint_position"]
    assert np.max(np.abs(joints - before)) < 0.6  # the current branch, not a far solution
    data = mujoco.MjData(plant.model)
    data.qpos[plant.arms[0].qpos] = joints[0]
    mujoco.mj_kinematics(plant.model, data)
    site = plant.arms[0].site
    np.testing.assert_allclose(data.site_xpos[site], target[0], atol=1e-5)
    np.testing.assert_allclose(data.site_xmat[site].reshape(3, 3),
                               Rotation.from_quat(orientation[0], scalar_first=True).as_matrix(),
                               atol=1e-5)
    for _ in range(300):  # commanded in joint space: pose and posture together
        measurement = plant.step(target, orientation, joints=joints)
    np.testing.assert_allclose(measurement.extra["joint_position"], joints, atol=0.02)
    assert np.max(np.abs(measurement.position - target)) < POSITION_TOLERANCE_M

"""Inverse kinematics with no hand-picked seed: third-party arms, reachable and unreachable."""

from __future__ import annotations

import re
from collections.abc import Callable
from pathlib import Path

import mujoco
import numpy as np
import pytest

from comotion import ConvergenceError, InvalidInputError
from comotion.sim.mujoco import MujocoPlant, ik_solution, solve_ik

REACH_TOLERANCE_M = 3e-3  # tool tip from home after the reset's settling


@pytest.mark.parametrize("arm", ["iiwa", "panda", "ur5e"])
def test_third_party_arms_reach_home_without_a_seed(
        third_party_scene: Callable[..., Path], arm: str) -> None:
    plant = MujocoPlant(third_party_scene(arm, bar=False))
    assert all(a.ik_seed is None for a in plant.scene.arms)
    home = np.array(plant.scene.home)
    measurement = plant.reset(home)
    for _ in range(40):
        measurement = plant.step(home)
    np.testing.assert_allclose(measurement.position, home, atol=REACH_TOLERANCE_M)
    assert np.all(measurement.extra["joint_limit_margin"] > 0.0)
    assert np.max(np.abs(measurement.extra["joint_velocity"])) < 0.05  # holding still


def _random_poses(plant: MujocoPlant, n: int, seed: int
                  ) -> list[tuple[np.ndarray, np.ndarray]]:
    """Tool poses of random joint angles within the limits: reachable by construction."""
    arm, data = plant.arms[0], mujoco.MjData(plant.model)
    rng = np.random.default_rng(seed)
    low = np.where(np.isfinite(arm.joint_low), arm.joint_low, -np.pi)
    high = np.where(np.isfinite(arm.joint_high), arm.joint_high, np.pi)
    poses = []
    for _ in range(n):
        data.qpos[arm.qpos] = rng.uniform(low, high)
        mujoco.mj_kinematics(plant.model, data)
        poses.append((data.site_xpos[arm.site].copy(),
                      data.site_xmat[arm.site].reshape(3, 3).copy()))
    return poses


@pytest.mark.parametrize("arm", ["iiwa", "ur5e"])
def test_every_reachable_pose_is_solved_without_a_seed(
        third_party_scene: Callable[..., Path], arm: str) -> None:
    plant = MujocoPlant(third_party_scene(arm, bar=False))
    handles = plant.arms[0]
    for target, rotation in _random_poses(plant, 12, seed=3):
        data = mujoco.MjData(plant.model)
        q = solve_ik(plant.model, data, handles, target, rotation)
        assert np.all(q >= handles.joint_low) and np.all(q <= handles.joint_high)
        np.testing.assert_allclose(data.site_xpos[handles.site], target, atol=1e-5)
        np.testing.assert_allclose(data.site_xmat[handles.site].reshape(3, 3), rotation,
                                   atol=1e-5)


def test_the_solution_is_deterministic(third_party_scene: Callable[..., Path]) -> None:
    plant = MujocoPlant(third_party_scene("panda", bar=False))
    target, rotation = _random_poses(plant, 1, seed=5)[0]
    runs = [ik_solution(plant.model, mujoco.MjData(plant.model), plant.arms[0], target,
                        rotation) for _ in range(2)]
    assert runs[0].converged and runs[0].starts == runs[1].starts
    np.testing.assert_array_equal(runs[0].joints, runs[1].joints)


def test_a_converged_seed_is_kept(third_party_scene: Callable[..., Path]) -> None:
    plant = MujocoPlant(third_party_scene("iiwa", bar=False))
    arm = plant.arms[0]
    target, rotation = _random_poses(plant, 1, seed=11)[0]
    near = ik_solution(plant.model, mujoco.MjData(plant.model), arm, target, rotation)
    seeded = ik_solution(plant.model, mujoco.MjData(plant.model), arm, target, rotation,
                         near.joints + 0.01)
    assert seeded.starts == 1 and seeded.converged  # the seed's branch, not another start's
    np.testing.assert_allclose(seeded.joints, near.joints, atol=1e-3)


def test_an_unreachable_target_names_the_residual_and_the_nearest_point(
        third_party_scene: Callable[..., Path]) -> None:
    plant = MujocoPlant(third_party_scene("ur5e", bar=False))
    arm = plant.arms[0]
    with pytest.raises(ConvergenceError) as info:
        solve_ik(plant.model, mujoco.MjData(plant.model), arm, np.array([2.0, 0.3, 0.5]),
                 plant.scene.rotation())
    message = str(info.value)
    match = re.fullmatch(
        r"target \[2\.0, 0\.3, 0\.5\] of arm 'left' is out of reach within the joint limits: "
        r"none of 33 IK starts reached it \(smallest pose error (\S+): (\S+) m, (\S+) rad; "
        r"nearest tool position found \[(\S+), (\S+), (\S+)\] m\)", message)
    assert match is not None, message
    nearest = np.array([float(v) for v in match.groups()[3:]])
    # the UR5e reaches about 0.85 m from its shoulder (0.16 m above its base at y = 0.3):
    # the nearest point lies towards the target, at the edge of that reach
    shoulder = np.array([0.0, 0.3, 0.163])
    assert 0.75 < np.linalg.norm(nearest - shoulder) < 0.95
    assert nearest[0] > 0.7
    assert float(match.group(2)) == pytest.approx(np.linalg.norm(nearest - [2.0, 0.3, 0.5]),
                                                  abs=2e-3)


def test_bad_ik_input_is_refused(third_party_scene: Callable[..., Path]) -> None:
    plant = MujocoPlant(third_party_scene("ur5e", bar=False))
    data = mujoco.MjData(plant.model)
    with pytest.raises(InvalidInputError) as info:
        solve_ik(plant.model, data, plant.arms[0], np.zeros(3), np.eye(3), np.zeros(7))
    assert str(info.value) == ("IK seed of arm 'left' must have one angle per joint (6), "
                               "got (7,)")
    with pytest.raises(InvalidInputError) as info:
        solve_ik(plant.model, data, plant.arms[0], np.zeros(2), np.eye(3))
    assert str(info.value) == ("IK target must be a position (3,) and a rotation (3, 3), "
                               "got shapes (2,) and (3, 3)")

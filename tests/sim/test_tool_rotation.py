"""Per-arm tool orientation: each arm's ``tool_rotation``, the scene's as every arm's default."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from comotion import InvalidInputError
from comotion.sim.mujoco import SCENES, MujocoPlant, describe_scene, load_scene

STICK = (SCENES / "stick.toml").read_text().replace("../assets/", f"{SCENES.parent / 'assets'}/")
FORWARD = [[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]]  # tool z along world +x
TILTED = [[0.0, -0.5, 0.8660254037844386], [0.0, 0.8660254037844386, 0.5], [-1.0, 0.0, 0.0]]


def _scene(tmp_path: Path, right_rotation: list[list[float]] | None) -> Path:
    text = STICK[:STICK.index("[[grasps]]")]  # two free arms, no stick held
    if right_rotation is not None:
        text = text.replace('home = [0.75, -0.4, 0.7]',
                            f'home = [0.75, -0.4, 0.7]\ntool_rotation = {right_rotation}')
    path = tmp_path / "two_arms.toml"
    path.write_text(text, encoding="utf-8")
    return path


def test_each_arm_holds_its_own_tool_rotation(tmp_path: Path) -> None:
    plant = MujocoPlant(_scene(tmp_path, TILTED))
    np.testing.assert_allclose(plant.scene.rotations(), [FORWARD, TILTED], atol=1e-12)
    np.testing.assert_allclose(plant.target_rotation, [FORWARD, TILTED], atol=1e-12)
    plant.reset(np.array(plant.scene.home))
    for _ in range(100):
        plant.step(np.array(plant.scene.home))
    tools = plant.data.site_xmat[[arm.site for arm in plant.arms]].reshape(-1, 3, 3)
    np.testing.assert_allclose(tools[0], FORWARD, atol=2e-3)
    np.testing.assert_allclose(tools[1], TILTED, atol=2e-3)  # turned 30 degrees about world z
    arms = describe_scene(plant.scene)["arms"]
    assert [a["tool_rotation"] for a in arms] == [FORWARD, TILTED]


def test_the_scene_rotation_stays_every_arm_default(tmp_path: Path) -> None:
    scene = load_scene(_scene(tmp_path, None))
    assert [arm.tool_rotation for arm in scene.arms] == [None, None]
    np.testing.assert_allclose(scene.rotations(), [FORWARD, FORWARD], atol=0.0)
    np.testing.assert_allclose(scene.rotation(), FORWARD, atol=0.0)


def test_a_bad_arm_tool_rotation_is_refused(tmp_path: Path) -> None:
    with pytest.raises(InvalidInputError) as info:
        load_scene(_scene(tmp_path, [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]]))
    assert str(info.value) == (
        f"scene file '{tmp_path / 'two_arms.toml'}': "
        "arm 'right' tool_rotation must be a 3x3 rotation matrix (rows), got "
        "[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]]")

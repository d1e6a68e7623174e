"""Scene files of two third-party arms (pybullet_data and airo-models URDFs) side by side."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import airo_models  # the test extra: UR3e and UR5e URDFs with OBJ meshes
import pybullet_data  # the test extra: KUKA iiwa and Franka Panda URDFs
import pytest

PYBULLET = Path(pybullet_data.getDataPath())
AIRO = Path(airo_models.__file__).resolve().parent / "arms"
# model, end effector, package path, home of the left arm (the right one mirrored in y), m
THIRD_PARTY_ARMS = {
    "iiwa": (PYBULLET / "kuka_iiwa" / "model.urdf", "lbr_iiwa_link_7", None, (0.45, 0.2, 0.4)),
    "panda": (PYBULLET / "franka_panda" / "panda.urdf", "panda_grasptarget",
              PYBULLET / "franka_panda", (0.45, 0.2, 0.4)),
    "ur5e": (AIRO / "ur5e" / "ur5e.urdf", "tool0", None, (0.45, 0.2, 0.4)),
    "ur3e": (AIRO / "ur3e" / "ur3e.urdf", "tool0", None, (0.3, 0.2, 0.3)),
}
BAR_MASS_KG = 0.3


def two_arm_scene(arm: str, *, bar: bool = True, collide: bool = True) -> str:
    """Two arms of model ``arm`` 0.6 m apart, tools down, optionally holding a bar along y
    (a capsule whose axis, its z, is turned onto the world y by its quaternion)."""
    model, tip, package, (x, y, z) = THIRD_PARTY_ARMS[arm]
    text = f"""
description = "two {arm} arms holding a bar"
tool_rotation = [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]]
package_paths = [{'' if package is None else f'"{package}"'}]
[workspace]
low = [{x - 0.1:.3f}, -0.3, {z - 0.1:.3f}]
high = [{x + 0.1:.3f}, 0.3, {z + 0.15:.3f}]
"""
    for name, side in (("left", 1.0), ("right", -1.0)):
        text += f"""
[[arms]]
name = "{name}"
model = "{model}"
position = [0.0, {side * 0.3}, 0.0]
end_effector = "{tip}"
home = [{x}, {side * y}, {z}]
"""
    if bar:
        text += f"""
[[objects]]
name = "bar"
shape = "capsule"
size = [0.015, {y + 0.02:.3f}]
position = [{x}, 0.0, {z}]
quaternion = [0.7071068, 0.7071068, 0.0, 0.0]
mass = {BAR_MASS_KG}
free = true
collide = {str(collide).lower()}
sites = {{ bar_left = [0.0, 0.0, {-y}], bar_right = [0.0, 0.0, {y}] }}
[[grasps]]
arm = "left"
object = "bar"
site = "bar_left"
[[grasps]]
arm = "right"
object = "bar"
site = "bar_right"
"""
    return text


@pytest.fixture
def third_party_scene(tmp_path: Path) -> Callable[..., Path]:
    """A function writing :func:`two_arm_scene` (same arguments) to a file; returns its path."""
    def write(arm: str, **options: bool) -> Path:
        path = tmp_path / f"two_{arm}.toml"
        path.write_text(two_arm_scene(arm, **options), encoding="utf-8")
        return path
    return write

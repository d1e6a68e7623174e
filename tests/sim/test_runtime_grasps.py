"""Grasps closed and opened at run time: the object held where it is, dropped by physics."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from comotion import InvalidInputError, UnknownNameError
from comotion.sim.mujoco import ASSETS, MujocoPlant, load_scene

GRAVITY = 9.81
BLOCK_KG = 0.5
HALF = 0.03  # the block's half size, m
TABLE_TOP = 0.6  # m
ABOVE = [0.6, 0.0, TABLE_TOP + 2 * HALF]  # the block's top site on the table, m
# Force after 1 s of holding still: the 25 Hz sensor filter has settled (time constant 6 ms)
# and what remains is the arm's residual motion under its impedance (accelerations of a few
# cm/s^2 give a few hundredths of a newton on 0.5 kg): 2 % of m g bounds it.
FORCE_RTOL = 0.02
# A resting block sinks into MuJoCo's soft contact by its weight over the contact's stiffness
# (default solref 0.02 s, solimp 0.9-0.95): about 0.1 mm for 0.5 kg on 36 cm^2; 1 mm bounds it.
REST_TOLERANCE_M = 1e-3

SCENE = f"""
description = "one arm, a block on a table, an open grasp"
tool_rotation = [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]]
[workspace]
low = [0.4, -0.3, 0.6]
high = [0.8, 0.3, 1.1]
[[arms]]
name = "arm"
model = "{ASSETS / 'lwr4.xml'}"
position = [0.0, 0.0, 0.72]
end_effector = "ee"
ft_sensor = "ft"
home = [0.6, 0.0, 0.9]
[table]
position = [0.6, 0.0, 0.3]
size = [0.2, 0.3, 0.3]
[[objects]]
name = "block"
shape = "box"
size = [{HALF}, {HALF}, {HALF}]
position = [0.6, 0.0, {TABLE_TOP + HALF}]
mass = {BLOCK_KG}
free = true
sites = {{ block_top = [0.0, 0.0, {HALF}] }}
[[grasps]]
arm = "arm"
object = "block"
site = "block_top"
closed = false
"""


@pytest.fixture(scope="module")
def plant(tmp_path_factory: pytest.TempPathFactory) -> MujocoPlant:
    path = tmp_path_factory.mktemp("grasp") / "pick.toml"
    path.write_text(SCENE, encoding="utf-8")
    return MujocoPlant(path)


def _move(plant: MujocoPlant, goal: list[float], periods: int = 100, hold: int = 200
          ) -> np.ndarray:
    """Straight to ``goal`` in ``periods`` control periods, then hold; the last force, N."""
    start = plant.target[0]
    for s in np.linspace(0.0, 1.0, periods):
        plant.step([start + s * (np.array(goal) - start)])
    for _ in range(hold):
        measurement = plant.step([goal])
    return measurement.force[0]


def _block(plant: MujocoPlant) -> np.ndarray:
    return plant.object_pose("block")[0]


def test_grasp_holds_the_block_and_the_wrist_carries_its_weight(plant: MujocoPlant) -> None:
    plant.reset([[0.6, 0.0, 0.9]])
    before = _move(plant, ABOVE)
    assert plant.measure().extra["grasps_closed"] == ()
    distance = plant.grasp("arm_grip")
    assert distance < 0.005
    assert plant.measure().extra["grasps_closed"] == ("arm_grip",)
    held = _move(plant, [0.6, 0.0, 0.8])
    # the wrist force is the external force on the tool: the block's weight pulls down
    np.testing.assert_allclose(held[2] - before[2], -BLOCK_KG * GRAVITY, rtol=FORCE_RTOL)
    assert _block(plant)[2] == pytest.approx(0.8 - HALF, abs=0.005)  # lifted with the tool
    plant.release("arm_grip")
    after = _move(plant, [0.6, 0.0, 0.8], periods=1)
    np.testing.assert_allclose(after[2] - held[2], BLOCK_KG * GRAVITY, rtol=FORCE_RTOL)
    assert not plant.grasp_closed("arm_grip")


def test_a_released_block_falls_and_rests_on_the_table(plant: MujocoPlant) -> None:
    plant.reset([[0.6, 0.0, 0.9]])
    _move(plant, ABOVE)
    plant.grasp("arm_grip")
    drop = 0.15  # m above the table
    _move(plant, [0.6, 0.0, ABOVE[2] + drop])
    assert _block(plant)[2] - (TABLE_TOP + HALF) == pytest.approx(drop, abs=0.005)
    plant.release("arm_grip")
    _move(plant, [0.6, 0.0, ABOVE[2] + drop], periods=1, hold=300)
    position, quat = plant.object_pose("block")
    assert abs(position[2] - (TABLE_TOP + HALF)) < REST_TOLERANCE_M  # on the top, not in it
    assert abs(abs(quat[0]) - 1.0) < 1e-3  # flat: it fell straight
    body = plant.model.body("block").id
    dof = plant.model.jnt_dofadr[plant.model.body_jntadr[body]]
    assert np.linalg.norm(plant.data.qvel[dof:dof + 3]) < 1e-3  # at rest


def test_the_grasp_holds_the_block_where_it_is(plant: MujocoPlant) -> None:
    plant.reset([[0.6, 0.0, 0.9]])
    offset = [0.6, 0.012, ABOVE[2] + 0.004]  # 12.6 mm from the site, within the 20 mm
    _move(plant, offset)
    start = _block(plant)
    plant.grasp("arm_grip")
    _move(plant, offset, periods=1, hold=50)
    assert np.linalg.norm(_block(plant) - start) < 5e-4  # not pulled onto the tool tip


def test_refusals_name_the_grasp_and_the_distance(plant: MujocoPlant) -> None:
    plant.reset([[0.6, 0.0, 0.9]])
    with pytest.raises(InvalidInputError) as info:
        plant.grasp("arm_grip")
    tip = plant.measure().extra["position_3d"][0]
    site = plant.data.site_xpos[plant.model.site("block_top").id]
    mm = 1e3 * np.linalg.norm(tip - site)
    assert str(info.value) == (
        f"grasp 'arm_grip': the tool tip of arm 'arm' is {mm:.1f} mm from site 'block_top' of "
        "'block', farther than the grasp tolerance 20.0 mm")
    assert not plant.grasp_closed("arm_grip")
    with pytest.raises(UnknownNameError) as unknown:
        plant.grasp("left_grip")
    assert str(unknown.value).strip('"') == (
        "unknown grasp 'left_grip'; grasps of scene 'pick': arm_grip")
    with pytest.raises(InvalidInputError, match="^grasp 'arm_grip' is open already$"):
        plant.release("arm_grip")
    _move(plant, ABOVE)
    plant.grasp("arm_grip")
    with pytest.raises(InvalidInputError, match="^grasp 'arm_grip' is closed already$"):
        plant.grasp("arm_grip")
    with pytest.raises(InvalidInputError, match=(
            "^object 'block' is held \\(grasp 'arm_grip'\\); release it before placing it$")):
        plant.place_object("block", [0.6, 0.1, 0.7])


def test_reset_opens_an_open_grasp_again_and_place_moves_the_block(plant: MujocoPlant) -> None:
    plant.reset([[0.6, 0.0, 0.9]])
    _move(plant, ABOVE)
    plant.grasp("arm_grip")
    plant.reset([[0.6, 0.0, 0.9]])
    assert plant.measure().extra["grasps_closed"] == ()
    np.testing.assert_allclose(_block(plant), [0.6, 0.0, TABLE_TOP + HALF], atol=REST_TOLERANCE_M)
    plant.place_object("block", [0.55, 0.1, TABLE_TOP + HALF])
    _move(plant, [0.6, 0.0, 0.9], periods=1, hold=50)
    np.testing.assert_allclose(_block(plant), [0.55, 0.1, TABLE_TOP + HALF],
                               atol=REST_TOLERANCE_M)
    with pytest.raises(UnknownNameError) as info:
        plant.place_object("table", [0.6, 0.0, 0.3])
    assert "no free object 'table' in the scene; free objects: block" in str(info.value)


@pytest.mark.parametrize(("entry", "expected"), [
    ("closed = 1", "grasps[0] closed must be true or false"),
    ("tolerance = 0.0", "grasps[0] tolerance must be a number in (0, 0.5] m, got 0.0"),
])
def test_bad_grasp_entries_are_refused(tmp_path: Path, entry: str, expected: str) -> None:
    path = tmp_path / "bad.toml"
    path.write_text(SCENE.replace("closed = false", entry), encoding="utf-8")
    with pytest.raises(InvalidInputError) as info:
        load_scene(path)
    assert expected in str(info.value)


def test_grasp_names_are_distinct_and_one_closed_grasp_per_arm(tmp_path: Path) -> None:
    second = '\n[[grasps]]\narm = "arm"\nobject = "block"\nsite = "block_top"\n'
    path = tmp_path / "two.toml"
    path.write_text(SCENE + second, encoding="utf-8")
    with pytest.raises(InvalidInputError) as info:
        load_scene(path)
    assert str(info.value).endswith(
        "grasps must have distinct names (give two grasps of one arm a name), got "
        "['arm_grip', 'arm_grip']")
    path.write_text(SCENE.replace("closed = false", "closed = true")
                    + second + 'name = "again"\n', encoding="utf-8")
    with pytest.raises(InvalidInputError) as info:
        load_scene(path)
    assert str(info.value).endswith(
        "arm 'arm' has 2 closed grasps; at most one may hold from the reset on (set closed = "
        "false on the others)")

"""Scene files: parsing, composition with MjSpec, URDF arms with package:// meshes, bad input."""

from __future__ import annotations

import json
import shutil
import tempfile
from pathlib import Path

import mujoco
import numpy as np
import pybullet_data  # the test extra: URDF arms with OBJ/STL meshes
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from _scene_helpers import TINY_URDF
from comotion import FileFormatError, InvalidInputError, UnknownNameError
from comotion.cli import main
from comotion.sim.mujoco import (
    SCENES,
    MujocoPlant,
    build_model,
    describe_scene,
    list_scenes,
    load_scene,
)

PANDA = Path(pybullet_data.getDataPath()) / "franka_panda"
LWR = SCENES.parent / "assets" / "lwr4.xml"
STICK_WEIGHT_N = 0.3 * 9.81
REACH_TOLERANCE_M = 3e-3  # tool tip from the commanded target after settling


def _panda_arm(name: str, y: float) -> str:
    return f"""
[[arms]]
name = "{name}"
model = "{PANDA / 'panda.urdf'}"
position = [0.0, {y}, 0.0]
end_effector = "panda_grasptarget"
home = [0.5, {y - np.sign(y) * 0.05}, 0.45]
ik_seed = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
gains = {{ stiffness = 1000.0, damping = 60.0 }}
"""


PANDA_SCENE = f"""
description = "two Franka Panda arms (pybullet_data URDF) holding a stick over a table"
tool_rotation = [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]]
[workspace]
low = [0.3, -0.6, 0.3]
high = [0.8, 0.6, 0.9]
{_panda_arm("left", 0.35)}
{_panda_arm("right", -0.35)}
[table]
position = [0.6, 0.0, 0.1]
size = [0.2, 0.4, 0.1]
[[objects]]
name = "stick"
shape = "capsule"
size = [0.015, 0.32]
position = [0.5, 0.0, 0.6]
rpy = [1.5707963267948966, 0.0, 0.0]
mass = 0.3
free = true
collide = false
sites = {{ stick_left = [0.0, 0.0, -0.3], stick_right = [0.0, 0.0, 0.3] }}
[[obstacles]]
name = "ball"
shape = "sphere"
size = [0.03]
position = [0.6, 0.0, 0.7]
[[grasps]]
arm = "left"
object = "stick"
site = "stick_left"
[[grasps]]
arm = "right"
object = "stick"
site = "stick_right"
"""


def _write(folder: Path, text: str, name: str = "scene.toml") -> Path:
    path = folder / name
    path.write_text(text, encoding="utf-8")
    return path


@pytest.fixture(scope="module")
def panda_scene(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return _write(tmp_path_factory.mktemp("panda"), PANDA_SCENE)


def test_built_in_scenes_are_shipped_scene_files() -> None:
    assert list_scenes() == ["bar", "kitchen", "kitchen-hand", "lid", "obstacles", "stick",
                             "table-contact"]
    for name in list_scenes():
        by_name = load_scene(name)
        assert by_name == load_scene(SCENES / f"{name}.toml")
        assert Path(by_name.file).parent == SCENES
    assert [g.weld for g in load_scene("stick").grasps] == ["left_grip", "right_grip"]


def test_panda_urdf_loads_with_package_meshes_and_model_limits(panda_scene: Path) -> None:
    info = describe_scene(load_scene(panda_scene, [PANDA]))
    assert [arm["name"] for arm in info["arms"]] == ["left", "right"]
    for arm in info["arms"]:
        assert arm["dof"] == 7  # the fingers are not between the base and the tool
        assert arm["joints"][0] == f"{arm['name']}/panda_joint1"
        assert arm["joint_limits"][3] == [-3.1416, 0.0]  # panda_joint4 in the URDF
        assert arm["torque_limits"] == [87.0] * 4 + [12.0] * 3  # URDF effort
        assert arm["ft_sensor"] == f"{arm['name']}/panda_grasptarget_ft"
    # zero posture: the tool 0.333 + 0.316 + 0.384 - 0.107 - 0.105 m above the base
    np.testing.assert_allclose(info["arms"][0]["ee_position"], [0.088, 0.35, 0.821], atol=1e-6)
    assert [o["name"] for o in info["objects"]] == ["table", "stick"]
    assert info["objects"][1]["mass"] == pytest.approx(0.3)
    assert info["obstacles"][0]["name"] == "ball"
    assert info["timestep"] == pytest.approx(0.0005)


def test_two_pandas_holding_a_stick_reach_commanded_targets(panda_scene: Path) -> None:
    plant = MujocoPlant(panda_scene, package_paths=[PANDA])
    home = np.array(plant.scene.home)
    plant.reset(home)
    target = home + [[0.05, 0.0, 0.05], [0.05, 0.0, 0.05]]
    for k in range(400):  # a 1 s ramp, then 1 s holding
        measurement = plant.step(home + (target - home) * min(1.0, (k + 1) / 200))
    # under a 1000 N/m impedance each arm carries half the stick: ~1.5 mm of sag
    sag = STICK_WEIGHT_N / 2 / plant.gains[0].stiffness
    error = measurement.position - (target - [0.0, 0.0, sag])
    assert np.max(np.abs(error)) < REACH_TOLERANCE_M
    np.testing.assert_allclose(measurement.force[:, 2], -STICK_WEIGHT_N / 2, rtol=0.1)
    joints = measurement.extra["joint_position"]
    assert joints.shape == (2, 7) and np.max(np.abs(measurement.extra["joint_velocity"])) < 0.05
    assert np.all(measurement.extra["joint_limit_margin"] > 0.0)
    assert measurement.extra["object_name"] == load_scene("stick").grasps[0].object
    stick = measurement.extra["object_position"]
    np.testing.assert_allclose(stick[:2], target.mean(axis=0)[:2], atol=REACH_TOLERANCE_M)


def test_joint_velocities_match_the_change_of_joint_positions() -> None:
    plant = MujocoPlant("table-contact", axes="z")
    before = plant.reset(np.array([[1.0]]))
    after = plant.step(np.array([[0.99]]))
    assert after.extra["joint_velocity"].shape == (1, 7)
    moved = (after.extra["joint_position"] - before.extra["joint_position"]) / plant.dt
    mean_speed = (before.extra["joint_velocity"] + after.extra["joint_velocity"]) / 2
    np.testing.assert_allclose(moved, mean_speed, atol=0.02)


@settings(max_examples=8, deadline=None)
@given(st.lists(st.floats(-np.pi, np.pi), min_size=3, max_size=3),
       st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3))
def test_a_base_pose_moves_the_tool_rigidly(rpy: list[float], position: list[float]) -> None:
    tmp = Path(tempfile.mkdtemp())
    try:
        text = f"""
[workspace]
low = [-5.0, -5.0, -5.0]
high = [5.0, 5.0, 5.0]
[[arms]]
name = "a"
model = "{LWR}"
position = {position}
rpy = {rpy}
end_effector = "ee"
home = [0.0, 0.0, 1.0]
"""
        model = build_model(load_scene(_write(tmp, text)))
    finally:
        shutil.rmtree(tmp)
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    rotation = np.empty(9)
    mujoco.mju_quat2Mat(rotation, model.body("a/base").quat)
    unmoved = np.array([0.0, 0.0, 0.11 + 0.2005 + 0.2 + 0.2 + 0.195 + 0.195 + 0.078 + 0.065])
    expected = rotation.reshape(3, 3) @ unmoved + position
    np.testing.assert_allclose(data.site_xpos[model.site("a/ee").id], expected, atol=1e-9)
    # the URDF convention: roll about x, then pitch about y, then yaw about z, fixed axes
    r, p, y = rpy
    rx = np.array([[1, 0, 0], [0, np.cos(r), -np.sin(r)], [0, np.sin(r), np.cos(r)]])
    ry = np.array([[np.cos(p), 0, np.sin(p)], [0, 1, 0], [-np.sin(p), 0, np.cos(p)]])
    rz = np.array([[np.cos(y), -np.sin(y), 0], [np.sin(y), np.cos(y), 0], [0, 0, 1]])
    np.testing.assert_allclose(rotation.reshape(3, 3), rz @ ry @ rx, atol=1e-9)


def test_a_scene_person_acts_on_the_scene(tmp_path: Path) -> None:
    text = (SCENES / "lid.toml").read_text().replace(
        'stage = "../assets/lid.xml"', f'stage = "{SCENES.parent / "assets" / "lid.xml"}"')
    text = text.replace("../assets/lwr4.xml", str(LWR))
    text += ("\n[person]\nsite = \"lid_person\"\ntimes = [0.0, 1.0]\n"
             "path = [[1.2, 0.0, 1.0], [1.2, 0.0, 1.0]]\nstiffness = 100.0\ndamping = 0.0\n"
             "variability = 0.0\ntiming_jitter = 0.0\n")
    plant = MujocoPlant(_write(tmp_path, text))
    plant.reset(np.array(plant.scene.home))
    force = plant.step(np.array(plant.scene.home)).extra["person_force"]
    assert force[0] > 5.0  # the person pulls the lid's far edge towards x = 1.2 m


# -- bad input: one clear line each, nothing built ---------------------------------------------
def _arm_scene(model: Path | str, end_effector: str = "ee", extra: str = "") -> str:
    return f"""
[workspace]
low = [0.0, -1.0, 0.0]
high = [1.0, 1.0, 2.0]
[[arms]]
name = "left"
model = "{model}"
end_effector = "{end_effector}"
home = [0.5, 0.0, 1.0]
{extra}"""




def _error(exc: type[Exception], scene: Path, package_paths: tuple = ()) -> str:
    with pytest.raises(exc) as info:
        load_scene(scene, package_paths)
    message = str(info.value).strip("\"'")
    assert "\n" not in message
    return message


def test_a_urdf_with_a_missing_mesh_is_refused(tmp_path: Path) -> None:
    urdf = tmp_path / "tiny.urdf"
    urdf.write_text(TINY_URDF.format(mesh="meshes/l1.stl"))
    scene = _write(tmp_path, _arm_scene(urdf, "l1"))
    assert _error(FileFormatError, scene) == (
        f"arm 'left': mesh file '{tmp_path / 'meshes' / 'l1.stl'}' does not exist")


def test_an_unresolvable_package_uri_names_the_searched_folders(tmp_path: Path) -> None:
    urdf = tmp_path / "tiny.urdf"
    urdf.write_text(TINY_URDF.format(mesh="package://tiny_description/meshes/l1.stl"))
    scene = _write(tmp_path, _arm_scene(urdf, "l1"))
    assert _error(FileFormatError, scene, (tmp_path,)) == (
        "arm 'left': cannot resolve 'package://tiny_description/meshes/l1.stl' in the package "
        f"paths: {tmp_path}")
    assert _error(FileFormatError, scene).endswith("none given (use package_paths or "
                                                   "--package-path)")
    package = tmp_path / "tiny_description" / "meshes"
    package.mkdir(parents=True)
    shutil.copy(Path(pybullet_data.getDataPath()) / "kuka_iiwa" / "meshes" / "link_1.stl",
                package / "l1.stl")
    for folder in (tmp_path, tmp_path / "tiny_description"):  # a folder of packages, or one
        model = build_model(load_scene(scene, (folder,)))
        assert model.nmesh == 1 and model.nu == 1
        assert model.actuator_ctrlrange[0].tolist() == [-10.0, 10.0]  # the URDF effort


def test_an_end_effector_that_does_not_exist_is_named(tmp_path: Path) -> None:
    scene = _write(tmp_path, _arm_scene(LWR, "gripper"))
    message = _error(UnknownNameError, scene)
    assert message.startswith(f"arm 'left': no site or link named 'gripper' in '{LWR}'; "
                              "links: base, link1, link2")


def test_a_held_object_needs_both_arms(tmp_path: Path) -> None:
    text = (SCENES / "stick.toml").read_text()
    one_arm = text[:text.index('[[arms]]\nname = "right"')] + text[text.index("[[grasps]]"):]
    one_arm = one_arm.replace("../assets/", f"{SCENES.parent / 'assets'}/")
    scene = _write(tmp_path, one_arm)
    assert _error(UnknownNameError, scene) == (
        f"scene file '{scene}': grasps[1] names arm 'right', but the scene has only the arm(s) "
        "left")
    with pytest.raises(InvalidInputError) as info:
        load_scene("table-contact", n_arms=2)
    assert str(info.value) == "scene 'table-contact' has 1 arm(s), but 2 are needed"


def test_bad_toml_and_missing_files_are_refused(tmp_path: Path) -> None:
    bad = _write(tmp_path, "[[arms]\nname = 'left'\n", "bad.toml")
    assert _error(FileFormatError, bad).startswith(
        f"scene file '{bad}' is not valid TOML: ")
    assert _error(FileFormatError, tmp_path / "nowhere.toml") == (
        f"scene file '{tmp_path / 'nowhere.toml'}' does not exist")
    missing_model = _write(tmp_path, _arm_scene(tmp_path / "arm.xml"))
    assert _error(FileFormatError, missing_model) == (
        f"arm 'left' model file '{tmp_path / 'arm.xml'}' does not exist")
    with pytest.raises(InvalidInputError) as info:
        MujocoPlant("my_arm.xml")
    assert "must be a .toml scene file" in str(info.value)


def test_a_model_that_does_not_compile_is_refused(tmp_path: Path) -> None:
    broken = tmp_path / "arm.xml"
    broken.write_text('<mujoco><worldbody><body name="b"><joint type="hinge"/>'
                      '<geom type="box" size="0.1"/></body></worldbody></mujoco>')
    message = _error(FileFormatError, _write(tmp_path, _arm_scene(broken, "b")))
    assert message.startswith(f"arm 'left' model '{broken}' does not compile: ")
    garbage = tmp_path / "garbage.xml"
    garbage.write_text("<mujoco><worldbody>")
    message = _error(FileFormatError, _write(tmp_path, _arm_scene(garbage, "b")))
    assert message.startswith(f"arm 'left' model '{garbage}' does not load: ")


@pytest.mark.parametrize(("extra", "expected"), [
    ('ft_sensor = "wrist"', "arm 'left': no site 'wrist' for the F/T sensor in"),
    ('quaternion = [1.0, 1.0, 0.0, 0.0]', "arm 'left' quaternion must have unit norm"),
    ('rpy = [0.0, 0.0, 0.0]\nquaternion = [1.0, 0.0, 0.0, 0.0]',
     "arm 'left' may give quaternion or rpy, not both"),
    ('gains = { stiff = 3.0 }', "arm 'left' gains may only set stiffness, damping"),
    ('gains = { stiffness = -3.0 }',
     "arm 'left' gains.stiffness must be a number in (0, 100000] N/m, got -3.0"),
    ('colour = "red"', "arms[0] has unknown key(s) colour; known: name, model"),
    ('home = [0.5, 0.0]', "arm 'left' home must be an array of 3 numbers, got [0.5, 0.0]"),
])
def test_bad_arm_entries_are_refused(tmp_path: Path, extra: str, expected: str) -> None:
    scene = _write(tmp_path, _arm_scene(LWR, "ee", extra).replace(
        'home = [0.5, 0.0, 1.0]\n', "" if "home" in extra else 'home = [0.5, 0.0, 1.0]\n'))
    with pytest.raises((InvalidInputError, UnknownNameError)) as info:
        load_scene(scene)
    message = str(info.value).strip("\"'")
    # the schema's errors name the file; the model's (the F/T site) name the model file
    assert message.removeprefix(f"scene file '{scene}': ").startswith(expected)


@pytest.mark.slow
def test_inspect_prints_what_was_loaded(capsys: pytest.CaptureFixture[str],
                                        panda_scene: Path) -> None:
    assert main(["sim", "inspect", str(panda_scene), "--package-path", str(PANDA),
                 "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert {k for k in info["arms"][0]} >= {"name", "model", "dof", "ee_position",
                                            "ee_quaternion", "joint_limits", "ft_sensor"}
    assert info["arms"][1]["dof"] == 7 and len(info["arms"][1]["joint_limits"]) == 7
    assert main(["sim", "inspect", "stick", "--json"]) == 0
    stick = json.loads(capsys.readouterr().out)
    assert [a["name"] for a in stick["arms"]] == ["left", "right"]
    assert stick["objects"][0]["name"] == "stick" and stick["timestep"] == 0.0005


@pytest.mark.parametrize(("args", "expected"), [
    (["sim", "inspect", "PANDA", "--json"],
     "comotion: error: arm 'left': cannot resolve 'package://meshes/collision/link0.obj'"),
    (["sim", "inspect", "nowhere.toml"], "comotion: error: scene file 'nowhere.toml' does not"),
    (["sim", "inspect", "garage"], "comotion: error: unknown scene 'garage'; known scenes:"),
    (["sim", "inspect", "table-contact", "--arms", "2"],
     "comotion: error: scene 'table-contact' has 1 arm(s), but 2 are needed"),
])
def test_inspect_errors_are_one_line_with_exit_2(capsys: pytest.CaptureFixture[str],
                                                 panda_scene: Path, args: list[str],
                                                 expected: str) -> None:
    args = [str(panda_scene) if a == "PANDA" else a for a in args]
    assert main(args) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.startswith(expected) and captured.err.count("\n") == 1


def test_scenes_lists_the_built_in_scene_files(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["sim", "scenes", "--json"]) == 0
    scenes = json.loads(capsys.readouterr().out)["scenes"]
    assert [(s["name"], s["arms"]) for s in scenes] == [
        ("bar", 2), ("kitchen", 2), ("kitchen-hand", 1), ("lid", 2), ("obstacles", 2),
        ("stick", 2),
        ("table-contact", 1)]
    assert all(s["file"].endswith(f"{s['name']}.toml") for s in scenes)

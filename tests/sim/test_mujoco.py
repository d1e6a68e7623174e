"""MuJoCo scenes, the Cartesian impedance controller and the MuJoCo plant: physics checks."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from comotion import ComotionError, InvalidInputError, UnknownNameError
from comotion.sim import Plant
from comotion.sim.mujoco import (
    ImpedanceGains,
    MujocoPlant,
    PersonImpedance,
    build_model,
    list_scenes,
    load_scene,
)
from comotion.sim.mujoco._control import orientation_error

G = 9.81


@pytest.fixture(scope="module")
def stick() -> MujocoPlant:
    return MujocoPlant("stick")


@pytest.fixture(scope="module")
def table() -> MujocoPlant:
    return MujocoPlant("table-contact", axes="z")


def test_every_scene_compiles_with_lwr_arms_and_wrist_sensors() -> None:
    assert list_scenes() == ["bar", "kitchen", "kitchen-hand", "lid", "obstacles", "stick",
                             "table-contact"]
    for name in list_scenes():
        scene = load_scene(name)
        model = build_model(scene)
        assert model.opt.timestep == pytest.approx(0.0005)  # 2 kHz physics
        assert model.nu == 7 * scene.n_arms
        for prefix in (arm.prefix for arm in scene.arms):
            limits = np.degrees([model.joint(f"{prefix}j{i}").range[1] for i in range(1, 8)])
            np.testing.assert_allclose(limits, [170, 120, 170, 120, 170, 120, 170])
            arm_mass = sum(model.body(f"{prefix}link{i}").mass[0] for i in range(1, 8))
            assert 12.0 < arm_mass < 18.0  # LWR4: about 14 kg of links
            assert model.sensor(f"{prefix}ft_force").type == mujoco.mjtSensor.mjSENS_FORCE


@pytest.mark.parametrize("name", ["obstacles", "lid"])
def test_bimanual_scenes_reset_with_the_object_in_both_tools(name: str) -> None:
    plant = MujocoPlant(name)
    home = np.array(plant.scene.home)
    measurement = plant.reset(home)
    # the held object's weight (the 1.2 kg lid: 5.9 N per arm) sags the 2000 N/m impedance
    sag = -measurement.force[:, 2] / plant.gains[0].stiffness
    np.testing.assert_allclose(measurement.position[:, 2], home[:, 2] - sag, atol=1.5e-3)
    np.testing.assert_allclose(measurement.position[:, :2], home[:, :2], atol=1.5e-3)
    assert np.max(np.abs(measurement.force[:, :2])) < 0.5  # seated without strain


def test_unknown_scene_names_the_known_ones() -> None:
    with pytest.raises(UnknownNameError) as info:
        MujocoPlant("garage")
    assert str(info.value) == (
        "unknown scene 'garage'; known scenes: bar, kitchen, kitchen-hand, lid, obstacles,"
        " stick, table-contact")


def test_plant_implements_the_protocol(stick: MujocoPlant) -> None:
    assert isinstance(stick, Plant)
    assert (stick.dt, stick.n_agents, stick.n_dims) == (pytest.approx(0.005), 2, 3)


def test_reset_places_tools_at_rest_holding_the_stick(stick: MujocoPlant) -> None:
    home = np.array(stick.scene.home)
    measurement = stick.reset(home)
    assert measurement.t == 0.0
    np.testing.assert_allclose(measurement.position, home, atol=3e-3)
    assert np.max(np.abs(stick.data.qvel)) < 0.02  # settled: at rest
    # each arm carries half the 0.4 kg stick; nothing else pushes
    np.testing.assert_allclose(measurement.force[:, 2], -0.2 * G, atol=0.1)
    np.testing.assert_allclose(measurement.force[:, :2], 0.0, atol=0.1)


def test_arms_track_a_slow_vertical_motion_and_keep_the_stick(stick: MujocoPlant) -> None:
    home = np.array(stick.scene.home)
    stick.reset(home)
    errors = []
    for k in range(1, 201):
        command = home + [0.0, 0.0, 0.07 * k * stick.dt]
        measurement = stick.step(command)
        errors.append(np.max(np.abs(measurement.position - command)))
    assert measurement.t == pytest.approx(1.0)
    assert max(errors) < 4e-3
    distance = np.linalg.norm(measurement.position[0] - measurement.position[1])
    assert distance == pytest.approx(0.8, abs=2e-3)


def test_stretching_the_stick_gives_opposite_axial_forces(stick: MujocoPlant) -> None:
    home = np.array(stick.scene.home)
    stick.reset(home)
    stretch = home + [[0.0, 0.01, 0.0], [0.0, -0.01, 0.0]]
    for _ in range(100):
        measurement = stick.step(stretch)
    f_left, f_right = measurement.force[:, 1]
    # the rigid stick holds the arms: each impedance spring is stretched ~1 cm
    assert f_left == pytest.approx(-stick.gains[0].stiffness * 0.01, rel=0.15)
    assert f_right == pytest.approx(-f_left, rel=0.02)


def test_table_force_is_stiffness_times_commanded_penetration(table: MujocoPlant) -> None:
    table.reset([[0.75]])
    for _ in range(200):
        measurement = table.step([[0.64]])
    surface = measurement.position[0, 0]
    assert surface == pytest.approx(0.665, abs=2e-3)
    expected = table.gains[0].stiffness * (surface - 0.64)
    assert measurement.force[0, 0] == pytest.approx(expected, rel=0.05)
    assert measurement.force[0, 0] > 0.0  # the table pushes up


def test_wrist_sensor_reads_an_applied_external_force(table: MujocoPlant) -> None:
    table.reset([[0.9]])
    tool = table.model.body("arm/tool").id
    applied = np.array([5.0, -3.0, 8.0])
    table.data.xfrc_applied[tool, :3] = applied
    table.data.xfrc_applied[tool, 3:] = np.cross(
        table.data.site_xpos[table.arms[0].site] - table.data.xipos[tool], applied)
    try:
        for _ in range(60):
            measurement = table.step([[0.9]])
    finally:
        table.data.xfrc_applied[:] = 0.0
    np.testing.assert_allclose(measurement.extra["force_3d"][0], applied, atol=0.3)


@pytest.mark.parametrize(
    ("command", "message"),
    [
        ([[np.nan]], "command must contain only finite values, found 1 NaN or inf"),
        ([[0.2]], "command for arm 'arm' is outside the table-contact workspace "
                  "[[0.4, -0.3, 0.55], [0.8, 0.3, 1.2]] m, got [0.6, 0.0, 0.2]"),
        ([[0.7, 0.8]], "command must have shape (1, 1), got (1, 2)"),
    ],
)
def test_bad_commands_are_refused_and_the_arm_holds_still(
    table: MujocoPlant, command: list[list[float]], message: str
) -> None:
    table.reset([[0.9]])
    qpos = table.data.qpos.copy()
    t = table.time
    with pytest.raises(InvalidInputError) as info:
        table.step(command)
    assert str(info.value) == message
    np.testing.assert_array_equal(table.data.qpos, qpos)
    assert table.time == t


def test_targets_out_of_reach_are_refused(stick: MujocoPlant) -> None:
    home = np.array(stick.scene.home)
    stick.reset(home)
    with pytest.raises(InvalidInputError,
                       match=r"command for arm 'left' is out of the arm's reach"):
        stick.step(home + [[0.25, 0.0, 0.75], [0.0, 0.0, 0.0]])


def test_step_before_reset_and_bad_axes() -> None:
    plant = MujocoPlant("table-contact", axes="z")
    with pytest.raises(InvalidInputError, match=r"reset\(position\) must be called"):
        plant.step([[0.9]])
    with pytest.raises(InvalidInputError) as info:
        MujocoPlant("stick", axes="zx")
    assert str(info.value) == (
        "axes must be a non-empty subset of 'xyz' in order (e.g. 'z', 'xy'), got 'zx'")
    with pytest.raises(ComotionError, match="gains.stiffness must be a number > 0"):
        ImpedanceGains(stiffness=-1.0)


def _random_rotation(values: list[float]) -> np.ndarray:
    quat = np.array(values)
    quat /= np.linalg.norm(quat)
    matrix = np.empty(9)
    mujoco.mju_quat2Mat(matrix, quat)
    return matrix.reshape(3, 3)


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.floats(-1, 1), min_size=4, max_size=4).filter(
        lambda q: np.linalg.norm(q) > 0.1),
    st.lists(st.floats(-1.5, 1.5), min_size=3, max_size=3),
)
def test_orientation_error_inverts_a_rotation(quat: list[float], vector: list[float]) -> None:
    current = _random_rotation(quat)
    rotvec = np.array(vector)
    quat_delta = np.empty(4)
    mujoco.mju_axisAngle2Quat(quat_delta, rotvec / max(np.linalg.norm(rotvec), 1e-12),
                              np.linalg.norm(rotvec))
    delta = np.empty(9)
    mujoco.mju_quat2Mat(delta, quat_delta)
    target = delta.reshape(3, 3) @ current
    np.testing.assert_allclose(orientation_error(target, current), rotvec, atol=1e-7)


def test_person_pulls_the_lid_towards_their_path() -> None:
    times = np.array([0.0, 1.0])
    path = np.array([[1.1, 0.05, 1.0], [1.1, 0.05, 1.0]])
    person = PersonImpedance("lid_person", times, path, stiffness=100.0, damping=0.0,
                             variability=0.0, timing_jitter=0.0)
    plant = MujocoPlant("lid", person=person)
    plant.reset(np.array(plant.scene.home))
    measurement = plant.step(np.array(plant.scene.home))
    point = plant.data.site_xpos[plant.model.site("lid_person").id]
    np.testing.assert_allclose(person.last_force, 100.0 * (path[0] - point), atol=0.05)
    # the arms feel the person's pull through the lid (y: towards +0.05)
    assert np.sum(measurement.force[:, 1]) > 0.0
    with pytest.raises(InvalidInputError, match="path must have shape"):
        PersonImpedance("lid_person", times, path[:, :2])

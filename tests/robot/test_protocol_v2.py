"""Protocol version 2: full tool poses, joint targets and joint states over real UDP on loopback,
and the version handshake in both directions."""

from __future__ import annotations

import itertools
import json
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from comotion import InvalidInputError
from comotion.robot import (
    Flag,
    MalformedPacketError,
    PacketType,
    RobotServer,
    SafetyLimits,
    UdpPlant,
    UnsupportedVersionError,
    decode,
    encode,
    split_command,
    split_state,
    state_size,
    state_values,
)
from comotion.sim import Measurement
from comotion.sim.mujoco import MujocoPlant

finite = st.floats(-1e6, 1e6, allow_nan=False)
YAW_DEG = -20.0  # clockwise: the LWR's last joint is near its limit the other way (test_pose*)


@settings(max_examples=60, deadline=None)
@given(kind=st.sampled_from([PacketType.COMMAND, PacketType.STATE, PacketType.RESET]),
       n_agents=st.integers(1, 3), n_dims=st.integers(1, 3), n_joints=st.integers(0, 8),
       data=st.data())
def test_version_2_round_trip_with_joints(kind, n_agents, n_dims, n_joints, data) -> None:
    if kind is PacketType.RESET:
        n_joints = 0
    size = (state_size(n_agents, n_dims, version=2, n_joints=n_joints)
            if kind is PacketType.STATE else n_agents * (n_dims + 4 + n_joints))
    values = np.array(data.draw(st.lists(finite, min_size=size, max_size=size)))
    packet = decode(encode(kind, 5, 1.0, n_agents, n_dims, values, version=2))
    assert (packet.version, packet.n_joints) == (2, n_joints)
    np.testing.assert_array_equal(packet.values, values)
    if kind is PacketType.STATE:
        fields = split_state(packet)
        assert fields["joint_velocity"].shape == (n_agents, n_joints)
        assert fields["target_orientation"].shape == (n_agents, 4)
    else:
        position, orientation, joints = split_command(packet)
        np.testing.assert_array_equal(position, values.reshape(n_agents, -1)[:, :n_dims])
        np.testing.assert_array_equal(orientation,
                                      values.reshape(n_agents, -1)[:, n_dims:n_dims + 4])
        assert (joints is None) == (n_joints == 0)


def test_version_2_sizes_are_checked_with_exact_reasons() -> None:
    with pytest.raises(InvalidInputError) as info:
        encode(PacketType.COMMAND, 1, 0.0, 2, 3, np.zeros(15), version=2)
    assert str(info.value) == ("a version-2 COMMAND packet for 2 agent(s) x 3 dim(s) carries 14 "
                               "values plus 2 per joint, got 15")
    with pytest.raises(InvalidInputError) as info:
        encode(PacketType.RESET, 1, 0.0, 1, 3, np.zeros(6), version=2)
    assert str(info.value) == "a RESET packet for 1 agent(s) x 3 dim(s) carries 7 values, got 6"
    with pytest.raises(InvalidInputError, match=r"^version must be one of 1, 2, got 3$"):
        encode(PacketType.COMMAND, 1, 0.0, 1, 1, np.zeros(1), version=3)
    good = encode(PacketType.COMMAND, 1, 0.0, 1, 1, np.zeros(1))
    with pytest.raises(UnsupportedVersionError) as version_error:
        decode(good, versions=(2,))
    assert str(version_error.value) == "unsupported protocol version 1, expected 2"
    assert (version_error.value.version, version_error.value.seq) == (1, 1)
    # a version-1 COMMAND of 1 x 1 read as version 2 would need 5 values: the header decides
    assert decode(good).version == 1


def test_the_v2_layout_is_what_the_plant_measures() -> None:
    plant = MujocoPlant("table-contact")
    measurement = plant.reset(np.array(plant.scene.home))
    packet = decode(encode(PacketType.STATE, 1, 0.0, 1, 3, state_values(measurement, version=2),
                           version=2))
    fields = split_state(packet)
    assert packet.n_joints == plant.n_joints == 7
    for name in ("position_3d", "orientation", "force_3d", "torque_3d", "target_3d",
                 "target_orientation", "joint_position", "joint_velocity"):
        np.testing.assert_array_equal(fields[name], measurement.extra[name])


def _yawed(plant: MujocoPlant, degrees: float) -> np.ndarray:
    turn = Rotation.from_euler("z", degrees, degrees=True)
    return (turn * Rotation.from_matrix(plant.scene.rotation())).as_quat(
        scalar_first=True)[None]


def _angle_deg(a: np.ndarray, b: np.ndarray) -> float:
    error = Rotation.from_quat(a, scalar_first=True) * Rotation.from_quat(
        b, scalar_first=True).inv()
    return float(np.max(np.degrees(error.magnitude())))


@pytest.mark.network
def test_a_version_2_client_turns_the_tool_through_the_safety_filter() -> None:
    plant = MujocoPlant("table-contact")
    home = np.array(plant.scene.home)
    limits = SafetyLimits(max_angular_velocity=1.0, max_angular_acceleration=20.0)
    with RobotServer(plant, limits=limits, mode="lockstep") as server, \
            UdpPlant(server.address[1], n_agents=1, n_dims=3, mode="lockstep",
                     version=2) as client:
        first = client.reset(home, _yawed(plant, 0.0))
        target = _yawed(plant, YAW_DEG)
        flags = Flag.NONE
        applied = []
        for _ in range(200):  # 1 s: the 20 degree step is slowed to 1 rad/s (0.35 s)
            measurement = client.step(home, target)
            flags |= measurement.extra["flags"]
            applied.append(server.last_applied_orientation[0])
    assert first.extra["joint_position"].shape == (1, 7)
    assert flags & Flag.ANGULAR_VELOCITY_CLAMPED
    # the braking bound stops within a dt^2 / 8 of the target (6e-5 rad here), as for positions
    assert _angle_deg(measurement.extra["target_orientation"], target) < 0.01
    assert _angle_deg(measurement.extra["orientation"], target) < 1.0
    assert np.max(np.abs(measurement.position - home)) < 3e-3
    steps = [_angle_deg(a[None], b[None]) for a, b in itertools.pairwise(applied)]
    assert max(steps) <= np.degrees(1.0 * plant.dt) * (1 + 1e-6)  # never above 1 rad/s
    assert np.abs(measurement.extra["torque_3d"]).shape == (1, 3)


# Run in a fresh interpreter (nothing compiled yet, the numba cache as the tests': loads are
# counted like compiles): which kernels of the safety filter and the controller have how many
# compiled versions once a realtime version-2 server is built, and again after a session that
# turns the tools, is refused a command and holds on a lost stream. Limits given as ints, as a
# user may: the kernels must not compile again for them.
_FRESH_SESSION = """
import importlib, json, time
import numpy as np
from numba.core.registry import CPUDispatcher
from scipy.spatial.transform import Rotation
from comotion.robot import RobotServer, SafetyLimits, UdpPlant
from comotion.sim.mujoco import MujocoPlant

modules = [importlib.import_module(name)
           for name in ("comotion.robot._safety", "comotion.sim.mujoco._control")]

def kernels():
    return {f"{m.__name__}.{name}": len(kernel.signatures) for m in modules
            for name, kernel in vars(m).items() if isinstance(kernel, CPUDispatcher)}

plant = MujocoPlant("table-contact")
limits = SafetyLimits(max_angular_velocity=1, max_angular_acceleration=20)
server = RobotServer(plant, limits=limits, mode="realtime")
built = kernels()
home = np.array(plant.scene.home)
with server, UdpPlant(server.address[1], n_agents=1, n_dims=3, mode="realtime",
                      version=2) as client:
    tool = Rotation.from_matrix(plant.scene.rotation())
    client.reset(home, tool.as_quat(scalar_first=True)[None])
    for k in range(40):  # turning about z by up to 17 degrees, at up to 3 rad/s: clamped
        yaw = Rotation.from_euler("z", -2e-4 * k**2) * tool
        client.step(home, yaw.as_quat(scalar_first=True)[None])
    try:
        client.step(home + 5.0)
    except Exception as error:
        refused = str(error)
    time.sleep(0.2)  # the stream is lost: the watchdog holds
    holds = server.stats["holds"]
# in process, arrays of other layouts: copied to the kernels' type, not compiled for
quaternion = np.asfortranarray(np.repeat(tool.as_quat(scalar_first=True)[None], 2, axis=0))
readonly = np.asfortranarray(np.repeat(home, 2, axis=0))
readonly.flags.writeable = False
server.filter.reset(readonly, quaternion)
server.filter.filter_pose(readonly, quaternion)
server.filter.filter(readonly)
print(json.dumps({"built": built, "served": kernels(), "holds": holds, "refused": refused}))
"""


@pytest.mark.network
def test_a_version_2_server_compiles_nothing_in_its_loop() -> None:
    # A kernel compiled in the loop (seconds on a cold numba cache) stalls the first version-2
    # command past the client's timeout: "no state from the robot server for 2 s".
    done = subprocess.run([sys.executable, "-c", _FRESH_SESSION], capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout.splitlines()[-1])
    assert result["refused"].startswith("robot server: command refused, the arms hold:")
    assert result["holds"] >= 1  # from the refused command on, through the lost stream
    assert result["built"]["comotion.robot._safety._rotation_step"] == 1
    assert result["served"] == result["built"]


@pytest.mark.network
def test_joint_targets_reach_the_plant_posture() -> None:
    plant = MujocoPlant("table-contact")
    home = np.array(plant.scene.home)
    with RobotServer(plant, mode="lockstep") as server, \
            UdpPlant(server.address[1], n_agents=1, n_dims=3, mode="lockstep",
                     version=2) as client:
        first = client.reset(home, _yawed(plant, 0.0))
        posture = first.extra["joint_position"] + 0.02
        client.step(home, joints=posture)
        np.testing.assert_allclose(plant.posture, posture)
        with pytest.raises(InvalidInputError, match=r"^robot server: command refused, the arms "
                                                    r"hold: joints for arm '\w+' joint '\w+/\w+' "
                                                    r"must be"):
            client.step(home, joints=np.full((1, 7), 9.0))
        with pytest.raises(InvalidInputError) as info:
            client.step(home, joints=np.zeros((1, 3)))
    assert str(info.value) == ("robot server: command refused, the arms hold: joints must have "
                               "shape (1, 7), got (1, 3)")


@pytest.mark.network
def test_a_version_1_client_is_served_as_before() -> None:
    plant = MujocoPlant("table-contact", axes="z")
    with RobotServer(plant, mode="lockstep") as server, \
            UdpPlant(server.address[1], n_agents=1, n_dims=1, mode="lockstep") as client:
        first = client.reset([[0.9]])
        measurement = client.step([[0.895]])
    assert "joint_position" not in measurement.extra  # the version-1 layout
    np.testing.assert_allclose(Rotation.from_quat(measurement.extra["orientation"],
                                                  scalar_first=True).as_matrix()[0],
                               plant.scene.rotation(), atol=1e-3)
    assert first.t == 0.0 and server.stats["accepted"] == 1


@pytest.mark.network
def test_a_version_2_client_gets_one_line_from_a_version_1_server() -> None:
    plant = MujocoPlant("table-contact")
    with RobotServer(plant, mode="lockstep", versions=(1,)) as server, \
            UdpPlant(server.address[1], n_agents=1, n_dims=3, mode="lockstep",
                     version=2) as client, pytest.raises(InvalidInputError) as info:
        client.reset(np.array(plant.scene.home), _yawed(plant, 0.0))
    assert str(info.value) == ("robot server: unsupported protocol version 2: this server "
                               "speaks version 1")
    assert server.stats["unsupported_version"] >= 1 and server.stats["resets"] == 0


@pytest.mark.network
def test_a_version_1_client_gets_one_line_from_a_version_2_only_server() -> None:
    plant = MujocoPlant("table-contact", axes="z")
    with RobotServer(plant, mode="lockstep", versions=(2,)) as server, \
            UdpPlant(server.address[1], n_agents=1, n_dims=1, mode="lockstep") as client, \
            pytest.raises(InvalidInputError) as info:
        client.reset([[0.9]])
    assert str(info.value) == ("robot server: unsupported protocol version 1: this server "
                               "speaks version 2")


class PositionsOnly:
    """A plant that takes positions only (no n_joints, no orientations)."""

    def __init__(self, plant: MujocoPlant) -> None:
        self.plant = plant
        self.dt, self.n_agents, self.n_dims = plant.dt, plant.n_agents, plant.n_dims
        self.workspace = plant.workspace

    def reset(self, position: np.ndarray) -> Measurement:
        return self.plant.reset(position)

    def step(self, command: np.ndarray) -> Measurement:
        return self.plant.step(command)


@pytest.mark.network
def test_version_2_needs_a_plant_that_takes_poses() -> None:
    plant = MujocoPlant("table-contact")
    with RobotServer(PositionsOnly(plant), mode="lockstep") as server, \
            UdpPlant(server.address[1], n_agents=1, n_dims=3, mode="lockstep",
                     version=2) as client, pytest.raises(InvalidInputError) as info:
        client.reset(np.array(plant.scene.home), _yawed(plant, 0.0))
    assert str(info.value) == ("robot server: protocol version 2 needs a plant that takes tool "
                               "poses; this server's plant takes positions only: use version 1")


def test_client_pose_arguments_are_checked() -> None:
    client = UdpPlant(9, n_agents=1, n_dims=3, version=2)
    with pytest.raises(InvalidInputError, match=r"^a version-2 reset needs orientations"):
        client.reset([[0.6, 0.0, 1.0]])
    with pytest.raises(InvalidInputError, match=r"must be a unit quaternion .* got norm 0$"):
        client.reset([[0.6, 0.0, 1.0]], [[0.0, 0.0, 0.0, 0.0]])
    client.close()
    with pytest.raises(InvalidInputError, match=r"^version must be one of 1, 2, got 7$"):
        UdpPlant(9, n_agents=1, n_dims=3, version=7)
    with UdpPlant(9, n_agents=1, n_dims=3) as v1, pytest.raises(
            InvalidInputError, match=r"^orientations need protocol version 2"):
        v1.reset([[0.6, 0.0, 1.0]], [[1.0, 0.0, 0.0, 0.0]])
    with pytest.raises(MalformedPacketError):
        decode(b"CM" + bytes(40))


def test_a_measurement_too_short_for_the_state_layout_is_named() -> None:
    measurement = Measurement(0.0, np.zeros((2, 3)), np.zeros((2, 3)),
                              {"joint_position": np.zeros((2, 7)), "torque_3d": np.zeros(3)})
    with pytest.raises(InvalidInputError) as info:
        state_values(measurement, version=2)
    assert str(info.value) == ("measurement torque_3d holds 3 values, a version-2 state for 2 "
                               "agent(s) x 3 dim(s) needs 6")

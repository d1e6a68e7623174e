"""The robot loop: a UDP packet format, a real-time server that owns the arms, a streaming client.

The papers' architecture: skills run at 200 Hz on a client that streams task-space commands over
UDP to a real-time server driving the arms, which answers with measured poses and forces.
Protocol version 1 carries tool positions (the orientation is the scene's); version 2 carries
full tool poses, optional joint targets, wrenches and joint states (see :mod:`._protocol`). Here
the server wraps a MuJoCo scene (:class:`comotion.sim.mujoco.MujocoPlant`) — a real driver would
sit behind the same :class:`comotion.sim.Plant` interface — and the client :class:`UdpPlant` is
itself a plant, so skills and learners run unchanged against it, the ideal plants and MuJoCo.
:class:`SessionRecorder` records a server's periods to MCAP (``RobotServer(..., record=path)``);
:func:`run_skill` runs a saved skill in a scene through the loop (``comotion skill run``).
"""

from ._client import ResetIncompleteError, RobotConnectionError, UdpPlant
from ._faults import FaultyLink, LinkFaults, junk_flood
from ._handshake import (
    AUTH_VERSION,
    COOKIE_LIFETIME_S,
    ReplayWindow,
    SessionKeys,
    Stage,
    Trailer,
    check_tag,
    handshake_key,
    hkdf,
    seal,
    unseal,
)
from ._pose_plant import PosePlant
from ._protocol import (
    MODE_CODES,
    MODES,
    OBJECT_FIELDS,
    POSE_STATE_FIELDS,
    STATE_FIELDS,
    STATE_LAYOUTS,
    SUPPORTED_VERSIONS,
    VERSION,
    AuthenticationError,
    ErrorCode,
    Flag,
    MalformedPacketError,
    Mode,
    NonFiniteValuesError,
    Packet,
    PacketType,
    UnsupportedVersionError,
    check_key,
    check_mode,
    decode,
    dt_code,
    encode,
    joint_count,
    read_key,
    split_command,
    split_state,
    state_size,
    state_values,
)
from ._recorder import SessionRecorder
from ._safety import (
    SafePlant,
    SafetyFilter,
    SafetyLimits,
    check_command,
    check_unit_quaternions,
    plant_workspace,
    quaternion_conjugate,
    quaternion_exp,
    quaternion_log,
    quaternion_multiply,
    takes_poses,
)
from ._server import RobotServer
from ._skill_run import MAX_TRACKING_ERROR, EpochSummary, SkillRun, moved_skill, run_skill

__all__ = [
    "AUTH_VERSION",
    "COOKIE_LIFETIME_S",
    "MAX_TRACKING_ERROR",
    "MODES",
    "MODE_CODES",
    "OBJECT_FIELDS",
    "POSE_STATE_FIELDS",
    "STATE_FIELDS",
    "STATE_LAYOUTS",
    "SUPPORTED_VERSIONS",
    "VERSION",
    "AuthenticationError",
    "EpochSummary",
    "ErrorCode",
    "FaultyLink",
    "Flag",
    "LinkFaults",
    "MalformedPacketError",
    "Mode",
    "NonFiniteValuesError",
    "Packet",
    "PacketType",
    "PosePlant",
    "ReplayWindow",
    "ResetIncompleteError",
    "RobotConnectionError",
    "RobotServer",
    "SafePlant",
    "SafetyFilter",
    "SafetyLimits",
    "SessionKeys",
    "SessionRecorder",
    "SkillRun",
    "Stage",
    "Trailer",
    "UdpPlant",
    "UnsupportedVersionError",
    "check_command",
    "check_key",
    "check_mode",
    "check_tag",
    "check_unit_quaternions",
    "decode",
    "dt_code",
    "encode",
    "handshake_key",
    "hkdf",
    "joint_count",
    "junk_flood",
    "moved_skill",
    "plant_workspace",
    "quaternion_conjugate",
    "quaternion_exp",
    "quaternion_log",
    "quaternion_multiply",
    "read_key",
    "run_skill",
    "seal",
    "split_command",
    "split_state",
    "state_size",
    "state_values",
    "takes_poses",
    "unseal",
]

"""The UDP packet format between the skill client and the real-time robot server.

Every packet is one datagram, little endian::

    offset size field
    0      2    magic  b"CM"
    2      1    version (1 or 2, see below)
    3      1    type    (1 RESET, 2 COMMAND, 3 STATE, 4 ERROR, 5 CHALLENGE)
    4      4    seq     sender's sequence number (uint32, increasing by one per new packet)
    8      4    ack     for STATE/ERROR: seq of the last command or reset the server accepted;
                        RESET: the client's control period in microseconds (0: not stated)
    12     8    timestamp  sender's monotonic clock, s (float64)
    20     2    flags   STATE: safety and status bits (:class:`Flag`); RESET: the client's
                        pacing mode (:data:`MODE_CODES`); ERROR: why (:class:`ErrorCode`)
    22     1    n_agents
    23     1    n_dims
    24     4    payload length in bytes (uint32)
    28     n    payload: float64 values (RESET, COMMAND, STATE) or UTF-8 text (ERROR)
    28+n   4    CRC32 of bytes 0 .. 28+n (zlib.crc32)
    32+n   ...  only with a shared key: the session trailer and its HMAC-SHA256 tag (see
                :mod:`._handshake`: a handshake binds every session to fresh nonces of both sides)

Payloads of version 1 (positions only): RESET and COMMAND carry task-space positions
(n_agents * n_dims values, m); the tool orientation is the scene's. STATE carries ``t`` then, per
the layout of :data:`STATE_LAYOUTS` ``[1]`` (= :data:`STATE_FIELDS`) and :data:`OBJECT_FIELDS`,
measured positions and forces in the commanded axes and the full 3-D poses, forces and torques
of every arm.

Payloads of version 2 (full tool poses): RESET carries per arm the position in the commanded axes
(n_dims values, m) then the tool orientation as a unit quaternion (qw, qx, qy, qz), world frame;
COMMAND carries the same, optionally followed per arm by n_joints joint targets, rad (the
posture the arm's null space is pulled to). STATE carries ``t`` then the fields of
:data:`STATE_LAYOUTS` ``[2]`` (tool pose, force and torque, the targets applied, joint positions
and velocities) and :data:`OBJECT_FIELDS`. The header has no joint count: a version-2 COMMAND or
STATE states it by its length (see :func:`joint_count`).

The RESET states the client's pacing mode and control period, and the server refuses a client
whose mode or period differs from its own; its version byte is the protocol the session
speaks. A server that does not speak that version answers with ONE error line
(:attr:`ErrorCode.VERSION_MISMATCH`, sent as a version-1 ERROR, whose layout every version
shares) naming the versions it speaks; a version-1 client is served as before version 2
existed. The header stays the same in every version.
"""

from __future__ import annotations

import enum
import functools
import os
import stat
import struct
import zlib
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from .._errors import FileFormatError, InvalidInputError
from ..sim import Measurement

__all__ = [
    "HEADER",
    "MAGIC",
    "MAX_PACKET_BYTES",
    "MODES",
    "MODE_CODES",
    "OBJECT_FIELDS",
    "POSE_STATE_FIELDS",
    "STATE_FIELDS",
    "STATE_LAYOUTS",
    "SUPPORTED_VERSIONS",
    "TAG_BYTES",
    "VERSION",
    "AuthenticationError",
    "ErrorCode",
    "Flag",
    "MalformedPacketError",
    "Mode",
    "NonFiniteValuesError",
    "Packet",
    "PacketType",
    "UnsupportedVersionError",
    "check_key",
    "check_mode",
    "decode",
    "dt_code",
    "encode",
    "joint_count",
    "read_key",
    "split_command",
    "split_state",
    "state_size",
    "state_values",
]

MAGIC = b"CM"
VERSION = 2  # the newest version; encode() writes version 1 unless told
SUPPORTED_VERSIONS = (1, 2)
HEADER = struct.Struct("<2sBBIIdHBBI")
_CRC = struct.Struct("<I")
TAG_BYTES = 32  # HMAC-SHA256
MAX_PACKET_BYTES = 4096
_MAX_COUNT = 255
_MIN_KEY_BYTES = 16
_MIN_KEY_DISTINCT = 8  # distinct byte values: 16 spaces or a run of zeros is no key

Mode = Literal["realtime", "lockstep"]
MODES: tuple[str, ...] = ("realtime", "lockstep")
# The RESET's flags field: which pacing the client expects (0: not said, always refused).
MODE_CODES: dict[str, int] = {"realtime": 1, "lockstep": 2}


class PacketType(enum.IntEnum):
    """What a packet is."""

    RESET = 1
    COMMAND = 2
    STATE = 3
    ERROR = 4
    CHALLENGE = 5  # with a shared key: the server's answer to a HELLO (see ._handshake)


class Flag(enum.IntFlag):
    """Status bits of a STATE packet: what the server did to keep the arms safe."""

    NONE = 0
    HOLD = 1  # watchdog: commands stopped arriving, the arms hold position
    VELOCITY_CLAMPED = 2  # the command was slowed to the velocity limit
    ACCELERATION_CLAMPED = 4  # the command was smoothed to the acceleration limit
    FORCE_STOP = 8  # a measured force exceeded the limit: stopped until the next reset
    COMMAND_REJECTED = 16  # the last command was refused (workspace, reach, non-finite)
    WORKSPACE_LIMITED = 32  # the command was slowed to stop at the workspace boundary
    ANGULAR_VELOCITY_CLAMPED = 64  # the commanded rotation was slowed to the angular limit
    ANGULAR_ACCELERATION_CLAMPED = 128  # the commanded rotation was smoothed to its limit
    RESET_INCOMPLETE = 256  # the arms settled away from the reset's pose (beyond its tolerance)


class ErrorCode(enum.IntEnum):
    """Why an ERROR packet was sent (its flags field)."""

    REFUSED = 1  # the reset or command was refused (workspace, reach, shape): the arms hold
    NOT_OWNER = 2  # another client owns the session
    SESSION_ENDED = 3  # the sender's session ended (server shutdown, expiry, internal error)
    MODE_MISMATCH = 4  # the client's pacing mode is not the server's
    INTERNAL = 5  # the server failed while handling the packet
    VERSION_MISMATCH = 6  # the server does not speak the reset's protocol version
    DT_MISMATCH = 7  # the client's control period is not the server's
    AUTH_FAILED = 8  # unauthenticated notice: the datagram failed authentication (no secret)


class MalformedPacketError(InvalidInputError):
    """A datagram that is not a valid packet (length, magic, version, checksum, contents)."""


class AuthenticationError(MalformedPacketError):
    """A datagram whose HMAC-SHA256 tag does not match the shared key (or that has none)."""


class NonFiniteValuesError(MalformedPacketError):
    """An intact RESET or COMMAND whose payload holds NaN or infinite values.

    Attributes
    ----------
    packet : Packet
        The packet as sent (its values included), so that a server can refuse it by name.
    """

    def __init__(self, message: str, packet: Packet) -> None:
        super().__init__(message)
        self.packet = packet


class UnsupportedVersionError(MalformedPacketError):
    """An intact datagram (checksum and tag good) of a protocol version not spoken here.

    Attributes
    ----------
    version, kind, seq : int
        The datagram's version, packet type and sequence number, so that a server can answer a
        reset with one error line.
    """

    def __init__(self, message: str, version: int, kind: int, seq: int) -> None:
        super().__init__(message)
        self.version, self.kind, self.seq = version, kind, seq


def check_mode(mode: object, name: str = "mode") -> str:
    """Validate a pacing mode name, ``"realtime"`` or ``"lockstep"``."""
    if mode not in MODES:
        raise InvalidInputError(f"{name} must be one of {', '.join(MODES)}, got {mode!r}")
    return str(mode)


def dt_code(dt: float) -> int:
    """A control period as a RESET states it (its ack field): microseconds, rounded."""
    return int(round(dt * 1e6))


def check_key(key: object, name: str = "key") -> bytes:
    """Validate a shared key: bytes, at least 16 of them, at least 8 distinct byte values.

    The rule refuses what carries no entropy (a run of one byte, a few repeated characters, an
    empty or short file) without judging real keys: 32 random bytes hold about 30 distinct
    values (``head -c 32 /dev/urandom``, ``secrets.token_bytes(32)``).
    """
    if not isinstance(key, bytes):
        raise InvalidInputError(f"{name} must be bytes (see read_key), got {type(key).__name__}")
    if len(key) < _MIN_KEY_BYTES:
        raise InvalidInputError(f"{name} holds {len(key)} bytes, a shared key needs at least "
                                f"{_MIN_KEY_BYTES}")
    distinct = len(set(key))
    if distinct < _MIN_KEY_DISTINCT:
        raise InvalidInputError(
            f"{name} holds only {distinct} distinct byte value(s), a shared key needs at least "
            f"{_MIN_KEY_DISTINCT} (make one with: head -c 32 /dev/urandom)")
    return key


def read_key(path: str | os.PathLike[str]) -> bytes:
    """The shared key in the file at ``path`` (its bytes, trailing newline stripped).

    Like ssh with a private key, refuses a file that is not a regular file (a FIFO, a device
    such as /dev/zero: checked before anything is read, so nothing blocks), that its group or
    others may read or write (mode & 0o077: ``chmod 600``), or whose key fails
    :func:`check_key`. Raises :class:`FileFormatError` naming the file and why.
    """
    name = os.fspath(path)
    try:
        flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0)
        fd = os.open(name, flags)
    except OSError as error:
        raise FileFormatError(f"cannot read the key file {name}: {error.strerror}") from None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            raise FileFormatError(f"the key file {name} is not a regular file "
                                  f"({_file_kind(info.st_mode)})")
        mode = stat.S_IMODE(info.st_mode)
        if mode & 0o077:
            raise FileFormatError(
                f"the key file {name} has mode {mode:04o}, open to its group or others: "
                f"chmod 600 {name}")
        key = os.read(fd, 4096).rstrip(b"\r\n")
    except OSError as error:
        raise FileFormatError(f"cannot read the key file {name}: {error.strerror}") from None
    finally:
        os.close(fd)
    try:
        return check_key(key, f"the key file {name}")
    except InvalidInputError as error:
        raise FileFormatError(str(error)) from None


def _file_kind(mode: int) -> str:
    for test, kind in ((stat.S_ISFIFO, "a FIFO"), (stat.S_ISCHR, "a character device"),
                       (stat.S_ISBLK, "a block device"), (stat.S_ISDIR, "a directory"),
                       (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return kind
    return "not a file"


# Per-agent fields of a STATE payload after the leading time value: (name, values per agent),
# with "d" meaning n_dims. "position" and "force" are Measurement.position/.force; the others
# are Measurement.extra entries of the same names.
STATE_FIELDS: tuple[tuple[str, int | str], ...] = (
    ("position", "d"),
    ("force", "d"),
    ("position_3d", 3),
    ("force_3d", 3),
    ("torque_3d", 3),
    ("orientation", 4),
    ("target_3d", 3),
)
# Version 2: full poses and wrenches, applied targets, and joint states ("j": n_joints, told by
# the payload's length). Orientations are unit quaternions (qw, qx, qy, qz), world frame.
POSE_STATE_FIELDS: tuple[tuple[str, int | str], ...] = (
    ("position", "d"),
    ("force", "d"),
    ("position_3d", 3),
    ("orientation", 4),
    ("force_3d", 3),
    ("torque_3d", 3),
    ("target_3d", 3),
    ("target_orientation", 4),
    ("joint_position", "j"),
    ("joint_velocity", "j"),
)
STATE_LAYOUTS: dict[int, tuple[tuple[str, int | str], ...]] = {1: STATE_FIELDS,
                                                              2: POSE_STATE_FIELDS}
# Scene-wide fields after the per-agent ones (Measurement.extra entries; zeros when absent).
OBJECT_FIELDS: tuple[tuple[str, int], ...] = (("object_position", 3), ("object_orientation", 4))
_QUATERNION = 4


@dataclass(frozen=True)
class Packet:
    """One decoded packet.

    Attributes
    ----------
    type : PacketType
    seq : int
        Sender's sequence number.
    ack : int
        Sequence number acknowledged (states and errors), else 0.
    timestamp : float
        Sender's monotonic clock when sent, s.
    flags : Flag
    n_agents, n_dims : int
    values : ndarray
        The float64 payload (empty for ERROR).
    text : str
        The message of an ERROR packet, else "".
    version : int
        Protocol version of the packet.
    n_joints : int
        Joints per arm a version-2 COMMAND (joint targets; 0: none) or STATE carries, else 0.
    """

    type: PacketType
    seq: int
    ack: int
    timestamp: float
    flags: Flag
    n_agents: int
    n_dims: int
    values: NDArray[np.float64]
    text: str = ""
    version: int = 1
    n_joints: int = 0

    @property
    def error(self) -> ErrorCode | None:
        """Why an ERROR packet was sent (None for other packets or an unknown code)."""
        if self.type is not PacketType.ERROR:
            return None
        try:
            return ErrorCode(int(self.flags))
        except ValueError:
            return None


def _width(width: int | str, n_dims: int, n_joints: int) -> int:
    return n_dims if width == "d" else n_joints if width == "j" else int(width)


def state_size(n_agents: int, n_dims: int, *, version: int = 1, n_joints: int = 0) -> int:
    """Number of float64 values in a STATE payload."""
    return _state_slots(n_agents, n_dims, version, n_joints)[1]


@functools.lru_cache(maxsize=64)
def _state_slots(n_agents: int, n_dims: int, version: int, n_joints: int
                 ) -> tuple[tuple[tuple[str, int, int], ...], int]:
    """Where each field of a STATE payload goes, (name, start, stop) after the leading ``t``,
    and the payload's size: computed once per shape, not for every state sent."""
    slots = []
    cursor = 1
    for name, width in STATE_LAYOUTS[version]:
        size = n_agents * _width(width, n_dims, n_joints)
        slots.append((name, cursor, cursor + size))
        cursor += size
    for name, width in OBJECT_FIELDS:
        slots.append((name, cursor, cursor + width))
        cursor += width
    return tuple(slots), cursor


def command_size(n_agents: int, n_dims: int, *, version: int = 1, n_joints: int = 0) -> int:
    """Number of float64 values in a RESET or COMMAND payload (joints: version-2 COMMAND)."""
    if version == 1:
        return n_agents * n_dims
    return n_agents * (n_dims + _QUATERNION + n_joints)


def joint_count(kind: PacketType, n_agents: int, n_dims: int, version: int,
                n_values: int) -> int:
    """Joints per arm that a payload of ``n_values`` float64 values carries.

    Raises :class:`InvalidInputError` naming the expected sizes when ``n_values`` fits no joint
    count (version 1, RESET and ERROR packets carry none).
    """
    fixed = _size(kind, n_agents, n_dims, version, 0)
    if kind is PacketType.ERROR:
        return 0
    per_joint = (n_agents if kind is PacketType.COMMAND else 2 * n_agents) if (
        version == 2 and kind in (PacketType.COMMAND, PacketType.STATE)) else 0
    extra = n_values - fixed
    if extra == 0 or (per_joint and extra > 0 and extra % per_joint == 0
                      and extra // per_joint <= _MAX_COUNT):
        return extra // per_joint if per_joint else 0
    more = f" plus {per_joint} per joint" if per_joint else ""
    raise InvalidInputError(
        f"a version-{version} {kind.name} packet for {n_agents} agent(s) x {n_dims} dim(s) "
        f"carries {fixed} values{more}, got {n_values}")


def _size(kind: PacketType, n_agents: int, n_dims: int, version: int, n_joints: int) -> int:
    if kind is PacketType.STATE:
        return state_size(n_agents, n_dims, version=version, n_joints=n_joints)
    if kind is PacketType.ERROR:
        return 0
    return command_size(n_agents, n_dims, version=version, n_joints=n_joints)


def split_state(packet: Packet) -> dict[str, NDArray[np.float64] | float]:
    """The named arrays of a STATE packet: ``t``, then (n_agents, width) arrays, then the
    scene-wide arrays of :data:`OBJECT_FIELDS`."""
    n, d, j = packet.n_agents, packet.n_dims, packet.n_joints
    values = packet.values
    out: dict[str, NDArray[np.float64] | float] = {"t": float(values[0])}
    cursor = 1
    for name, width in STATE_LAYOUTS[packet.version]:
        size = _width(width, d, j)
        out[name] = values[cursor:cursor + n * size].reshape(n, size)
        cursor += n * size
    for name, width in OBJECT_FIELDS:
        out[name] = values[cursor:cursor + width]
        cursor += width
    return out


def split_command(packet: Packet) -> tuple[NDArray[np.float64], NDArray[np.float64] | None,
                                           NDArray[np.float64] | None]:
    """Positions (n_agents, n_dims), orientations (n_agents, 4) and joint targets
    (n_agents, n_joints) of a RESET or COMMAND; None for what the packet does not carry."""
    n, d = packet.n_agents, packet.n_dims
    if packet.version == 1:
        return packet.values.reshape(n, d), None, None
    rows = packet.values.reshape(n, -1)
    joints = rows[:, d + _QUATERNION:] if packet.n_joints else None
    return rows[:, :d], rows[:, d:d + _QUATERNION], joints


def state_values(measurement: Measurement, *, version: int = 1) -> NDArray[np.float64]:
    """The STATE payload of ``measurement`` in the layout of :data:`STATE_LAYOUTS`
    ``[version]`` (fields missing from ``measurement.extra`` are zeros; version 2 takes the
    joint count from ``extra["joint_position"]``).

    Raises :class:`InvalidInputError` naming the field when one holds fewer values than the
    layout gives it.
    """
    n, d = np.shape(measurement.position)
    extra = measurement.extra
    joints = extra.get("joint_position")
    j = 0 if joints is None else int(np.shape(joints)[-1])
    slots, size = _state_slots(n, d, version, j)
    out = np.zeros(size)
    out[0] = measurement.t
    for name, start, stop in slots:
        value = (measurement.position if name == "position" else
                 measurement.force if name == "force" else extra.get(name))
        if value is None:
            continue
        flat = np.ravel(value)
        if flat.size != stop - start:  # a longer field would mix agents: refused as well
            raise InvalidInputError(
                f"measurement {name} holds {flat.size} values, a version-{version} state for "
                f"{n} agent(s) x {d} dim(s) needs {stop - start}")
        out[start:stop] = flat
    return out


def encode(
    kind: PacketType,
    seq: int,
    timestamp: float,
    n_agents: int,
    n_dims: int,
    values: NDArray[np.float64] | None = None,
    *,
    ack: int = 0,
    flags: int = 0,
    text: str = "",
    version: int = 1,
) -> bytes:
    """One packet of protocol ``version``; raises :class:`InvalidInputError` for values that
    do not fit the format.

    With a shared key, the client and server add the trailer of :mod:`._handshake`.
    """
    kind = PacketType(kind)
    if version not in SUPPORTED_VERSIONS:
        raise InvalidInputError(f"version must be one of {_listed(SUPPORTED_VERSIONS)}, got "
                                f"{version!r}")
    for name, value, top in (("seq", seq, 2**32 - 1), ("ack", ack, 2**32 - 1),
                             ("n_agents", n_agents, _MAX_COUNT), ("n_dims", n_dims, _MAX_COUNT),
                             ("flags", int(flags), 2**16 - 1)):
        if not 0 <= int(value) <= top:
            raise InvalidInputError(f"{name} must be in [0, {top}], got {value}")
    if kind in _TEXT_TYPES:
        payload = text.encode("utf-8")[:1024]
    else:
        array = np.ascontiguousarray(values if values is not None else [], dtype="<f8").ravel()
        if version == 1 or kind is PacketType.RESET:
            want = _size(kind, n_agents, n_dims, version, 0)
            if array.size != want:
                raise InvalidInputError(
                    f"a {kind.name} packet for {n_agents} agent(s) x {n_dims} dim(s) carries "
                    f"{want} values, got {array.size}"
                )
        else:
            joint_count(kind, n_agents, n_dims, version, array.size)
        payload = array.tobytes()
    head = HEADER.pack(MAGIC, version, int(kind), int(seq), int(ack), float(timestamp),
                       int(flags), int(n_agents), int(n_dims), len(payload))
    body = head + payload
    return body + _CRC.pack(zlib.crc32(body))


def _listed(versions: tuple[int, ...]) -> str:
    return ", ".join(str(v) for v in versions)


def decode(data: bytes, versions: tuple[int, ...] = SUPPORTED_VERSIONS) -> Packet:
    """Parse and check one packet; raises :class:`MalformedPacketError` saying why it is bad.

    With a shared key the caller checks the datagram's trailer and tag first (see
    :mod:`._handshake`) and passes the packet before it. An intact packet of a version outside
    ``versions`` raises :class:`UnsupportedVersionError`; a RESET or COMMAND holding NaN or
    infinite values raises :class:`NonFiniteValuesError` (which carries the packet).
    """
    if not isinstance(data, (bytes, bytearray, memoryview)):
        raise MalformedPacketError(f"packet must be bytes, got {type(data).__name__}")
    data = bytes(data)
    if len(data) < HEADER.size + _CRC.size:
        raise MalformedPacketError(
            f"packet too short: {len(data)} bytes, a packet has at least "
            f"{HEADER.size + _CRC.size}"
        )
    if len(data) > MAX_PACKET_BYTES:
        raise MalformedPacketError(f"packet too long: {len(data)} bytes > {MAX_PACKET_BYTES}")
    (crc,) = _CRC.unpack_from(data, len(data) - _CRC.size)
    if zlib.crc32(data[:-_CRC.size]) != crc:
        raise MalformedPacketError("packet checksum (CRC32) does not match")
    magic, version, kind, seq, ack, stamp, flags, n_agents, n_dims, size = HEADER.unpack_from(data)
    if magic != MAGIC:
        raise MalformedPacketError(f"bad magic {magic!r}, expected {MAGIC!r}")
    if version not in versions:
        raise UnsupportedVersionError(
            f"unsupported protocol version {version}, expected {' or '.join(map(str, versions))}",
            version, kind, seq)
    if size != len(data) - HEADER.size - _CRC.size:
        raise MalformedPacketError(
            f"payload length field says {size} bytes, the packet holds "
            f"{len(data) - HEADER.size - _CRC.size}"
        )
    try:
        kind = PacketType(kind)
    except ValueError:
        raise MalformedPacketError(f"unknown packet type {kind}") from None
    if not np.isfinite(stamp):
        raise MalformedPacketError("packet timestamp is not finite")
    payload = data[HEADER.size:HEADER.size + size]
    if kind in _TEXT_TYPES:
        return Packet(kind, seq, ack, stamp, Flag(flags), n_agents, n_dims, np.empty(0),
                      payload.decode("utf-8", errors="replace"), version)
    if n_agents < 1 or n_dims < 1:
        raise MalformedPacketError(f"{kind.name} packet with {n_agents} agents x {n_dims} dims")
    n_joints = _decoded_joints(kind, n_agents, n_dims, version, size)
    values = np.frombuffer(payload, dtype="<f8").astype(np.float64)
    packet = Packet(kind, seq, ack, stamp, Flag(flags), n_agents, n_dims, values, "", version,
                    n_joints)
    finite = np.isfinite(values)
    if not np.all(finite):
        bad = int(np.argmin(finite))
        raise NonFiniteValuesError(
            f"{kind.name} payload holds NaN or infinite values (value {bad} of {values.size} "
            f"is {values[bad]})", packet)
    return packet


_TEXT_TYPES = (PacketType.ERROR, PacketType.CHALLENGE)


def _decoded_joints(kind: PacketType, n_agents: int, n_dims: int, version: int,
                    size: int) -> int:
    if size % 8 == 0 and (version == 2 and kind is not PacketType.RESET):
        try:
            return joint_count(kind, n_agents, n_dims, version, size // 8)
        except InvalidInputError as error:
            raise MalformedPacketError(str(error)) from None
    want = _size(kind, n_agents, n_dims, version, 0)
    if size != 8 * want:
        raise MalformedPacketError(
            f"{kind.name} payload of {size} bytes, expected {8 * want} for {n_agents} agent(s)"
            f" x {n_dims} dim(s)"
        )
    return 0

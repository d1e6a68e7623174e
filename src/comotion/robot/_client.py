"""The streaming client: a :class:`comotion.sim.Plant` whose arms are behind a UDP robot server."""

from __future__ import annotations

import secrets
import select
import socket
import time
from collections.abc import Callable
from types import MappingProxyType
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .._errors import InvalidInputError, SafetyError
from ..sim import Measurement
from ..validation import check_array, check_int, check_positive
from ._handshake import (
    ReplayWindow,
    SessionKeys,
    Stage,
    Trailer,
    check_nonce_echo,
    check_tag,
    handshake_key,
    seal,
    unseal,
)
from ._protocol import (
    MAX_PACKET_BYTES,
    MODE_CODES,
    SUPPORTED_VERSIONS,
    TAG_BYTES,
    AuthenticationError,
    ErrorCode,
    Flag,
    MalformedPacketError,
    Mode,
    Packet,
    PacketType,
    check_key,
    check_mode,
    decode,
    dt_code,
    split_state,
)
from ._protocol import encode as encode_packet

__all__ = ["ResetIncompleteError", "RobotConnectionError", "UdpPlant"]


_RECV_BYTES = MAX_PACKET_BYTES + 4 * TAG_BYTES + 1
# Reads an answer: the decoded packet if the datagram (from that address) answers, else None.
_Accept = Callable[[bytes, Any], "Packet | None"]


class RobotConnectionError(SafetyError):
    """States stopped arriving from the robot server, or the session ended or belongs to another
    client; the skill was stopped."""


class ResetIncompleteError(SafetyError):
    """The server's reset settled away from the asked pose (:attr:`Flag.RESET_INCOMPLETE`).

    Attributes
    ----------
    measurement : Measurement
        Where the arms are (they hold there; ``extra["reset_error_m"]``, the largest distance
        of an arm from the asked position, m).
    """

    def __init__(self, message: str, measurement: Measurement) -> None:
        super().__init__(message)
        self.measurement = measurement


class UdpPlant:
    """Drive the arms of a :class:`RobotServer` as a plant, one command per control period.

    Parameters
    ----------
    port : int
        The server's UDP port.
    n_agents, n_dims : int
        Shape of commands and positions; must match the server's plant.
    host : str
        The server's address (loopback by default).
    dt : float
        Control period, s.
    mode : {"realtime", "lockstep"}
        Must match the server's (the reset says it, and ``dt``; the server refuses a mismatch
        of either with one line, raised as :class:`InvalidInputError`):
        ``"lockstep"`` (each command is answered by one state) or ``"realtime"`` (each step sends
        the command and waits for the first periodic state that acknowledges it, i.e. measured
        after the command was applied). Either way a command whose acknowledgement does not
        come is sent again (same sequence number; the server drops duplicates).
    version : {1, 2}
        Protocol version (see :mod:`comotion.robot`): 1 sends positions, the tools keep the
        scene's orientation; 2 sends full tool poses (``reset(position, orientations)``,
        ``step(command, orientations, joints)``) and reads back wrenches and joint states. A
        server that does not speak the version refuses the reset with one line, raised as
        :class:`InvalidInputError` (the client does not fall back on its own).
    key : bytes, optional
        The server's shared key (see :func:`read_key`): every reset opens a session with the
        handshake of :mod:`comotion.robot` (fresh nonces of both sides), and every datagram
        carries the session's HMAC-SHA256 tag; states without a valid one, of another session,
        or replayed within this one are dropped.
    retransmit_s : float
        Lockstep: time to wait for the answer before sending the command again, s.
    state_timeout_s : float
        Time without any new state after which the client stops the skill and raises
        :class:`RobotConnectionError`, s.
    reset_timeout_s : float
        Time a reset may take (the server places the arms and lets them settle), s.

    Notes
    -----
    Measurements carry the server's flags (``extra["flags"]``), the full 3-D poses, forces and
    torques, and the held object's pose. A FORCE_STOP flag from the server raises
    :class:`SafetyError`: the skill stops cleanly and the arms stay stopped until a reset. The
    server saying the session ended, or that another client owns it, raises
    :class:`RobotConnectionError`. A reset whose arms settled farther from the asked pose than
    the server's tolerance raises :class:`ResetIncompleteError` (the arms hold where they
    are, the error carries the measurement).
    """

    def __init__(
        self,
        port: int,
        *,
        n_agents: int,
        n_dims: int,
        host: str = "127.0.0.1",
        dt: float = 0.005,
        mode: Mode = "realtime",
        version: int = 1,
        key: bytes | None = None,
        retransmit_s: float = 0.02,
        state_timeout_s: float = 0.5,
        reset_timeout_s: float = 10.0,
    ) -> None:
        self.port = check_int("port", port, minimum=1, maximum=65535)
        self.n_agents = check_int("n_agents", n_agents, minimum=1, maximum=255)
        self.n_dims = check_int("n_dims", n_dims, minimum=1, maximum=255)
        self.dt = check_positive("dt", dt)
        self.retransmit_s = check_positive("retransmit_s", retransmit_s)
        self.state_timeout_s = check_positive("state_timeout_s", state_timeout_s)
        self.reset_timeout_s = check_positive("reset_timeout_s", reset_timeout_s)
        self.mode = check_mode(mode)
        if version not in SUPPORTED_VERSIONS:
            raise InvalidInputError(f"version must be one of "
                                    f"{', '.join(map(str, SUPPORTED_VERSIONS))}, got {version!r}")
        self.version = int(version)
        self._orientation: np.ndarray | None = None  # the last commanded (version 2)
        self.key = None if key is None else check_key(key)
        self._handshake_key = None if key is None else handshake_key(key)
        # a real-time server answers with its next periodic state: allow two periods for it
        self._retransmit_interval = self.retransmit_s if mode == "lockstep" else max(
            self.retransmit_s, 2.0 * self.dt)
        self.host = host
        # not connected: the session's answers come from a port of its own (announced by the
        # reset's answer); every datagram's source is checked here
        try:
            self._server_host = socket.gethostbyname(host)
        except (OSError, UnicodeError) as error:
            raise InvalidInputError(f"cannot resolve the robot server's host {host!r}: "
                                    f"{error}") from None
        loopback = self._server_host.startswith("127.")
        self._socket = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self._socket.bind((self._server_host if loopback else "0.0.0.0", 0))
        self._socket.setblocking(False)
        self._dest: tuple[str, int] = (self._server_host, self.port)
        self._keys: SessionKeys | None = None
        self._window = ReplayWindow()
        self._seq = 0
        self._last_state_seq = -1
        self._stopped = True
        self.stats: dict[str, int] = {"sent": 0, "retransmitted": 0, "states": 0,
                                      "ignored": 0, "malformed": 0, "bad_tag": 0,
                                      "replayed": 0, "auth_failed_notices": 0}

    # -- the Plant protocol -------------------------------------------------------------------
    def reset(self, position: ArrayLike, orientations: ArrayLike | None = None) -> Measurement:
        """Ask the server to place the arms at ``position`` (n_agents, n_dims), m, at rest.

        Version 2: with the tools at ``orientations`` (n_agents, 4), unit quaternions (qw, qx,
        qy, qz), world frame (required).
        """
        position = check_array("position", position, shape=(self.n_agents, self.n_dims))
        values = position
        if self.version == 2:
            if orientations is None:
                raise InvalidInputError("a version-2 reset needs orientations (n_agents, 4)")
            orientation = self._check_orientations(orientations)
            values = np.hstack((position, orientation))
        elif orientations is not None:
            raise InvalidInputError("orientations need protocol version 2 (version=2)")
        self._flush()
        self._last_state_seq = -1
        if self.key is None:
            packet = self._plain_reset(values)
        else:
            packet = self._handshake(values)
        if self.version == 2:
            self._orientation = orientation
        self._stopped = False
        measurement = self._measurement(packet, position)
        if packet.flags & Flag.RESET_INCOMPLETE:
            self._stopped = True
            raise ResetIncompleteError(
                f"the robot server's reset settled {measurement.extra['reset_error_m'] * 1e3:.1f}"
                " mm from the asked position; the arms hold there: reset again", measurement)
        return measurement

    def step(self, command: ArrayLike, orientations: ArrayLike | None = None,
             joints: ArrayLike | None = None) -> Measurement:
        """Send ``command`` (n_agents, n_dims), m, and return the state that answers it.

        Version 2: ``orientations`` (n_agents, 4), unit quaternions (default: the last
        commanded ones), and optional joint targets ``joints`` (n_agents, n_joints), rad, the
        posture the arms' null space is pulled to.
        """
        command = check_array("command", command, shape=(self.n_agents, self.n_dims))
        if self._stopped:
            raise RobotConnectionError(
                "the robot link is stopped (no reset yet, or states stopped arriving); "
                "call reset(position)")
        values = command
        if self.version == 2:
            orientation = (self._orientation if orientations is None
                           else self._check_orientations(orientations))
            parts = [command, orientation]
            if joints is not None:
                parts.append(check_array("joints", joints, shape=(self.n_agents, None)))
            values = np.hstack(parts)
        elif orientations is not None or joints is not None:
            raise InvalidInputError("orientations and joints need protocol version 2 "
                                    "(version=2)")
        seq = self._next_seq()
        packet = self._exchange(self._builder(PacketType.COMMAND, seq, values, self._keys),
                                self._state_reader(seq, self._dest, self._keys),
                                self.state_timeout_s, self._dest, "no state")
        if self.version == 2:
            self._orientation = orientation
        if packet.flags & Flag.FORCE_STOP:
            self._stopped = True
            raise SafetyError("the robot server stopped the arms: a measured force exceeded "
                              "its limit; reset to continue")
        return self._measurement(packet)

    def _check_orientations(self, orientations: ArrayLike) -> np.ndarray:
        quats = check_array("orientations", orientations, shape=(self.n_agents, 4))
        norms = np.linalg.norm(quats, axis=1)
        if np.any(np.abs(norms - 1.0) > 1e-3):
            arm = int(np.argmax(np.abs(norms - 1.0)))
            raise InvalidInputError(f"orientations for arm {arm} must be a unit quaternion "
                                    f"(qw, qx, qy, qz), got norm {norms[arm]:.4g}")
        return quats / norms[:, None]

    def close(self) -> None:
        """Close the socket."""
        self._stopped = True
        self._socket.close()

    def __enter__(self) -> UdpPlant:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- resets and the handshake --------------------------------------------------------------
    def _next_seq(self) -> int:
        self._seq += 1
        return self._seq

    def _plain_reset(self, values: np.ndarray) -> Packet:
        """Without a key: the RESET, answered from the session's port on the server's host."""
        seq = self._next_seq()
        answered: list[Any] = []
        read = self._state_reader(seq, None, None, answered)
        packet = self._exchange(self._builder(PacketType.RESET, seq, values, None), read,
                                self.reset_timeout_s, (self._server_host, self.port), "no state")
        self._dest = answered[0]
        return packet

    def _handshake(self, values: np.ndarray) -> Packet:
        """With a key: HELLO (a fresh client nonce), the server's CHALLENGE (its nonce and
        cookie), then the RESET as OPEN under the session key both nonces give."""
        main = (self._server_host, self.port)
        client_nonce = secrets.token_bytes(32)
        seq = self._next_seq()
        notices_before = self.stats["auth_failed_notices"]
        challenge: list[Trailer] = []

        def read_challenge(data: bytes, source: Any) -> Packet | None:
            trailer = self._unseal(data, source, self._handshake_key, Stage.CHALLENGE)
            if trailer is None:
                return None
            try:
                check_nonce_echo(trailer, client_nonce)
                packet = decode(trailer.packet)
            except MalformedPacketError:
                self.stats["ignored"] += 1
                return None
            if packet.type is not PacketType.CHALLENGE or packet.ack != seq:
                self.stats["ignored"] += 1
                return None
            challenge.append(trailer)
            return packet

        hello = self._builder(PacketType.RESET, seq, values, None, Stage.HELLO, client_nonce)
        try:
            self._exchange(hello, read_challenge, self.reset_timeout_s, main, "no challenge")
        except RobotConnectionError:
            if self.stats["auth_failed_notices"] > notices_before:
                raise RobotConnectionError(
                    f"no valid answer to the handshake from the robot server at {self.host}:"
                    f"{self.port} for {self.reset_timeout_s:g} s: the server says this client's "
                    "datagrams fail authentication (an unauthenticated notice): the two sides' "
                    "keys differ") from None
            raise
        trailer = challenge[0]
        assert self.key is not None
        keys = SessionKeys.derive(self.key, client_nonce, trailer.server_nonce)
        seq = self._next_seq()
        answered: list[Any] = []
        opening = self._builder(PacketType.RESET, seq, values, keys, Stage.OPEN, client_nonce,
                                trailer.server_nonce, trailer.issued, trailer.cookie)
        packet = self._exchange(opening, self._state_reader(seq, None, keys, answered),
                                self.reset_timeout_s, main, "no state")
        self._keys, self._dest = keys, answered[0]
        self._window = ReplayWindow()
        self._window.mark(packet.seq)
        return packet

    def _builder(self, kind: PacketType, seq: int, values: np.ndarray,
                 keys: SessionKeys | None, stage: Stage = Stage.SESSION,
                 *fields: Any) -> Callable[[float], bytes]:
        """The datagram of ``kind`` sent at a given time (a retransmission is stamped afresh,
        so that it is not stale for being resent); sealed when there is a key."""
        reset = kind is PacketType.RESET
        flags = MODE_CODES[self.mode] if reset else 0
        ack = dt_code(self.dt) if reset else 0

        def build(stamp: float) -> bytes:
            packet = encode_packet(kind, seq, stamp, self.n_agents, self.n_dims, values,
                                   flags=flags, ack=ack, version=self.version)
            if self.key is None:
                return packet
            if stage is Stage.HELLO:
                assert self._handshake_key is not None
                return seal(packet, stage, self._handshake_key, *fields)
            assert keys is not None
            if stage is Stage.SESSION:
                return seal(packet, stage, keys.client, keys.session_id, 0)
            return seal(packet, stage, keys.client, *fields)

        return build

    # -- exchange ------------------------------------------------------------------------------
    def _exchange(self, build: Callable[[float], bytes], accept: _Accept, timeout: float,
                  dest: tuple[str, int], missing: str) -> Packet:
        """Send a datagram to ``dest`` (again every retransmit interval) and return the first
        packet ``accept`` takes as its answer."""
        self._send(build(time.monotonic()), dest)
        started = last_sent = time.monotonic()
        while True:
            now = time.monotonic()
            if now - started > timeout:
                # the process may have been stopped as a whole (the server thread with it):
                # send once more and give the answer one interval before giving up
                self._send(build(now), dest)
                packet = self._receive(self._retransmit_interval, accept)
                if packet is not None:
                    return packet
                self._stopped = True
                raise RobotConnectionError(
                    f"{missing} from the robot server at {self.host}:{self.port} for "
                    f"{timeout:g} s; the skill was stopped")
            if now - last_sent > self._retransmit_interval:
                self._send(build(now), dest)
                self.stats["retransmitted"] += 1
                last_sent = now
            wait = self._retransmit_interval - (now - last_sent)
            packet = self._receive(max(wait, 0.0), accept)
            if packet is not None:
                return packet

    def _state_reader(self, seq: int, source: tuple[str, int] | None,
                      keys: SessionKeys | None, answered: list[Any] | None = None) -> _Accept:
        """Accept the first new STATE acknowledging ``seq`` from ``source`` (None: from any
        port of the server's host, noted in ``answered``), under ``keys`` if there is a key."""

        def read(data: bytes, origin: Any) -> Packet | None:
            if origin[0] != self._server_host or (source is not None and origin != source):
                self.stats["ignored"] += 1
                return None
            packet = self._session_packet(data, origin, keys)
            if packet is None:
                return None
            if packet.type is PacketType.ERROR:
                self._on_error(packet, seq)
                return None
            if (packet.type is not PacketType.STATE or packet.seq <= self._last_state_seq
                    or packet.version != self.version
                    or (packet.n_agents, packet.n_dims) != (self.n_agents, self.n_dims)
                    or packet.ack < seq):  # ack < seq: from before this packet was applied
                self.stats["ignored"] += 1
                return None
            self._last_state_seq = packet.seq
            self.stats["states"] += 1
            if answered is not None:
                answered.append(origin)
            return packet

        return read

    def _session_packet(self, data: bytes, origin: Any,
                        keys: SessionKeys | None) -> Packet | None:
        """The packet of a datagram of this session (with a key: its tag verified, its session
        id and a fresh sequence number checked), or None (counted)."""
        if self.key is None:
            return self._decode(data)
        assert keys is not None
        trailer = self._unseal(data, origin, keys.server, Stage.SESSION)
        if trailer is None:
            return None
        # the port the trailer names is not checked against the origin: a relay (or NAT) in
        # between changes it, and a datagram redirected by an attacker is still only a copy
        if trailer.session_id != keys.session_id:
            self.stats["ignored"] += 1
            return None
        packet = self._decode(trailer.packet)
        if packet is None:
            return None
        if keys is self._keys and self._window.seen(packet.seq):
            self.stats["replayed"] += 1
            return None
        if keys is self._keys:
            self._window.mark(packet.seq)
        return packet

    def _unseal(self, data: bytes, origin: Any, mac_key: bytes | None,
                stage: Stage) -> Trailer | None:
        """The trailer of a keyed datagram of ``stage`` whose tag verifies, or None (counted;
        an unauthenticated notice from the server is counted as such)."""
        if origin[0] != self._server_host:
            self.stats["ignored"] += 1
            return None
        try:
            trailer = unseal(data)
            if trailer.stage is not stage:
                self.stats["ignored"] += 1
                return None
            assert mac_key is not None
            check_tag(data, mac_key)
        except AuthenticationError:
            notice = self._decode(data, count=False)
            if notice is not None and notice.error is ErrorCode.AUTH_FAILED:
                self.stats["auth_failed_notices"] += 1  # unauthenticated: noted, not obeyed
            else:
                self.stats["bad_tag"] += 1
            return None
        return trailer

    def _decode(self, data: bytes, count: bool = True) -> Packet | None:
        try:
            return decode(data)
        except MalformedPacketError:
            if count:
                self.stats["malformed"] += 1
            return None

    def _on_error(self, packet: Packet, seq: int) -> None:
        if packet.error in (ErrorCode.SESSION_ENDED, ErrorCode.NOT_OWNER) or (
                packet.error is ErrorCode.AUTH_FAILED and self.key is None):
            self._stopped = True
            raise RobotConnectionError(f"robot server: {packet.text}")
        if packet.ack == seq:
            raise InvalidInputError(f"robot server: {packet.text}")
        self.stats["ignored"] += 1

    def _send(self, data: bytes, dest: tuple[str, int]) -> None:
        try:
            self._socket.sendto(data, dest)
        except OSError as error:  # e.g. connection refused reported by a previous send
            if error.errno is None:
                raise
        self.stats["sent"] += 1

    def _receive(self, wait: float, accept: _Accept) -> Packet | None:
        """Wait up to ``wait`` s for a datagram that ``accept`` takes; read every datagram
        waiting."""
        deadline = time.monotonic() + wait
        while True:
            try:
                readable, _, _ = select.select([self._socket], [], [],
                                               max(0.0, deadline - time.monotonic()))
            except (OSError, ValueError):
                return None
            if not readable:
                return None
            try:
                data, origin = self._socket.recvfrom(_RECV_BYTES)
            except OSError:  # ICMP port unreachable, or nothing after all
                continue
            packet = accept(data, origin)
            if packet is not None:
                return packet

    def _flush(self) -> None:
        while True:
            try:
                self._socket.recv(_RECV_BYTES)
            except (BlockingIOError, OSError):
                return

    def _measurement(self, packet: Packet, asked: np.ndarray | None = None) -> Measurement:
        fields = split_state(packet)
        extra = {name: value for name, value in fields.items()
                 if name not in ("t", "position", "force")}
        extra["flags"] = packet.flags
        extra["server_seq"] = packet.seq
        if asked is not None:
            extra["reset_error_m"] = float(np.max(np.linalg.norm(
                np.asarray(fields["position"]) - asked, axis=-1)))
        return Measurement(float(fields["t"]), np.array(fields["position"]),
                           np.array(fields["force"]), MappingProxyType(extra))

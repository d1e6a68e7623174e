"""The real-time robot server: owns a plant, takes commands over UDP, returns measured states.

The server is the papers' xPC Target side. It binds a UDP port, accepts one client session at a
time (opened by a RESET packet, the handshake), and for every control period applies the newest
valid command through the :class:`SafetyFilter` to its plant and sends the measured state back.

Two pacing modes (``mode``, the same name on the client, :class:`UdpPlant`, and on the command
line, ``comotion sim serve --mode``); the handshake says the client's, and a client whose mode
differs is refused:

``"realtime"``
    The server's own loop runs the plant at wall-clock rate (one control period of 2 kHz physics
    every 5 ms), whether or not commands arrive; when none has arrived for
    ``limits.watchdog_s`` it brakes to a hold. This is how a real driver runs.
``"lockstep"``
    Each new command advances the plant one control period and is answered by one state, as fast
    as the physics allows. Only sensible for simulated plants; used to run experiments through
    the same packets and checks in less than real time.

Sessions: the client whose RESET opened the session owns it. Packets of other clients are
refused with one ERROR line (:attr:`ErrorCode.NOT_OWNER`) and counted; each peer that is not the
owner gets a small budget of datagrams per second, beyond which its datagrams are dropped
unparsed, and the owner's datagrams arrive on a socket of their own (a port of its own, bound
for the session and connected to the owner; the answer to the reset comes from it), so junk
from other peers can neither starve nor end the owner's session. No socket of the server sets
SO_REUSEPORT: no other process can bind its ports. A session ends when the server stops, fails,
or its owner has been silent for ``session_timeout_s`` (then another client may open one); the
owner is told (:attr:`ErrorCode.SESSION_ENDED`).

Beyond loopback the server requires a shared key. Every session then opens with the handshake
of :mod:`._handshake` (a cookie exchange after DTLS, RFC 6347 section 4.2.1): the client's
HELLO changes nothing, the server answers with a fresh nonce and a stateless cookie, and only
the client's OPEN, which echoes that cookie under the session key both nonces give, resets the
arms and opens the session. Every later datagram, both ways, carries the session id and an
HMAC-SHA256 tag under that session's key of its direction; a datagram that fails is dropped and
counted (``bad_tag``), and a HELLO or plain packet that fails is answered, at most
:data:`_NOTICES_PER_S` times a second, by an unauthenticated ERROR
(:attr:`ErrorCode.AUTH_FAILED`) that carries no secret, so that a client with another key can
say why it got no answer. Without a key (loopback only) packets carry no trailer: for a trusted
host only.

Every stop the server makes on its own (watchdog, lost stream, refused command, shutdown) brakes
within ``limits.max_acceleration``; only a force stop uses ``limits.emergency_deceleration``.
The filter keeps targets inside the plant's ``workspace`` box (as
:class:`~comotion.sim.mujoco.MujocoPlant` declares one); a plant that declares none is refused
unless the server is told ``workspace=(low, high)`` or ``workspace=None``. A plant that refuses
a target without stating why is braked for, and if it refuses the braking target too, the arms
stop at the last accepted target (counted as ``emergency_holds``).

Protocol versions (``versions``, by default every version of :data:`SUPPORTED_VERSIONS`): the
RESET's version byte is the session's. A version-1 session is served exactly as before version 2
existed: positions in, positions and the scene's fixed tool orientation out. A version-2 session
(full tool poses, optional joint targets; states with wrenches and joint states) needs a plant
that takes pose targets (``plant.n_joints`` and ``step(command, orientations, joints)``, as
:class:`~comotion.sim.mujoco.MujocoPlant`); the orientations go through the same safety filter
(angular velocity and acceleration limits, braking on every stop). A RESET of a version the
server does not speak, or a version-2 RESET for a positions-only plant, is answered with ONE
error line (:attr:`ErrorCode.VERSION_MISMATCH`) naming what the server speaks; a COMMAND of
another version than its session's is refused.

Bad datagrams never stop the server: malformed, unauthenticated, stale, implausibly stamped,
duplicated, out-of-order, far-jumping and foreign packets are counted in
:attr:`RobotServer.stats` and dropped (a duplicate of the last command is answered again, so a
client can retransmit); unsafe commands are refused with an ERROR packet.
"""

from __future__ import annotations

import contextlib
import errno
import ipaddress
import logging
import os
import select
import socket
import threading
import time
from collections import Counter
from typing import Any

import numpy as np

from .._errors import ComotionError, InvalidInputError
from ..plant import WorkspaceChoice, resolve_workspace
from ..sim import Measurement, Plant
from ..validation import check_int, check_positive
from ._handshake import (
    CookieJar,
    SessionKeys,
    Stage,
    Trailer,
    check_tag,
    handshake_key,
    seal,
    unseal,
)
from ._protocol import (
    HEADER,
    MAGIC,
    MAX_PACKET_BYTES,
    MODE_CODES,
    SUPPORTED_VERSIONS,
    TAG_BYTES,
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
    split_command,
    state_values,
)
from ._recorder import SessionRecorder
from ._safety import (
    SafetyFilter,
    SafetyLimits,
    check_command,
    check_unit_quaternions,
    takes_poses,
)

__all__ = ["RobotServer"]

log = logging.getLogger("comotion.robot")

_RECV_BYTES = MAX_PACKET_BYTES + 4 * TAG_BYTES + 1
_DRAIN_BATCH = 64
_MAX_PEERS = 1024  # budget table size; beyond it the table starts afresh
# While the owner has a socket of its own, at most this many datagrams of the shared socket are
# read per window: junk costs the server at most ~13k reads/s, however fast it comes.
_SHARED_READS_PER_WINDOW = 64
_SHARED_WINDOW_S = 0.005
# Unauthenticated "authentication failed" notices: at most this many per second in all (about
# 1 kB/s, whoever asks: no use as a reflector or flood source).
_NOTICES_PER_S = 10.0
_AUTH_FAILED_TEXT = ("authentication failed: this server drops datagrams that are not "
                     "authenticated under its shared key")


class RobotServer:
    """Serve ``plant`` on a UDP port.

    Parameters
    ----------
    plant : Plant
        What the commands drive (a :class:`comotion.sim.mujoco.MujocoPlant` here).
    host : str
        Address to bind (``"127.0.0.1"`` by default: loopback only). Any other address needs
        ``key``.
    port : int
        UDP port; 0 picks a free one (see :attr:`address`).
    limits : SafetyLimits, optional
    mode : {"realtime", "lockstep"}
        Wall-clock pacing with watchdog, or one period per command; see the module notes.
    key : bytes, optional
        Shared key (see :func:`read_key`, :func:`check_key`): sessions open with the handshake
        of the module notes, and every datagram carries its session's HMAC-SHA256 tag.
    session_timeout_s : float
        A session whose owner sent no valid packet for this long may be taken over by a new
        client, s.
    peer_budget : float
        Datagrams per second parsed from each peer that does not own the session (bursts of
        the same size); the rest are dropped unparsed and counted as ``over_budget``.
    record : path-like or SessionRecorder, optional
        Record every control period (command, applied target, measured state and wrench) and
        write it to this ``.mcap`` file when the server stops (see :class:`SessionRecorder`;
        pass one to choose its channel names or to keep the periods in memory).
    versions : tuple of int
        Protocol versions the server speaks (default: all of :data:`SUPPORTED_VERSIONS`).
    workspace : "plant", (low, high) or None
        The box the safety filter keeps targets in: ``"plant"`` (the default) takes the
        plant's declared ``workspace`` (:class:`comotion.sim.BoundedPlant`) and refuses a
        plant that declares none; a ``(low, high)`` box, m, in the commanded axes, is used
        instead; None serves without workspace limits, and must be said explicitly.
    reset_tolerance_m : float
        A reset whose arms settle farther than this from the asked position (any arm) is
        answered with :attr:`Flag.RESET_INCOMPLETE` and a warning in the log, m.

    Raises
    ------
    InvalidInputError
        When the port is in use, the address cannot be bound, a non-loopback address is
        given without a key, or the plant declares no workspace and none was given.
    """

    def __init__(
        self,
        plant: Plant,
        *,
        host: str = "127.0.0.1",
        port: int = 0,
        limits: SafetyLimits | None = None,
        mode: Mode = "realtime",
        key: bytes | None = None,
        session_timeout_s: float = 1.0,
        peer_budget: float = 50.0,
        record: str | os.PathLike[str] | SessionRecorder | None = None,
        versions: tuple[int, ...] = SUPPORTED_VERSIONS,
        workspace: WorkspaceChoice = "plant",
        reset_tolerance_m: float = 0.005,
    ) -> None:
        if not isinstance(plant, Plant):
            raise InvalidInputError("plant must implement comotion.sim.Plant")
        box = resolve_workspace(plant, workspace)
        port = check_int("port", port, minimum=0, maximum=65535)
        self.mode = check_mode(mode)
        if key is not None:
            check_key(key)
        if key is None and not _is_loopback(host):
            raise InvalidInputError(
                f"host {host} is not a loopback address: serving beyond loopback needs a shared "
                "key (--key-file)")
        self.session_timeout_s = check_positive("session_timeout_s", session_timeout_s)
        self.peer_budget = check_positive("peer_budget", peer_budget)
        self.reset_tolerance_m = check_positive("reset_tolerance_m", reset_tolerance_m)
        if (not isinstance(versions, tuple) or not versions
                or any(v not in SUPPORTED_VERSIONS for v in versions)):
            raise InvalidInputError(
                f"versions must be a non-empty tuple of {SUPPORTED_VERSIONS}, got {versions!r}")
        self.versions = tuple(sorted(set(versions)))
        self.plant = plant
        self.key = key
        self._handshake_key = None if key is None else handshake_key(key)
        self._cookies = CookieJar()
        self._keys: SessionKeys | None = None  # the session's (with a key)
        self._ended_keys: dict[bytes, tuple[SessionKeys, str, Any]] = {}
        self._notices = [_NOTICES_PER_S, 0.0]
        self._last_out = b""
        self.limits = limits if limits is not None else SafetyLimits()
        self.filter = SafetyFilter(self.limits, plant.dt, box)
        self.stats: Counter[str] = Counter()
        self._host = host
        self._socket = _bind(host, port)
        self._port = self._socket.getsockname()[1]
        # last: a server that cannot start must not replace an existing recording
        try:
            self.recorder = (record if isinstance(record, SessionRecorder) or record is None
                             else SessionRecorder(record, dt=plant.dt))
        except BaseException:
            self._socket.close()
            raise
        self._session_socket: socket.socket | None = None
        self._session_port = 0
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._lock = threading.Lock()
        self._budgets: dict[Any, list[float]] = {}
        self._peer: Any = None
        self._ended: dict[Any, str] = {}
        self._last_heard = 0.0
        self._session_id = 0
        self._last_seq = -1
        self._min_delay = float("inf")
        self._command: np.ndarray | None = None
        self._version = 1  # the session's protocol version
        self._orientation: np.ndarray | None = None  # commanded tool orientations (version 2)
        self._joints: np.ndarray | None = None  # commanded joint targets (version 2)
        self._last_command_time = 0.0
        self._holding = False
        self._last_reply = b""
        self._seq = 0
        self._reply_flags = Flag.NONE
        self.last_measurement: Measurement | None = None
        self.last_applied: np.ndarray | None = None
        self.last_applied_orientation: np.ndarray | None = None

    @property
    def realtime(self) -> bool:
        """Whether the mode is ``"realtime"``."""
        return self.mode == "realtime"

    # -- lifecycle -----------------------------------------------------------------------------
    @property
    def address(self) -> tuple[str, int]:
        """The bound (host, port)."""
        host, port = self._socket.getsockname()[:2]
        return host, port

    @property
    def session_address(self) -> tuple[str, int] | None:
        """The (host, port) of the session's own socket (the owner's datagrams go there), or
        None without a session."""
        if self._session_socket is None:
            return None
        return self._host, self._session_port

    @property
    def peer(self) -> Any:
        """The (host, port) of the client owning the session, or None."""
        return self._peer

    def start(self) -> RobotServer:
        """Serve in a background thread; returns self."""
        if self._thread is not None:
            raise InvalidInputError("the server is already running")
        self._thread = threading.Thread(target=self.serve_forever, name="comotion-robot-server",
                                        daemon=True)
        self._thread.start()
        return self

    def stop(self, timeout: float = 2.0) -> None:
        """Stop serving: brake the arms to rest (real time), tell the owner, close the socket."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout)
            self._thread = None
        else:
            self._end_session("the server is shutting down")
        self._socket.close()
        if self.recorder is not None:
            self.recorder.write()

    def __enter__(self) -> RobotServer:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()

    @property
    def running(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    def serve_forever(self) -> None:
        """Serve until :meth:`stop` (or KeyboardInterrupt in the foreground)."""
        log.info("robot server on %s:%d (%s mode)", *self.address, self.mode)
        next_tick = time.monotonic()
        window_end, shared_reads = 0.0, 0
        while True:
            if self._stop.is_set() and not (self.realtime and self._braking_to_stop()):
                break
            now = time.monotonic()
            if now >= window_end:
                window_end, shared_reads = now + _SHARED_WINDOW_S, 0
            wait = max(0.0, next_tick - now) if self.realtime else 0.05
            sockets = [] if self._session_socket is None else [self._session_socket]
            # the shared socket carries everyone else's datagrams: read a bounded number per
            # window and leave the rest to the kernel (which drops them when its buffer is full)
            if shared_reads < _SHARED_READS_PER_WINDOW or not sockets:
                sockets.append(self._socket)
            else:
                wait = min(wait, window_end - now)
            try:
                readable, _, _ = select.select(sockets, [], [], wait)
            except (OSError, ValueError):
                break  # socket closed
            for sock in sockets:  # the owner's socket first
                if sock in readable:
                    reads = self._drain(sock)
                    if sock is self._socket:
                        shared_reads += reads
            if self.realtime and time.monotonic() >= next_tick:
                self._guarded_tick()
                next_tick += self.plant.dt
                now = time.monotonic()
                if now - next_tick > 5 * self.plant.dt:  # fell behind: count and catch up
                    self.stats["overruns"] += 1
                    next_tick = now
        self._end_session("the server is shutting down")

    def _braking_to_stop(self) -> bool:
        """On shutdown: hold, and keep running periods while the arms still brake."""
        if self._command is None or not self.filter.moving:
            return False
        if not self._holding:
            self._holding = True
            self.stats["holds"] += 1
        return True

    # -- receiving -----------------------------------------------------------------------------
    def _drain(self, sock: socket.socket) -> int:
        """Handle up to a batch of waiting datagrams; returns how many were read."""
        for count in range(_DRAIN_BATCH):
            try:
                data, addr = sock.recvfrom(_RECV_BYTES)
            except OSError:  # nothing left, or ICMP port unreachable from a gone peer
                return count
            with self._lock:
                try:
                    self.handle_datagram(data, addr, time.monotonic())
                except Exception as error:  # never let one packet stop the server
                    self.stats["internal_errors"] += 1
                    log.exception("error while handling a packet from %s: %s", addr, error)
                    self._send_error(addr, ErrorCode.INTERNAL, max(self._last_seq, 0),
                                     f"server error: {type(error).__name__}: {error}")
        return _DRAIN_BATCH

    def handle_datagram(self, data: bytes, addr: Any, received: float) -> None:
        """Process one datagram; never raises for bad input (it is counted and dropped)."""
        self.stats["received"] += 1
        if self._stop.is_set():
            self.stats["while_stopping"] += 1
            return
        if addr != self._peer and not self._within_budget(addr, received):
            self.stats["over_budget"] += 1
            return
        if self.key is not None:
            self._on_keyed(data, addr, received)
            return
        self._dispatch(data, addr, received, None)

    def _dispatch(self, data: bytes, addr: Any, received: float,
                  keys: SessionKeys | None) -> None:
        """Decode an (authenticated) packet and hand it on; ``keys``: the session keys it
        came under (with a shared key), which answer it."""
        problem = None
        try:
            packet = decode(data, self.versions)
        except UnsupportedVersionError as error:
            self._on_unsupported_version(error, addr, keys)
            return
        except NonFiniteValuesError as error:
            self.stats["non_finite"] += 1
            packet, problem = error.packet, str(error)
        except MalformedPacketError as error:
            self.stats["malformed"] += 1
            log.debug("dropped malformed packet from %s: %s", addr, error)
            return
        if packet.type is PacketType.RESET:
            self._on_reset(packet, addr, received, keys, problem)
        elif packet.type is PacketType.COMMAND:
            self._on_command(packet, addr, received, problem)
        else:
            self.stats["unexpected_type"] += 1

    # -- authenticated sessions (a shared key) ----------------------------------------------
    def _on_keyed(self, data: bytes, addr: Any, received: float) -> None:
        try:
            trailer = unseal(data)
        except AuthenticationError as error:
            self._unauthenticated(data, addr, received, error)
            return
        if trailer.stage is Stage.HELLO:
            self._on_hello(data, trailer, addr, received)
        elif trailer.stage is Stage.OPEN:
            self._on_open(data, trailer, addr, received)
        elif trailer.stage is Stage.SESSION:
            self._on_session_datagram(data, trailer, addr, received)
        else:  # a challenge sent to the server: a reflection of its own
            self.stats["unexpected_type"] += 1

    def _unauthenticated(self, data: bytes, addr: Any, now: float, error: Exception,
                         notify: bool = True) -> None:
        """Count and drop; answer a packet of this protocol with a rate-limited notice."""
        self.stats["bad_tag"] += 1
        log.debug("dropped unauthenticated packet from %s: %s", addr, error)
        if not notify or len(data) < HEADER.size or data[:2] != MAGIC:
            return
        tokens = min(_NOTICES_PER_S, self._notices[0] + (now - self._notices[1]) * _NOTICES_PER_S)
        self._notices[1] = now
        if tokens < 1.0:
            self._notices[0] = tokens
            return
        self._notices[0] = tokens - 1.0
        seq = HEADER.unpack_from(data)[3]
        notice = encode(PacketType.ERROR, 0, 0.0, 0, 0, ack=seq, flags=ErrorCode.AUTH_FAILED,
                        text=_AUTH_FAILED_TEXT)
        self.stats["auth_failed_notices"] += 1
        self._send_raw(notice, addr, via_session=False)

    def _on_hello(self, data: bytes, trailer: Trailer, addr: Any, now: float) -> None:
        """The first message of a handshake: answered with a challenge, nothing else changes."""
        try:
            check_tag(data, self._handshake_key)
        except AuthenticationError as error:
            self._unauthenticated(data, addr, now, error)
            return
        self.stats["challenges"] += 1
        seq = HEADER.unpack_from(trailer.packet)[3]
        server_nonce, issued, cookie = self._cookies.issue(addr, trailer.client_nonce, now)
        packet = encode(PacketType.CHALLENGE, self._next_seq(), time.monotonic(),
                        self.plant.n_agents, self.plant.n_dims, ack=seq)
        self._send_raw(seal(packet, Stage.CHALLENGE, self._handshake_key, trailer.client_nonce,
                            server_nonce, issued, cookie), addr)

    def _on_open(self, data: bytes, trailer: Trailer, addr: Any, now: float) -> None:
        """A RESET echoing a challenge: checked (cookie, tag, first use), then served."""
        reason = self._cookies.check(addr, trailer, now)
        if reason is not None:
            self.stats[f"cookie_{reason}"] += 1
            return
        keys = SessionKeys.derive(self.key, trailer.client_nonce, trailer.server_nonce)
        try:
            check_tag(data, keys.client)
        except AuthenticationError as error:
            self._unauthenticated(data, addr, now, error, notify=False)
            return
        if HEADER.unpack_from(trailer.packet)[2] != PacketType.RESET:
            self.stats["unexpected_type"] += 1
            return
        used = self._cookies.used.get(trailer.server_nonce)
        if used is not None:  # a retransmission is answered again, a replay dropped
            self.stats["duplicate" if used[1] == addr else "replayed"] += 1
            if used[1] == addr:
                self._send_raw(used[2], addr)
            return
        self._last_out = b""
        self._dispatch(trailer.packet, addr, now, keys)
        self._cookies.consume(trailer, addr, self._last_out, now)

    def _on_session_datagram(self, data: bytes, trailer: Trailer, addr: Any,
                             now: float) -> None:
        live = self._keys is not None and trailer.session_id == self._keys.session_id
        ended = self._ended_keys.get(trailer.session_id)
        keys = self._keys if live else None if ended is None else ended[0]
        if keys is None:
            self.stats["unknown_session"] += 1
            return
        try:
            check_tag(data, keys.client)
        except AuthenticationError as error:
            self._unauthenticated(data, addr, now, error, notify=False)
            return
        _, _, kind, seq = HEADER.unpack_from(trailer.packet)[:4]
        if not live:
            assert ended is not None
            self.stats["not_owner"] += 1
            if addr == ended[2]:  # tell the owner of an ended session, no one else
                self._send_error(addr, ErrorCode.SESSION_ENDED, seq,
                                 f"session ended: {ended[1]}; send a reset to start again", keys)
            return
        if addr != self._peer:  # the owner's datagram, sent again from elsewhere
            self.stats["not_owner"] += 1
            return
        if kind == PacketType.RESET:  # a reset opens a session of its own: a handshake
            self.stats["unexpected_type"] += 1
            return
        # the sequence checks of _plausible are this side's replay window (RFC 4303 section
        # 3.4.3, keeping the newest only): a command older than the last is dropped, one equal
        # to it is a retransmission and answered again, one much newer is refused as a jump
        self._dispatch(trailer.packet, addr, now, keys)

    def _next_seq(self) -> int:
        self._seq += 1
        return self._seq

    def _on_unsupported_version(self, error: UnsupportedVersionError, addr: Any,
                                keys: SessionKeys | None) -> None:
        """An intact packet of a version not spoken here: one error line answers a reset."""
        self.stats["unsupported_version"] += 1
        if error.kind == PacketType.RESET:
            spoken = " and ".join(str(v) for v in self.versions)
            self.stats["refused"] += 1
            self._send_error(addr, ErrorCode.VERSION_MISMATCH, error.seq,
                             f"unsupported protocol version {error.version}: this server speaks "
                             f"version {spoken}", keys)

    def _within_budget(self, addr: Any, now: float) -> bool:
        """Token bucket per peer: ``peer_budget`` datagrams per second, bursts as large."""
        bucket = self._budgets.get(addr)
        if bucket is None:
            if len(self._budgets) >= _MAX_PEERS:
                self._budgets.clear()
            bucket = self._budgets[addr] = [self.peer_budget, now]
        tokens = min(self.peer_budget, bucket[0] + (now - bucket[1]) * self.peer_budget)
        bucket[1] = now
        if tokens < 1.0:
            bucket[0] = tokens
            return False
        bucket[0] = tokens - 1.0
        return True

    def _on_reset(self, packet: Packet, addr: Any, received: float,
                  keys: SessionKeys | None = None, problem: str | None = None) -> None:
        owner = addr == self._peer
        arrived = received
        if owner and keys is None and not self._plausible(packet, received):
            return
        if packet.flags != MODE_CODES[self.mode]:
            self.stats["mode_mismatch"] += 1
            modes = {code: name for name, code in MODE_CODES.items()}
            theirs = modes.get(int(packet.flags), "an unstated")
            self._refuse(packet, addr, ErrorCode.MODE_MISMATCH,
                         f"mode mismatch: the server runs in {self.mode} mode, the client in "
                         f"{theirs} mode; use the same mode on both sides", keys)
            return
        if packet.ack and packet.ack != dt_code(self.plant.dt):  # 0: a client that predates it
            self.stats["dt_mismatch"] += 1
            self._refuse(packet, addr, ErrorCode.DT_MISMATCH,
                         f"control period mismatch: the server runs at dt = "
                         f"{self.plant.dt * 1e3:g} ms, the client at dt = {packet.ack / 1e3:g} "
                         "ms; use the same dt on both sides", keys)
            return
        if not owner and self._peer is not None:
            braking = self.realtime and self.filter.moving  # lockstep: nothing moves
            if received - self._last_heard <= self.session_timeout_s or braking:
                self._refuse_foreign(packet, addr, keys)
                return
            self._end_session(f"the session expired after {self.session_timeout_s:g} s "
                              "without a packet")
        if (packet.n_agents, packet.n_dims) != (self.plant.n_agents, self.plant.n_dims):
            self._refuse(packet, addr, ErrorCode.REFUSED,
                         f"the plant has {self.plant.n_agents} agent(s) x {self.plant.n_dims} "
                         f"dim(s), the reset has {packet.n_agents} x {packet.n_dims}", keys)
            return
        if packet.version == 2 and not takes_poses(self.plant):
            self._refuse(packet, addr, ErrorCode.VERSION_MISMATCH,
                         "protocol version 2 needs a plant that takes tool poses; this server's "
                         "plant takes positions only: use version 1", keys)
            return
        if problem is not None:
            self._refuse(packet, addr, ErrorCode.REFUSED, f"reset refused: {problem}", keys)
            return
        position, orientation, _ = split_command(packet)
        try:
            if orientation is None:
                measurement = self.plant.reset(position)
            else:
                orientation = check_unit_quaternions("orientation", orientation)
                measurement = self.plant.reset(position, orientations=orientation)
        except ComotionError as error:
            self._refuse(packet, addr, ErrorCode.REFUSED, f"reset refused: {error}", keys)
            return
        self._version = packet.version
        self._orientation = (None if orientation is None
                             else np.array(measurement.extra["target_orientation"]))
        self._joints = None
        self.filter.reset(measurement.position, self._orientation)
        if not owner:
            self._open_session(addr)
        if keys is not None:  # a new handshake: the session's new keys
            self._keys = keys
        received = time.monotonic()  # the watchdog starts after the plant settled
        self._last_heard = received
        self._last_seq = packet.seq
        delay = arrived - packet.timestamp
        self._min_delay = min(self._min_delay, delay) if owner else delay
        self._command = np.array(measurement.position)
        self._last_command_time = received
        self._holding = False
        self.stats["resets"] += 1
        if self.recorder is not None:
            self.recorder.reset()
        self._reply(measurement, self._reset_reached(position, measurement))

    def _reset_reached(self, position: np.ndarray, measurement: Measurement) -> Flag:
        """:attr:`Flag.RESET_INCOMPLETE` (counted and logged) when an arm settled farther than
        ``reset_tolerance_m`` from the asked position."""
        miss = float(np.max(np.linalg.norm(np.asarray(measurement.position) - position,
                                           axis=-1)))
        if miss <= self.reset_tolerance_m:
            return Flag.NONE
        self.stats["reset_incomplete"] += 1
        log.warning("the reset settled %.1f mm from the asked pose (tolerance %.1f mm)",
                    miss * 1e3, self.reset_tolerance_m * 1e3)
        return Flag.RESET_INCOMPLETE

    def _on_command(self, packet: Packet, addr: Any, received: float,
                    problem: str | None = None) -> None:
        if addr != self._peer:
            self._refuse_foreign(packet, addr)
            return
        if not self._plausible(packet, received):
            return
        if (packet.n_agents, packet.n_dims) != (self.plant.n_agents, self.plant.n_dims):
            self.stats["malformed"] += 1
            return
        self._last_seq = packet.seq
        self._last_heard = received
        command, orientation, joints = split_command(packet)
        try:
            if problem is not None:
                raise InvalidInputError(problem)
            if packet.version != self._version:
                raise InvalidInputError(f"a version-{packet.version} command in a version-"
                                        f"{self._version} session")
            if orientation is not None:
                orientation = check_unit_quaternions("orientation", orientation)
            check_command(self.plant, command, orientation, joints)
        except ComotionError as error:
            self.stats["unsafe_command"] += 1
            log.warning("refused command %d: %s", packet.seq, error)
            self._reply_flags |= Flag.COMMAND_REJECTED
            if self.realtime and not self._holding:  # brake to a hold until a valid command
                self._holding = True
                self.stats["holds"] += 1
            self._refuse(packet, addr, ErrorCode.REFUSED,
                         f"command refused, the arms hold: {error}")
            return
        self.stats["accepted"] += 1
        self._command = command
        if orientation is not None:
            self._orientation = orientation
            self._joints = joints  # None: the plant keeps its last posture
        self._last_command_time = received
        if self._holding:
            log.info("commands resumed after a hold")
            self._holding = False
        if not self.realtime:
            self._period(hold=False)

    def _plausible(self, packet: Packet, received: float) -> bool:
        """The owner's sequence and timestamp checks; False (counted) drops the packet."""
        if packet.seq == self._last_seq:
            self.stats["duplicate"] += 1
            if packet.type is PacketType.RESET or not self.realtime:
                self._send_raw(self._last_reply, self._peer)
            return False
        if packet.seq < self._last_seq:
            self.stats["out_of_order"] += 1
            return False
        if packet.seq - self._last_seq > self.limits.max_seq_jump:
            self.stats["seq_jump"] += 1
            log.warning("dropped packet %d: a jump of more than %d from %d", packet.seq,
                        self.limits.max_seq_jump, self._last_seq)
            return False
        delay = received - packet.timestamp
        if delay < self._min_delay - self.limits.max_packet_age_s:
            self.stats["implausible_timestamp"] += 1  # stamped in the future of the session
            return False
        self._min_delay = min(self._min_delay, delay)
        if delay - self._min_delay > self.limits.max_packet_age_s:
            self.stats["stale"] += 1
            return False
        return True

    # -- sessions ------------------------------------------------------------------------------
    def _open_session(self, addr: Any) -> None:
        self._peer = addr
        self._ended.pop(addr, None)
        self._session_id += 1
        self._session_socket = _session_socket(self._host, addr)
        if self._session_socket is not None:
            self._session_port = self._session_socket.getsockname()[1]

    def _end_session(self, reason: str) -> None:
        """Tell the owner its session ended, and forget it."""
        if self._peer is None:
            return
        self._send_error(self._peer, ErrorCode.SESSION_ENDED, max(self._last_seq, 0),
                         f"session ended: {reason}")
        if len(self._ended) >= _MAX_PEERS or len(self._ended_keys) >= _MAX_PEERS:
            self._ended.clear()  # one address opening many sessions must not grow them either
            self._ended_keys.clear()
        self._ended[self._peer] = reason
        if self._keys is not None:
            self._ended_keys[self._keys.session_id] = (self._keys, reason, self._peer)
            self._keys = None
        self._peer = None
        self._last_seq = -1
        self._min_delay = float("inf")
        if self._session_socket is not None:
            self._session_socket.close()
            self._session_socket, self._session_port = None, 0

    def _refuse_foreign(self, packet: Packet, addr: Any,
                        keys: SessionKeys | None = None) -> None:
        self.stats["not_owner"] += 1
        if addr in self._ended and keys is None:
            self._refuse(packet, addr, ErrorCode.SESSION_ENDED,
                         f"session ended: {self._ended[addr]}; send a reset to start again")
        elif self._peer is None:
            self._refuse(packet, addr, ErrorCode.NOT_OWNER, "no session: send a reset first",
                         keys)
        else:
            self._refuse(packet, addr, ErrorCode.NOT_OWNER,
                         "refused: another client owns the session", keys)

    # -- control periods -----------------------------------------------------------------------
    def _guarded_tick(self) -> None:
        try:
            self._tick_realtime()
        except Exception as error:
            self.stats["internal_errors"] += 1
            log.exception("control period failed: %s", error)
            with self._lock:
                self._command = None  # stop driving until the next reset
                self._end_session(f"server error: {error}")

    def _tick_realtime(self) -> None:
        with self._lock:
            if self._command is None:
                return
            silent = time.monotonic() - self._last_command_time > self.limits.watchdog_s
            if silent and not self._holding:
                self._holding = True
                self.stats["holds"] += 1
                log.warning("no valid command for %.3f s: holding position",
                            self.limits.watchdog_s)
            self._period(hold=self._holding)

    def _period(self, *, hold: bool) -> None:
        flags = self._reply_flags
        self._reply_flags = Flag.NONE
        before = self.filter.snapshot()
        if hold:
            applied = self.filter.hold()
            flags |= Flag.HOLD
        elif self._orientation is None:
            applied, acted = self.filter._filter(self._command)  # checked on arrival
            flags |= acted
        else:
            # checked once, on arrival (or by filter.reset): not again every period
            applied, _, acted = self.filter._filter_pose(self._command, self._orientation)
            flags |= acted
        joints = None if hold else self._joints
        try:
            measurement = self._step_plant(applied, joints)
        except ComotionError as error:  # the plant refused the filtered target: brake
            self.stats["plant_refused"] += 1
            log.warning("plant refused the filtered target: %s", error)
            self.filter.restore(before)
            applied = self.filter.hold()
            try:
                measurement = self._step_plant(applied, None)
            except ComotionError:  # a plant that does not state its workspace: stop dead
                self.stats["emergency_holds"] += 1
                log.warning("plant refused the braking target too: stopped at the last target")
                stopped = self.filter.stopped
                self.filter.reset(before[0], before[4])  # position, orientation
                self.filter.stopped = stopped
                applied = self.filter.position
                measurement = self._step_plant(applied, None)
            self._holding = True
            flags |= Flag.HOLD
        if not (np.all(np.isfinite(measurement.position))
                and np.all(np.isfinite(measurement.force))):
            raise FloatingPointError("the plant's measurement is not finite (physics diverged)")
        if self.filter.check_force(measurement):
            if not flags & Flag.FORCE_STOP:
                log.warning("force above %.0f N: arms stopped until the next reset",
                            self.limits.max_force)
            flags |= Flag.FORCE_STOP
        self.stats["periods"] += 1
        self.last_applied = applied
        if self.recorder is not None:
            self.recorder.period(self._command, applied, measurement, int(flags))
        self.last_applied_orientation = self.filter.orientation
        self._reply(measurement, flags)

    def _step_plant(self, applied: np.ndarray, joints: np.ndarray | None) -> Measurement:
        """One plant period at the filtered position (and, in a version-2 session, the filtered
        orientation and the commanded joint targets)."""
        orientation = self.filter.orientation
        if orientation is None:
            return self.plant.step(applied)
        return self.plant.step(applied, orientations=orientation, joints=joints)

    # -- sending -------------------------------------------------------------------------------
    def _reply(self, measurement: Measurement, flags: Flag) -> None:
        self.last_measurement = measurement
        packet = encode(
            PacketType.STATE, self._next_seq(), time.monotonic(), self.plant.n_agents,
            self.plant.n_dims, state_values(measurement, version=self._version),
            ack=max(self._last_seq, 0), flags=int(flags), version=self._version)
        self._last_reply = self._send(packet, self._peer, self._keys)

    def _refuse(self, packet: Packet, addr: Any, code: ErrorCode, text: str,
                keys: SessionKeys | None = None) -> None:
        self.stats["refused"] += 1
        reply = self._send_error(addr, code, packet.seq, text, keys)
        if addr == self._peer and packet.type is PacketType.COMMAND:
            self._last_reply = reply

    def _send_error(self, addr: Any, code: ErrorCode, ack: int, text: str,
                    keys: SessionKeys | None = None) -> bytes:
        packet = encode(PacketType.ERROR, self._next_seq(), time.monotonic(),
                        self.plant.n_agents, self.plant.n_dims, ack=ack, flags=int(code),
                        text=text)
        return self._send(packet, addr, keys or (self._keys if addr == self._peer else None))

    def _send(self, packet: bytes, addr: Any, keys: SessionKeys | None) -> bytes:
        """Send ``packet`` (with a key: sealed under ``keys``, naming the port it leaves from;
        nothing is sent unauthenticated then); returns the datagram."""
        session = addr is not None and addr == self._peer and self._session_socket is not None
        if self.key is None:
            data = packet
        elif keys is None:
            return b""
        else:
            data = seal(packet, Stage.SESSION, keys.server, keys.session_id,
                        self._session_port if session else self._port)
        self._send_raw(data, addr, via_session=session)
        return data

    def _send_raw(self, data: bytes, addr: Any, *, via_session: bool | None = None) -> None:
        if addr is None or not data:
            return
        if via_session is None:
            via_session = addr == self._peer and self._session_socket is not None
        self._last_out = data
        with contextlib.suppress(OSError):
            if via_session and self._session_socket is not None:
                self._session_socket.send(data)
            else:
                self._socket.sendto(data, addr)


def _is_loopback(host: str) -> bool:
    """Whether ``host`` (an address, or a name resolved to one) is a loopback address."""
    try:
        address = host if _is_address(host) else socket.gethostbyname(host)
        return ipaddress.ip_address(address).is_loopback
    except (OSError, ValueError):
        return False


def _is_address(host: str) -> bool:
    try:
        ipaddress.ip_address(host)
    except ValueError:
        return False
    return True


def _bind(host: str, port: int) -> socket.socket:
    """The server's socket. No SO_REUSEPORT (nor SO_REUSEADDR): while it is open no other
    socket, of this user or another, can bind the port and share its datagrams."""
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        sock.bind((host, port))
    except OSError as error:
        sock.close()
        if error.errno == errno.EADDRINUSE:
            raise InvalidInputError(f"port {port} on {host} is in use") from None
        raise InvalidInputError(f"cannot bind {host}:{port}: {error.strerror}") from None
    except (OverflowError, UnicodeError) as error:
        sock.close()
        raise InvalidInputError(f"cannot bind {host}:{port}: {error}") from None
    sock.setblocking(False)
    return sock


def _session_socket(host: str, peer: Any) -> socket.socket | None:
    """A socket of the session's own, on a free port of ``host``, connected to ``peer``: the
    kernel queues the owner's datagrams there, apart from everyone else's (the reset's answer
    leaves from it, and so names the port). None if it cannot be made."""
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        sock.bind((host, 0))
        sock.connect(peer)
    except OSError as error:
        sock.close()
        log.warning("no session socket for %s (%s): the owner shares the port's queue", peer,
                    error)
        return None
    sock.setblocking(False)
    return sock

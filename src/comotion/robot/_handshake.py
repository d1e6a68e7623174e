"""Authenticated sessions between a :class:`UdpPlant` and a :class:`RobotServer` (a shared key).

With a shared key every datagram is a packet of :mod:`._protocol` (header, payload, CRC32)
followed by a *trailer* that binds it to one handshake or one session::

    size field
    1    scheme   the authentication scheme, AUTH_VERSION (2)
    1    stage    1 HELLO, 2 CHALLENGE, 3 OPEN, 4 SESSION (:class:`Stage`)
    ...  fields of the stage (below)
    32   HMAC-SHA256 of every byte before it (packet and trailer), under the stage's key

    HELLO      client nonce Nc (32)                                    key: handshake key
    CHALLENGE  Nc (32), server nonce Ns (32), issued (float64), cookie (32)   handshake key
    OPEN       Nc, Ns, issued, cookie (the challenge's, echoed)        key: session client key
    SESSION    session id (8), the server's session port (uint16, 0 from the client)
                                                       key: the session key of the direction

The handshake is the cookie exchange of DTLS (RFC 6347 section 4.2.1, HelloVerifyRequest;
RFC 9147 section 5.1) and IKEv2 (RFC 7296 section 2.6): the client's HELLO (its RESET packet
with a fresh 32-byte nonce) changes nothing on the server, which answers with a fresh nonce of
its own and a stateless cookie, an HMAC under a secret drawn at start over the client's address,
both nonces and the issue time. Only an OPEN echoing a cookie that is intact, at most
:data:`COOKIE_LIFETIME_S` old and not used before, and whose tag proves the key of the session
those two nonces give, opens a session (or resets the arms). Keys follow HKDF (RFC 5869) with
HMAC-SHA256: the handshake key from the long-term key; per session, with both nonces as salt, a
session id and one MAC key for each direction, so that no datagram of one session or direction
is valid in another (a replayed, reflected or cross-session datagram fails its tag). Within a
session the header's sequence numbers are checked after the tag verifies (RFC 4303 section
3.4.3): the client against a :class:`ReplayWindow` of the server's, the server by taking only
commands newer than the last (the last again is a retransmission, answered again).

Only integrity and authenticity: UDP carries everything in the clear (no confidentiality).
"""

from __future__ import annotations

import enum
import hashlib
import hmac
import secrets
import struct
from dataclasses import dataclass
from typing import Any

from ._protocol import HEADER, AuthenticationError, MalformedPacketError

__all__ = [
    "AUTH_VERSION",
    "COOKIE_LIFETIME_S",
    "NONCE_BYTES",
    "CookieJar",
    "ReplayWindow",
    "SessionKeys",
    "Stage",
    "Trailer",
    "check_nonce_echo",
    "check_tag",
    "handshake_key",
    "hkdf",
    "seal",
    "unseal",
]

AUTH_VERSION = 2  # 1 was one HMAC under the long-term key, bound to no session
NONCE_BYTES = 32
SESSION_ID_BYTES = 8
COOKIE_LIFETIME_S = 2.0
_TAG = 32
_CRC = 4
_PREFIX = struct.Struct("<BB")
_HASH = hashlib.sha256


class Stage(enum.IntEnum):
    """Which message of the handshake, or of a session, a keyed datagram is."""

    HELLO = 1  # client: a RESET with a fresh client nonce; the server changes nothing
    CHALLENGE = 2  # server: both nonces and a cookie
    OPEN = 3  # client: the RESET again, echoing the challenge, under the session key
    SESSION = 4  # every later datagram, both directions


_FIELDS: dict[Stage, struct.Struct] = {
    Stage.HELLO: struct.Struct(f"<{NONCE_BYTES}s"),
    Stage.CHALLENGE: struct.Struct(f"<{NONCE_BYTES}s{NONCE_BYTES}sd{_TAG}s"),
    Stage.OPEN: struct.Struct(f"<{NONCE_BYTES}s{NONCE_BYTES}sd{_TAG}s"),
    Stage.SESSION: struct.Struct(f"<{SESSION_ID_BYTES}sH"),
}


@dataclass(frozen=True)
class Trailer:
    """The parsed trailer of a keyed datagram (fields a stage does not carry are empty).

    Attributes
    ----------
    stage : Stage
    packet : bytes
        The packet before the trailer (header, payload, CRC32), for :func:`._protocol.decode`.
    client_nonce, server_nonce, cookie, session_id : bytes
    issued : float
        When the server issued the challenge (its monotonic clock), s.
    port : int
        The server's session port (server datagrams of a session).
    """

    stage: Stage
    packet: bytes
    client_nonce: bytes = b""
    server_nonce: bytes = b""
    issued: float = 0.0
    cookie: bytes = b""
    session_id: bytes = b""
    port: int = 0


def hkdf(ikm: bytes, *, salt: bytes, info: bytes, length: int = 32) -> bytes:
    """HKDF-SHA256 (RFC 5869): extract a pseudorandom key from ``ikm`` with ``salt``, expand it
    to ``length`` bytes bound to ``info``."""
    prk = hmac.new(salt, ikm, _HASH).digest()
    out, block = b"", b""
    for counter in range(1, -(-length // _HASH().digest_size) + 1):
        block = hmac.new(prk, block + info + bytes([counter]), _HASH).digest()
        out += block
    return out[:length]


def handshake_key(key: bytes) -> bytes:
    """The MAC key of HELLO and CHALLENGE datagrams, derived from the long-term key."""
    return hkdf(key, salt=b"comotion robot handshake", info=b"handshake v2")


@dataclass(frozen=True)
class SessionKeys:
    """One session's id and MAC keys, from the long-term key and both nonces (HKDF).

    Attributes
    ----------
    session_id : bytes
        8 bytes, carried by every datagram of the session.
    client, server : bytes
        MAC keys of the client's and of the server's datagrams.
    """

    session_id: bytes
    client: bytes
    server: bytes

    @classmethod
    def derive(cls, key: bytes, client_nonce: bytes, server_nonce: bytes) -> SessionKeys:
        """The session keys of the handshake with these nonces."""
        okm = hkdf(key, salt=client_nonce + server_nonce, info=b"comotion robot session v2",
                   length=SESSION_ID_BYTES + 2 * _TAG)
        return cls(okm[:SESSION_ID_BYTES], okm[SESSION_ID_BYTES:SESSION_ID_BYTES + _TAG],
                   okm[SESSION_ID_BYTES + _TAG:])


def seal(packet: bytes, stage: Stage, mac_key: bytes, *fields: Any) -> bytes:
    """``packet`` with the trailer of ``stage`` (its ``fields`` in the order of the module
    notes) and the HMAC-SHA256 tag under ``mac_key``."""
    body = packet + _PREFIX.pack(AUTH_VERSION, int(stage)) + _FIELDS[stage].pack(*fields)
    return body + hmac.new(mac_key, body, _HASH).digest()


def unseal(data: bytes) -> Trailer:
    """Split a keyed datagram into its packet and trailer (the tag is not checked here: see
    :func:`check_tag`); raises :class:`AuthenticationError` for a
    datagram that carries no trailer of this scheme."""
    if len(data) < HEADER.size + _CRC:
        raise AuthenticationError("datagram too short for an authenticated packet")
    end = HEADER.size + int.from_bytes(data[HEADER.size - 4:HEADER.size], "little") + _CRC
    if len(data) < end + _PREFIX.size + _TAG:
        raise AuthenticationError("datagram carries no authentication trailer")
    scheme, stage = _PREFIX.unpack_from(data, end)
    if scheme != AUTH_VERSION:
        raise AuthenticationError(f"authentication scheme {scheme}, this side speaks "
                                  f"{AUTH_VERSION}")
    try:
        stage = Stage(stage)
    except ValueError:
        raise AuthenticationError(f"unknown authentication stage {stage}") from None
    fields = _FIELDS[stage]
    if len(data) != end + _PREFIX.size + fields.size + _TAG:
        raise AuthenticationError(f"a {stage.name} trailer of the wrong length")
    values = fields.unpack_from(data, end + _PREFIX.size)
    packet = data[:end]
    if stage is Stage.HELLO:
        return Trailer(stage, packet, client_nonce=values[0])
    if stage is Stage.SESSION:
        return Trailer(stage, packet, session_id=values[0], port=values[1])
    return Trailer(stage, packet, client_nonce=values[0], server_nonce=values[1],
                   issued=values[2], cookie=values[3])


def check_tag(data: bytes, mac_key: bytes) -> None:
    """Raise :class:`AuthenticationError` unless ``data`` ends in its tag under ``mac_key``."""
    if not hmac.compare_digest(data[-_TAG:], hmac.new(mac_key, data[:-_TAG], _HASH).digest()):
        raise AuthenticationError(
            "packet authentication tag (HMAC-SHA256) does not match the shared key")


class CookieJar:
    """The server's side of the cookie exchange: issues challenges without keeping state, and
    accepts each intact, fresh cookie once (RFC 6347 section 4.2.1; RFC 7296 section 2.6).

    ``used`` holds the server nonces of accepted OPENs, with the reply sent, until their cookie
    expires: a retransmitted OPEN is answered again with the same reply, a replayed one from
    another address is dropped. Only OPENs whose tag verified enter it.
    """

    def __init__(self, lifetime_s: float = COOKIE_LIFETIME_S) -> None:
        self.lifetime_s = lifetime_s
        self._secret = secrets.token_bytes(32)
        self.used: dict[bytes, tuple[float, Any, bytes]] = {}

    def _cookie(self, addr: Any, client_nonce: bytes, server_nonce: bytes,
                issued: float) -> bytes:
        message = repr(addr).encode() + client_nonce + server_nonce + struct.pack("<d", issued)
        return hmac.new(self._secret, message, _HASH).digest()

    def issue(self, addr: Any, client_nonce: bytes, now: float) -> tuple[bytes, float, bytes]:
        """A fresh server nonce, its issue time and the cookie binding them to ``addr``."""
        server_nonce = secrets.token_bytes(NONCE_BYTES)
        return server_nonce, now, self._cookie(addr, client_nonce, server_nonce, now)

    def check(self, addr: Any, trailer: Trailer, now: float) -> str | None:
        """Why the OPEN's cookie is not acceptable (``"forged"``, ``"expired"``), or None."""
        expected = self._cookie(addr, trailer.client_nonce, trailer.server_nonce,
                                trailer.issued)
        if not hmac.compare_digest(expected, trailer.cookie):
            return "forged"
        if not 0.0 <= now - trailer.issued <= self.lifetime_s:
            return "expired"
        return None

    def consume(self, trailer: Trailer, addr: Any, reply: bytes, now: float) -> None:
        """Remember an accepted OPEN (and the reply it got) until its cookie expires."""
        for nonce in [n for n, (t, _, _) in self.used.items() if now - t > self.lifetime_s]:
            del self.used[nonce]
        self.used[trailer.server_nonce] = (trailer.issued, addr, reply)


class ReplayWindow:
    """The anti-replay window of RFC 4303 section 3.4.3: the highest sequence number whose tag
    verified, and a bitmap of the ``size`` below it that were seen."""

    def __init__(self, size: int = 64) -> None:
        self.size = size
        self.highest = -1
        self._bits = 0

    def seen(self, seq: int) -> bool:
        """Whether ``seq`` is a replay (seen before, or older than the window)."""
        if seq > self.highest:
            return False
        offset = self.highest - seq
        return offset >= self.size or bool(self._bits >> offset & 1)

    def mark(self, seq: int) -> None:
        """Record ``seq`` as received (call only after its tag verified)."""
        if seq > self.highest:
            shift = seq - self.highest
            self._bits = ((self._bits << shift) | 1) & ((1 << self.size) - 1)
            self.highest = seq
        else:
            self._bits |= 1 << (self.highest - seq)


def check_nonce_echo(trailer: Trailer, client_nonce: bytes) -> None:
    """Raise :class:`MalformedPacketError` unless the challenge answers this client nonce."""
    if not hmac.compare_digest(trailer.client_nonce, client_nonce):
        raise MalformedPacketError("the challenge answers another handshake")

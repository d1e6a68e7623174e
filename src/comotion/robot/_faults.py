"""A faulty UDP link on loopback for testing the robot loop: loss, spikes, duplicates, reordering.

:class:`FaultyLink` is a UDP proxy: the client talks to the link's port, the link forwards to the
server and back, and on the way drops, delays, duplicates or reorders datagrams at the given
rates. It is a test instrument, bounded in time by its owner (use it as a context manager).
:func:`junk_flood` sends random datagrams to a port on 127.0.0.1 at a given rate for a bounded
time (run it in a second process to load a server the way another program on the host could).
"""

from __future__ import annotations

import contextlib
import heapq
import itertools
import select
import socket
import threading
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._errors import InvalidInputError
from ..validation import check_int, check_number, check_probability

__all__ = ["FaultyLink", "LinkFaults", "junk_flood"]


@dataclass(frozen=True)
class LinkFaults:
    """Rates and sizes of the faults, applied to each datagram in both directions.

    Attributes
    ----------
    loss : float
        Probability a datagram is dropped.
    spike_probability : float
        Probability a datagram is held back by ``spike_s``.
    spike_s : float
        Length of a delay spike, s.
    duplicate : float
        Probability a datagram is sent twice.
    reorder : float
        Probability a datagram is held back by ``reorder_s`` so that later ones overtake it.
    reorder_s : float
        Hold-back of a reordered datagram, s.
    """

    loss: float = 0.0
    spike_probability: float = 0.0
    spike_s: float = 0.02
    duplicate: float = 0.0
    reorder: float = 0.0
    reorder_s: float = 0.004

    def __post_init__(self) -> None:
        for name in ("loss", "spike_probability", "duplicate", "reorder"):
            check_probability(f"faults.{name}", getattr(self, name))
        check_number("faults.spike_s", self.spike_s, minimum=0.0, maximum=1.0)
        check_number("faults.reorder_s", self.reorder_s, minimum=0.0, maximum=1.0)


@dataclass
class FaultyLink:
    """Proxy UDP between a client (on :attr:`port`) and a server at ``server_port``.

    Parameters
    ----------
    server_port : int
        The server's port on 127.0.0.1.
    faults : LinkFaults
    rng : numpy.random.Generator
        Source of the faults.
    """

    server_port: int
    faults: LinkFaults
    rng: np.random.Generator
    counts: dict[str, int] = field(default_factory=lambda: {
        "forwarded": 0, "dropped": 0, "spiked": 0, "duplicated": 0, "reordered": 0})
    _queue: list[tuple[float, int, bytes, str]] = field(default_factory=list, repr=False)
    _order: Any = field(default_factory=itertools.count, repr=False)

    def __post_init__(self) -> None:
        self.server_port = check_int("server_port", self.server_port, minimum=1, maximum=65535)
        if not isinstance(self.faults, LinkFaults):
            raise InvalidInputError("faults must be a LinkFaults")
        self._front = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self._front.bind(("127.0.0.1", 0))
        # not connected: a session's answers come from a port of its own
        self._back = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self._back.bind(("127.0.0.1", 0))
        self._session: Any = None
        for sock in (self._front, self._back):
            sock.setblocking(False)
        self._client: Any = None
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="comotion-faulty-link",
                                        daemon=True)

    @property
    def port(self) -> int:
        """The port clients send to."""
        return int(self._front.getsockname()[1])

    def __enter__(self) -> FaultyLink:
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._thread.join(2.0)
        self._front.close()
        self._back.close()

    def _run(self) -> None:
        while not self._stop.is_set():
            timeout = 0.005
            if self._queue:
                timeout = max(0.0, min(timeout, self._queue[0][0] - time.monotonic()))
            with contextlib.suppress(OSError, ValueError):
                readable, _, _ = select.select([self._front, self._back], [], [], timeout)
                for sock in readable:
                    self._read(sock)
            self._release(time.monotonic())

    def _read(self, sock: socket.socket) -> None:
        while True:
            try:
                if sock is self._front:
                    data, addr = sock.recvfrom(65536)
                    self._client = addr
                    self._schedule(data, "to_server")
                else:
                    data, addr = sock.recvfrom(65536)
                    if addr[0] != "127.0.0.1":
                        continue
                    self._session = addr  # where the server answers from
                    self._schedule(data, "to_client")
            except (BlockingIOError, OSError):
                return

    def _schedule(self, data: bytes, direction: str) -> None:
        faults, rng = self.faults, self.rng
        if rng.random() < faults.loss:
            self.counts["dropped"] += 1
            return
        delay = 0.0
        if rng.random() < faults.spike_probability:
            delay += faults.spike_s
            self.counts["spiked"] += 1
        if rng.random() < faults.reorder:
            delay += faults.reorder_s
            self.counts["reordered"] += 1
        copies = 2 if rng.random() < faults.duplicate else 1
        if copies == 2:
            self.counts["duplicated"] += 1
        now = time.monotonic()
        for copy in range(copies):
            heapq.heappush(self._queue, (now + delay + 0.0005 * copy, next(self._order), data,
                                         direction))

    def _server_address(self, data: bytes) -> tuple[str, int]:
        """A reset (it opens a session) goes to the server's port, anything else to the port
        the server last answered from."""
        if (len(data) > 3 and data[3] == 1) or self._session is None:
            return ("127.0.0.1", self.server_port)
        return self._session

    def _release(self, now: float) -> None:
        while self._queue and self._queue[0][0] <= now:
            _, _, data, direction = heapq.heappop(self._queue)
            with contextlib.suppress(OSError):
                if direction == "to_server":
                    self._back.sendto(data, self._server_address(data))
                elif self._client is not None:
                    self._front.sendto(data, self._client)
            self.counts["forwarded"] += 1


def junk_flood(port: int, rate_hz: float, duration_s: float, *, seed: int = 0,
               size: int = 80) -> int:
    """Send random ``size``-byte datagrams to ``port`` on 127.0.0.1 only, ``rate_hz`` per second
    (0: as fast as possible) for ``duration_s`` (at most 60 s); returns how many were sent."""
    port = check_int("port", port, minimum=1, maximum=65535)
    rate_hz = check_number("rate_hz", rate_hz, minimum=0.0)
    duration_s = check_number("duration_s", duration_s, minimum=0.0, maximum=60.0)
    size = check_int("size", size, minimum=1, maximum=1400)
    payloads = [np.random.default_rng(seed + k).bytes(size) for k in range(64)]
    sent = 0
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        sock.connect(("127.0.0.1", port))
        started = time.monotonic()
        batch = 64 if rate_hz == 0.0 else max(1, int(rate_hz / 1000))  # ~1 ms batches
        while (now := time.monotonic()) - started < duration_s:
            if rate_hz and sent >= rate_hz * (now - started):
                time.sleep(batch / rate_hz)
                continue
            for payload in payloads[:batch]:
                with contextlib.suppress(OSError):
                    sock.send(payload)
            sent += batch
    return sent

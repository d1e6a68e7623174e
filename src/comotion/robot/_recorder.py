"""A recording of the robot server's session, streamed to MCAP while the session runs.

:class:`SessionRecorder` is the server's ``record`` hook. The server calls :meth:`period` once
per control period with the client's command, the applied (filtered) target and the measured
state; the recorder copies them into a pending list (a few microseconds, so the 2 kHz loop
keeps its pace). A writer thread of its own turns the pending periods into messages
(:func:`comotion.data.loop_run`, standard ROS 2 messages) and appends them to the file with
:class:`comotion.data.McapRunWriter`, ending a chunk, flushing and fsyncing every
``flush_s`` (0.5 s): a crash (``kill -9``, power loss) loses at most the last second, and the
file up to it reads back with a scan of its records (``mcap.reader.NonSeekingReader``, Foxglove's
``mcap recover``). :meth:`write`, when the server stops, writes the rest, the index and the
summary. Memory stays bounded: while ``max_pending`` periods are not yet written,
:meth:`period` drops the period and counts it (``dropped``, with one warning in the log)
without waiting, so a stalled disk never slows the control loop.

The file is written in place: created (an existing one replaced) with the recorder, before the
session, and removed again if no period was recorded. A file that cannot be written (full
disk, file size limit) stops the recording with one error naming it, raised by
:meth:`write`, while the server keeps serving.
"""

from __future__ import annotations

import contextlib
import logging
import os
import threading
import time
from pathlib import Path
from typing import IO, Any

import numpy as np
from numpy.typing import NDArray

from .._errors import InvalidInputError
from .._fileio import named_os_error
from ..sim import Measurement
from ..validation import check_int, check_positive

__all__ = ["SessionRecorder"]

log = logging.getLogger("comotion.robot")

_Row = tuple[Any, ...]
# Periods turned into messages at a time (a few ms of work): the writer thread holds the GIL
# no longer than that before the server's loop may run.
_SLICE = 16


class SessionRecorder:
    """Records the periods of a robot session, streamed to an MCAP file.

    Parameters
    ----------
    path : path-like or None
        The ``.mcap`` file to write; None keeps the periods in memory only (read them with
        :meth:`run`).
    dt : float
        Control period, s: period k of the recording is stamped k * dt after its start.
    name : str
        Prefix of the recorded channels (topics ``/<name>/command/agent1``, ...).
    axes : str, optional
        The commanded axes ("z", "xyz"), naming the force components of the run
        (:func:`comotion.data.loop_run`).
    flush_s : float
        Longest time between two flushes of the file, s (what a crash can lose, plus the
        writer's work on one batch).
    max_pending : int
        Periods kept in memory while they wait for the writer.

    Attributes
    ----------
    n_periods : int
        Periods recorded so far.
    error : Exception or None
        Why the file could not be written (an :class:`OSError` naming it); the recording
        stopped there.
    """

    def __init__(self, path: str | os.PathLike[str] | None, *, dt: float,
                 name: str = "robot", axes: str | None = None, flush_s: float = 0.5,
                 max_pending: int = 20_000) -> None:
        if path is not None and (not isinstance(path, (str, os.PathLike))
                                 or Path(path).suffix.lower() != ".mcap"):
            raise InvalidInputError(f"record must be a path ending in .mcap, got {path!r}")
        self.path = None if path is None else Path(path)
        self.dt = check_positive("dt", dt)
        self.name = name
        self.flush_s = check_positive("flush_s", flush_s)
        self.max_pending = check_int("max_pending", max_pending, minimum=1)
        self.axes = axes
        self.error: Exception | None = None
        self.dropped = 0  # periods not recorded because the writer fell max_pending behind
        self._lock = threading.Condition()
        self._sessions = 0
        self._n_periods = 0
        self._rows: list[_Row] = []  # in memory: every period; streamed: the pending ones
        self._closing = False
        self._thread: threading.Thread | None = None
        self._handle: IO[bytes] | None = None
        self._writer: Any = None
        if self.path is not None:
            self._open()

    @property
    def n_periods(self) -> int:
        return self._n_periods

    def reset(self) -> None:
        """Mark a reset: the periods that follow belong to the next session number."""
        self._sessions += 1

    def period(self, command: NDArray[np.float64], applied: NDArray[np.float64],
               measurement: Measurement, flags: int) -> None:
        """Record one control period (copies of the arrays; nothing is converted here)."""
        extra = measurement.extra
        row = (np.array(command, dtype=np.float64), np.array(applied, dtype=np.float64),
               np.array(measurement.position, dtype=np.float64),
               np.array(measurement.force, dtype=np.float64),
               _optional(extra, "position_3d", "orientation"),
               _optional(extra, "force_3d", "torque_3d"), int(flags), self._sessions)
        with self._lock:
            if self.path is not None:
                if self.error is not None:
                    return
                if self._thread is None:
                    self._start()
                if len(self._rows) >= self.max_pending:  # never wait: a control period runs
                    self.dropped += 1
                    if self.dropped == 1:
                        log.warning("recording %s: the writer is %d periods behind (a stalled "
                                    "disk?); periods are dropped and counted until it catches "
                                    "up", self.path, self.max_pending)
                    return
            self._rows.append(row + (self._n_periods,))
            self._n_periods += 1

    def run(self) -> dict[str, tuple[NDArray[np.float64], NDArray[np.float64], str]]:
        """The periods kept in memory as a run (see :func:`comotion.data.loop_run`): all of
        them without a path, the ones not yet written with one."""
        with self._lock:
            rows = list(self._rows)
        if not rows:
            raise InvalidInputError("the recording has no periods: nothing to write")
        return self._as_run(rows)

    def write(self) -> Path | None:
        """Write the pending periods, the index and the summary, and close the file; None when
        no period was recorded or the recording has no path.

        Raises
        ------
        OSError
            The file could not be written (named in the error); what was written before it
            stays in the file.
        """
        thread = self._thread
        if self.path is None or self._handle is None:
            return None
        if thread is None:  # no period: no file
            self._handle.close()
            self._handle = None
            with contextlib.suppress(OSError):
                self.path.unlink()
            return None
        with self._lock:
            self._closing = True
            self._lock.notify_all()
        thread.join()
        self._handle = None
        if self.error is not None:
            raise self.error
        return self.path

    # -- the writer thread ---------------------------------------------------------------------
    def _start(self) -> None:
        self._thread = threading.Thread(target=self._stream, name="comotion-recorder",
                                        daemon=True)
        self._thread.start()

    def _open(self) -> None:
        """Create the file and its writer now, before the session: building the writer's type
        store takes a fraction of a second, which must not fall into the loop's periods."""
        from ..data import McapRunWriter

        assert self.path is not None
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._handle = self.path.open("wb")
            self._writer = McapRunWriter(self._handle, name=str(self.path))
        except OSError as error:
            if self._handle is not None:
                self._handle.close()
            raise named_os_error(error, self.path) from None

    def _stream(self) -> None:
        assert self.path is not None and self._handle is not None
        handle, writer = self._handle, self._writer
        try:
            while True:
                with self._lock:
                    if not self._rows and not self._closing:
                        self._lock.wait(self.flush_s)
                    rows, self._rows = self._rows, []
                    closing = self._closing
                    self._lock.notify_all()
                if rows:
                    for start in range(0, len(rows), _SLICE):
                        writer.write(self._as_run(rows[start:start + _SLICE]))
                        time.sleep(0)  # hand the GIL to the server's loop between slices
                    writer.flush()
                    os.fsync(handle.fileno())
                if closing:
                    break
            writer.close()
            os.fsync(handle.fileno())
        except OSError as error:
            self._fail(named_os_error(error, self.path))
        except Exception as error:  # a bug must not leave period() waiting for a dead writer
            self._fail(error)
        finally:
            with contextlib.suppress(OSError):
                handle.close()

    def _fail(self, error: Exception) -> None:
        log.error("recording stopped: cannot write %s: %s", self.path,
                  getattr(error, "strerror", None) or error)
        with self._lock:
            self.error = error
            self._rows = []
            self._lock.notify_all()

    def _as_run(self, rows: list[_Row]) -> dict[str, tuple[Any, Any, str]]:
        from ..data import loop_run

        columns = list(zip(*rows, strict=True))
        pose = None if any(p is None for p in columns[4]) else np.array(columns[4])
        wrench = None if any(w is None for w in columns[5]) else np.array(columns[5])
        return loop_run(np.array(columns[8], dtype=np.float64) * self.dt,
                        command=np.array(columns[0]), applied=np.array(columns[1]),
                        position=np.array(columns[2]), force=np.array(columns[3]), pose=pose,
                        wrench=wrench, flags=np.array(columns[6], dtype=np.float64),
                        session=np.array(columns[7], dtype=np.float64), name=self.name,
                        axes=self.axes)


def _optional(extra: Any, first: str, second: str) -> NDArray[np.float64] | None:
    """The per-agent concatenation of two ``extra`` entries, or None when one is missing."""
    if first not in extra or second not in extra:
        return None
    return np.concatenate([np.asarray(extra[first], dtype=np.float64),
                           np.asarray(extra[second], dtype=np.float64)], axis=-1)

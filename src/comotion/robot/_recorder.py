"""A recording of the robot server's session: every control period, written to MCAP on close.

:class:`SessionRecorder` is the server's ``record`` hook. The server calls :meth:`period` once
per control period with the client's command, the applied (filtered) target and the measured
state; the recorder only appends references to copies to lists (a few microseconds, so the
2 kHz loop keeps its pace) and builds and writes the file in :meth:`write`, when the server
stops. The file holds standard ROS 2 messages (see :func:`comotion.data.loop_run`) and is
replaced atomically (:func:`comotion.data.write_run_mcap`).
"""

from __future__ import annotations

import os
import threading
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._errors import InvalidInputError
from ..sim import Measurement
from ..validation import check_positive

__all__ = ["SessionRecorder"]


class SessionRecorder:
    """Buffers the periods of a robot session and writes them to an MCAP file.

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

    Attributes
    ----------
    n_periods : int
        Periods recorded so far.
    """

    def __init__(self, path: str | os.PathLike[str] | None, *, dt: float,
                 name: str = "robot", axes: str | None = None) -> None:
        if path is not None and (not isinstance(path, (str, os.PathLike))
                                 or Path(path).suffix.lower() != ".mcap"):
            raise InvalidInputError(f"record must be a path ending in .mcap, got {path!r}")
        self.path = None if path is None else Path(path)
        self.dt = check_positive("dt", dt)
        self.name = name
        self.axes = axes
        self._lock = threading.Lock()
        self._sessions = 0
        self._rows: list[tuple[Any, ...]] = []

    @property
    def n_periods(self) -> int:
        return len(self._rows)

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
            self._rows.append(row)

    def run(self) -> dict[str, tuple[NDArray[np.float64], NDArray[np.float64], str]]:
        """The recorded periods as a run (see :func:`comotion.data.loop_run`)."""
        from ..data import loop_run

        with self._lock:
            rows = list(self._rows)
        if not rows:
            raise InvalidInputError("the recording has no periods: nothing to write")
        columns = list(zip(*rows, strict=True))
        pose = None if any(p is None for p in columns[4]) else np.array(columns[4])
        wrench = None if any(w is None for w in columns[5]) else np.array(columns[5])
        return loop_run(np.arange(len(rows)) * self.dt, command=np.array(columns[0]),
                        applied=np.array(columns[1]), position=np.array(columns[2]),
                        force=np.array(columns[3]), pose=pose, wrench=wrench,
                        flags=np.array(columns[6], dtype=np.float64),
                        session=np.array(columns[7], dtype=np.float64), name=self.name,
                        axes=self.axes)

    def write(self) -> Path | None:
        """Write the recording to :attr:`path` (atomically); None when no period was recorded
        or the recording has no path."""
        from ..data import write_run_mcap

        if not self._rows or self.path is None:
            return None
        return write_run_mcap(self.path, self.run())


def _optional(extra: Any, first: str, second: str) -> NDArray[np.float64] | None:
    """The per-agent concatenation of two ``extra`` entries, or None when one is missing."""
    if first not in extra or second not in extra:
        return None
    return np.concatenate([np.asarray(extra[first], dtype=np.float64),
                           np.asarray(extra[second], dtype=np.float64)], axis=-1)

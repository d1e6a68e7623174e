"""Runs out: MCAP with standard ROS 2 messages (Foxglove, ``ros2 bag``), and CSV.

A *run* is a mapping of channel name -> ``(T, values, kind)``: times (s), values (n, k) and one
of :data:`CHANNEL_KINDS`, which fixes the ROS 2 message type of the channel's topic
``/<name>``:

=========  =========================  ===============================================
kind       message                    values
=========  =========================  ===============================================
"pose"     geometry_msgs/PoseStamped  (n, 3) x, y, z in m (identity orientation) or
                                      (n, 7) x, y, z, qw, qx, qy, qz (renormalised)
"wrench"   geometry_msgs/WrenchStamped (n, 6) fx, fy, fz (N), tx, ty, tz (Nm)
"joints"   sensor_msgs/JointState     (n, k) positions, rad (names j0, j1, ...)
"force"    std_msgs/Float64MultiArray (n, k) forces, N, along the named axes (CSV columns
                                      ``<channel>.x [N]``, ...; default x, y, z for 3)
"array"    std_msgs/Float64MultiArray (n, k) any DOFs (one dimension labelled by the
                                      channel); the time is the MCAP log time
=========  =========================  ===============================================

A channel may be ``(T, values, kind, fields)``: ``fields`` names the k components (the CSV
columns ``<channel>.<field> [unit]``), e.g. the commanded axes of a "force" channel.

The MCAP file is written by :class:`comotion.data.McapRunWriter` (the ``mcap`` library's
writer; CDR messages with their ``ros2msg`` schemas from rosbags' ROS 2 Humble type store,
chunk, data and summary CRCs) into a temporary file beside the target, which then replaces it
atomically (:func:`comotion._fileio.atomic_open`).
"""

from __future__ import annotations

import os
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._errors import InvalidInputError
from .._fileio import atomic_open, atomic_write_text
from ..validation import check_array, check_choice, check_trajectory
from ._demonstration import normalized_quaternions

__all__ = ["CHANNEL_KINDS", "MESSAGE_OF_KIND", "Run", "epochs_run", "rollout_run",
           "write_run_csv", "write_run_mcap"]

CHANNEL_KINDS = ("pose", "wrench", "joints", "force", "array")
MESSAGE_OF_KIND = {
    "pose": "geometry_msgs/msg/PoseStamped",
    "wrench": "geometry_msgs/msg/WrenchStamped",
    "joints": "sensor_msgs/msg/JointState",
    "force": "std_msgs/msg/Float64MultiArray",
    "array": "std_msgs/msg/Float64MultiArray",
}
Run = Mapping[str, tuple[ArrayLike, ArrayLike, str]]
_CHANNEL_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_]*(/[A-Za-z][A-Za-z0-9_]*)*$")


def _fields(kind: str, n_values: int) -> tuple[tuple[str, ...], tuple[str, ...]]:
    if kind == "pose":
        return (("x", "y", "z", "qw", "qx", "qy", "qz")[:n_values],
                ("m",) * 3 + ("1",) * (n_values - 3))
    if kind == "wrench":
        return ("fx", "fy", "fz", "tx", "ty", "tz"), ("N",) * 3 + ("Nm",) * 3
    if kind == "force":
        names = ("x", "y", "z") if n_values == 3 else tuple(f"f{i}" for i in range(n_values))
        return names, ("N",) * n_values
    prefix, unit = ("j", "rad") if kind == "joints" else ("v", "1")
    return tuple(f"{prefix}{i}" for i in range(n_values)), (unit,) * n_values


def _checked_channels(run: Run) -> dict[str, tuple[Any, ...]]:
    """``run`` validated, each channel as given: (T, values, kind) or with its fields."""
    checked = _checked_run(run)
    return {name: checked[name][:3] if len(channel) == 3
            else (*checked[name][:3], checked[name][3][0])
            for name, channel in run.items()}


def _checked_run(run: Run) -> dict[str, tuple[Any, ...]]:
    if not isinstance(run, Mapping) or not run:
        raise InvalidInputError("run must be a non-empty mapping of channel name ->"
                                " (T, values, kind)")
    checked = {}
    for name, channel in run.items():
        if not isinstance(name, str) or not _CHANNEL_NAME.match(name):
            raise InvalidInputError(
                f"channel name must be a ROS name (letters, digits, _ and /), got {name!r}"
            )
        if not isinstance(channel, tuple) or len(channel) not in (3, 4):
            raise InvalidInputError(
                f"channel {name!r} must be a tuple (T, values, kind) or (T, values, kind,"
                " fields)")
        T, values, kind = channel[:3]
        kind = check_choice(f"kind of channel {name!r}", kind, CHANNEL_KINDS)
        try:
            T, values = check_trajectory(T, values, min_samples=1)
        except InvalidInputError as error:
            raise InvalidInputError(f"channel {name!r}: {error}") from None
        expected = {"pose": (3, 7), "wrench": (6,)}.get(kind)
        if expected and values.shape[1] not in expected:
            raise InvalidInputError(
                f"channel {name!r} of kind {kind!r} needs {' or '.join(map(str, expected))}"
                f" values per sample, got {values.shape[1]}"
            )
        if kind == "pose" and values.shape[1] == 7:
            values = values.copy()
            values[:, 3:] = normalized_quaternions(f"channel {name!r}", values[:, 3:])
        if T[0] < 0.0:
            raise InvalidInputError(f"channel {name!r}: T must start at >= 0 s, got {T[0]:g}")
        fields = _channel_fields(name, kind, values.shape[1], channel[3:])
        checked[name] = (T, values, kind, fields)
    return checked


def _channel_fields(name: str, kind: str, n_values: int, given: tuple[Any, ...]
                    ) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """The component names and units of a channel: its own ``fields`` or the kind's."""
    names, units = _fields(kind, n_values)
    if not given:
        return names, units
    fields = given[0]
    if (not isinstance(fields, (tuple, list)) or len(fields) != n_values
            or not all(isinstance(f, str) and _CHANNEL_NAME.match(f) for f in fields)):
        raise InvalidInputError(
            f"fields of channel {name!r} must be {n_values} names (letters, digits, _), got"
            f" {fields!r}")
    return tuple(fields), units


def _message(types: Any, kind: str, name: str, stamp_ns: int, row: NDArray[np.float64],
             frame_id: str) -> Any:
    header = types["std_msgs/msg/Header"](
        stamp=types["builtin_interfaces/msg/Time"](sec=stamp_ns // 1_000_000_000,
                                                   nanosec=stamp_ns % 1_000_000_000),
        frame_id=frame_id,
    )
    vector = types["geometry_msgs/msg/Vector3"]
    if kind == "pose":
        q = row[3:7] if len(row) == 7 else np.array([1.0, 0.0, 0.0, 0.0])
        pose = types["geometry_msgs/msg/Pose"](
            position=types["geometry_msgs/msg/Point"](x=row[0], y=row[1], z=row[2]),
            orientation=types["geometry_msgs/msg/Quaternion"](x=q[1], y=q[2], z=q[3], w=q[0]),
        )
        return types["geometry_msgs/msg/PoseStamped"](header=header, pose=pose)
    if kind == "wrench":
        wrench = types["geometry_msgs/msg/Wrench"](force=vector(x=row[0], y=row[1], z=row[2]),
                                                   torque=vector(x=row[3], y=row[4], z=row[5]))
        return types["geometry_msgs/msg/WrenchStamped"](header=header, wrench=wrench)
    if kind == "joints":
        empty = np.empty(0)
        return types["sensor_msgs/msg/JointState"](
            header=header, name=list(_fields("joints", len(row))[0]), position=row.copy(),
            velocity=empty, effort=empty)
    layout = types["std_msgs/msg/MultiArrayLayout"](
        dim=[types["std_msgs/msg/MultiArrayDimension"](label=name, size=len(row),
                                                        stride=len(row))],
        data_offset=0)
    return types["std_msgs/msg/Float64MultiArray"](layout=layout, data=row.copy())


def write_run_mcap(path: str | os.PathLike[str], run: Run, *, start_ns: int = 0,
                   frame_id: str = "world") -> Path:
    """Write ``run`` to an MCAP file, one topic ``/<channel>`` per channel.

    Parameters
    ----------
    path : path-like
        Target ``.mcap`` file (replaced atomically).
    run : mapping of str to (T, values, kind)
        See the module docstring.
    start_ns : int, default=0
        Time of ``T = 0`` (ns since the epoch); header stamps and log times are
        ``start_ns + round(T * 1e9)``.
    frame_id : str, default="world"
        ``header.frame_id`` of every stamped message.

    Returns
    -------
    Path
        The file written.
    """
    from ._mcap import McapRunWriter

    _checked_run(run)  # every channel checked before the file is opened
    with atomic_open(path) as handle:
        writer = McapRunWriter(handle, start_ns=start_ns, frame_id=frame_id, name=str(path))
        writer.write(run)
        writer.close()
    return Path(path)


def write_run_csv(path: str | os.PathLike[str], run: Run) -> Path:
    """Write ``run`` to one CSV file: ``t [s]`` then ``<channel>.<field> [unit]`` columns.

    Every channel must share one clock (identical ``T``). :func:`comotion.data.load_csv`
    reads the file back.
    """
    channels = _checked_run(run)
    names = list(channels)
    T = channels[names[0]][0]
    for name in names[1:]:
        other = channels[name][0]
        if len(other) != len(T) or not np.array_equal(other, T):
            raise InvalidInputError(
                f"write_run_csv needs every channel on one clock; channel {name!r} has other"
                f" times than {names[0]!r}"
            )
    header = ["t [s]"]
    for name, (_, _, _, (fields, units)) in channels.items():
        header += [f"{name}.{f} [{u}]" for f, u in zip(fields, units, strict=True)]
    table = np.column_stack([T, *(v for _, v, _, _ in channels.values())])
    lines = [",".join(header)] + [",".join(repr(float(x)) for x in row) for row in table]
    return atomic_write_text(path, "\n".join(lines) + "\n")


def rollout_run(T: ArrayLike, Y: ArrayLike, *, name: str = "rollout", kind: str | None = None,
                units: Sequence[str] | None = None
                ) -> dict[str, tuple[NDArray[np.float64], NDArray[np.float64], str]]:
    """A run of one DMP rollout ``(T, Y)``.

    ``kind`` defaults to "pose" when the columns are a position (units m, m, m) or a pose
    (m, m, m, 1, 1, 1, 1), else "array"; without ``units``, 3 or 7 DOFs count as a pose.
    """
    T, Y = check_trajectory(T, Y, min_samples=1)
    if kind is None:
        if units is None:
            kind = "pose" if Y.shape[1] in (3, 7) else "array"
        else:
            pose_units = (("m",) * 3, ("m",) * 3 + ("1",) * 4)
            kind = "pose" if tuple(units) in pose_units else "array"
    return _checked_channels({name: (T, Y, kind)})


def epochs_run(records: Sequence[Any], *, name: str = "ilc"
               ) -> dict[str, tuple[NDArray[np.float64], NDArray[np.float64], str]]:
    """A run of consecutive ILC epochs (:class:`comotion.coupling.EpochRecord`).

    Epoch k starts one period after epoch k-1 ends, so all epochs play back in order on one
    clock. Channels: ``<name>/command/agent<i>`` and ``<name>/position/agent<i>`` (m; "pose"
    for 3 DOFs, else "array"), ``<name>/coupling_force``, ``<name>/error`` (N) and
    ``<name>/learned`` (m), all "array", and ``<name>/epoch`` (the epoch index).
    """
    if isinstance(records, (str, bytes)) or not isinstance(records, Sequence) or not records:
        raise InvalidInputError("records must be a non-empty sequence of EpochRecord")
    fields = ("t", "command", "position", "coupling_force", "error", "learned", "epoch")
    for i, record in enumerate(records):
        if not all(hasattr(record, f) for f in fields):
            raise InvalidInputError(
                f"records[{i}] must be an EpochRecord, got {type(record).__name__}"
            )
    times, offset = [], 0.0
    for record in records:
        t = check_array("record.t", record.t, ndim=1, min_length=2)
        times.append(offset + t - t[0])
        offset = times[-1][-1] + float(t[1] - t[0])
    T = np.concatenate(times)
    stacked = {f: np.concatenate([np.asarray(getattr(r, f), dtype=np.float64) for r in records])
               for f in fields[1:-1]}
    n_agents, n_dims = stacked["command"].shape[1:]
    position_kind = "pose" if n_dims == 3 else "array"
    run: dict[str, tuple[Any, Any, str]] = {}
    for i in range(n_agents):
        for quantity in ("command", "position"):
            run[f"{name}/{quantity}/agent{i + 1}"] = (T, stacked[quantity][:, i], position_kind)
    for quantity in ("coupling_force", "error", "learned"):
        run[f"{name}/{quantity}"] = (T, stacked[quantity], "array")
    epoch = np.concatenate([np.full(len(r.t), float(r.epoch)) for r in records])
    run[f"{name}/epoch"] = (T, epoch[:, np.newaxis], "array")
    return _checked_channels(run)

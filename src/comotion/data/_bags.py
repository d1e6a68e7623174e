"""Demonstrations from ROS 1 bags and ROS 2 bags (sqlite3 or MCAP storage), read by rosbags.

A topic is named as recorded (``/arm/pose``); a transform out of a ``tf2_msgs/TFMessage`` topic
is named ``TOPIC:PARENT->CHILD`` (``/tf:world->tool``). Every topic is interpolated onto one
clock: the time stamps of the first topic inside the span all topics cover, or a uniform clock
of period ``dt``. Positions are interpolated linearly, quaternions by slerp on one hemisphere.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._errors import FileFormatError, InvalidInputError
from ..validation import check_positive
from ._demonstration import (
    Demonstration,
    DemonstrationPair,
    continuous_hemisphere,
    interpolate,
    normalized_quaternions,
)
from ._mcap import verify_mcap

__all__ = ["MESSAGE_TYPES", "load_bag", "load_bag_pair"]

POSE_FIELDS = ("x", "y", "z", "qw", "qx", "qy", "qz")
WRENCH_FIELDS = ("fx", "fy", "fz", "tx", "ty", "tz")
TF_TYPE = "tf2_msgs/msg/TFMessage"


@dataclass(frozen=True)
class _Series:
    stamps: NDArray[np.int64]  # ns
    Y: NDArray[np.float64]
    fields: tuple[str, ...]
    units: tuple[str, ...]


# Rows are tuples: the garbage collector stops tracking tuples of floats, not lists.
def _pose_row(pose: Any) -> tuple[float, ...]:
    p, q = pose.position, pose.orientation
    return (p.x, p.y, p.z, q.w, q.x, q.y, q.z)


def _transform_row(transform: Any) -> tuple[float, ...]:
    p, q = transform.translation, transform.rotation
    return (p.x, p.y, p.z, q.w, q.x, q.y, q.z)


def _wrench_row(wrench: Any) -> tuple[float, ...]:
    f, t = wrench.force, wrench.torque
    return (f.x, f.y, f.z, t.x, t.y, t.z)


POSE_UNITS = ("m",) * 3 + ("1",) * 4
WRENCH_UNITS = ("N",) * 3 + ("Nm",) * 3

_Extractor = tuple[tuple[str, ...], tuple[str, ...], Callable[[Any], tuple[float, ...]]]
# message type -> (fields, units, row of a message)
_EXTRACTORS: dict[str, _Extractor] = {
    "geometry_msgs/msg/PoseStamped": (POSE_FIELDS, POSE_UNITS, lambda m: _pose_row(m.pose)),
    "geometry_msgs/msg/TransformStamped": (POSE_FIELDS, POSE_UNITS,
                                           lambda m: _transform_row(m.transform)),
    "geometry_msgs/msg/WrenchStamped": (WRENCH_FIELDS, WRENCH_UNITS,
                                        lambda m: _wrench_row(m.wrench)),
}
MESSAGE_TYPES = (*_EXTRACTORS, "sensor_msgs/msg/JointState", TF_TYPE)
"""The message types a demonstration can be loaded from (ROS 1 names read as ``pkg/Name``)."""


def _stamp(message: Any, log_time_ns: int) -> int:
    header = getattr(message, "header", None)
    if header is None:
        return log_time_ns
    stamp = header.stamp
    ns = int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)
    return ns if ns > 0 else log_time_ns


def _normalized_type(msgtype: str) -> str:
    """ROS 1 ``pkg/Name`` as ROS 2 ``pkg/msg/Name``."""
    parts = msgtype.split("/")
    return f"{parts[0]}/msg/{parts[1]}" if len(parts) == 2 else msgtype


def _open_reader(path: Path) -> Any:
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    if not path.exists():
        raise FileFormatError(f"bag {path} does not exist")
    for part in sorted(path.glob("*.mcap")) if path.is_dir() else [path]:
        if part.suffix.lower() == ".mcap":
            try:
                verify_mcap(part)  # rosbags checks chunk CRCs only, and only when it reads them
            except FileFormatError as error:
                raise FileFormatError(f"cannot read bag {path}: {error}") from None
    try:
        reader = AnyReader([path], default_typestore=get_typestore(Stores.ROS2_HUMBLE))
        reader.open()
    except Exception as error:  # rosbags raises many types for a damaged bag
        raise FileFormatError(f"cannot read bag {path}: {_describe(error)}") from None
    return reader


def _describe(error: BaseException) -> str:
    text = " ".join(str(error).split())
    return text or type(error).__name__


def _split_spec(spec: str) -> tuple[str, tuple[str, str] | None]:
    topic, sep, frames = spec.partition(":")
    if not sep:
        return spec, None
    parent, arrow, child = frames.partition("->")
    if not arrow or not parent or not child:
        raise InvalidInputError(
            f"topic {spec!r} must be TOPIC or TOPIC:PARENT->CHILD (e.g. /tf:world->tool)"
        )
    return topic, (parent.lstrip("/"), child.lstrip("/"))


def _read_topic(reader: Any, path: Path, spec: str) -> _Series:
    topic, frames = _split_spec(spec)
    connections = [c for c in reader.connections if c.topic == topic]
    if not connections:
        listing = ", ".join(
            f"{c.topic} ({_normalized_type(c.msgtype)})"
            for c in sorted({c.topic: c for c in reader.connections}.values(),
                            key=lambda c: c.topic)
        ) or "none"
        raise FileFormatError(f"bag {path} has no topic {topic!r}; it has: {listing}")
    msgtype = connections[0].msgtype
    kind = _normalized_type(msgtype)
    if kind not in MESSAGE_TYPES:
        raise FileFormatError(
            f"topic {topic} of bag {path} has message type {kind}; supported:"
            f" {', '.join(MESSAGE_TYPES)}"
        )
    if (kind == TF_TYPE) != (frames is not None):
        raise InvalidInputError(
            f"topic {spec!r}: name a transform as {topic}:PARENT->CHILD for a {TF_TYPE} topic"
            if kind == TF_TYPE else f"topic {spec!r}: frames are only for {TF_TYPE} topics"
        )
    messages = _messages(reader, connections, path)
    if kind == TF_TYPE:
        return _tf_series(messages, path, topic, frames)
    if kind == "sensor_msgs/msg/JointState":
        return _joint_series(messages, path, topic)
    fields, units, row = _EXTRACTORS[kind]
    stamps, rows = [], []
    for message, log_time in messages:  # streamed: keeping 10^5 message objects alive is slow
        stamps.append(_stamp(message, log_time))
        rows.append(row(message))
    values = np.array(rows, dtype=np.float64).reshape(-1, len(fields))
    return _series(np.array(stamps, dtype=np.int64), values, fields, units, path, topic)


def _messages(reader: Any, connections: list[Any], path: Path) -> Iterator[tuple[Any, int]]:
    """Deserialized messages with their log times (ns)."""
    try:
        for connection, log_time, raw in reader.messages(connections=connections):
            yield reader.deserialize(raw, connection.msgtype), log_time
    except Exception as error:  # rosbags raises many types for a truncated or corrupt bag
        raise FileFormatError(f"cannot read bag {path}: {_describe(error)}") from None


def _tf_series(messages: Iterator[tuple[Any, int]], path: Path, topic: str,
               frames: tuple[str, str]) -> _Series:
    parent, child = frames
    stamps, rows, seen = [], [], set()
    for message, log_time in messages:
        for transform in message.transforms:
            pair = (transform.header.frame_id.lstrip("/"), transform.child_frame_id.lstrip("/"))
            seen.add(pair)
            if pair == (parent, child):
                stamps.append(_stamp(transform, log_time))
                rows.append(_transform_row(transform.transform))
    if not rows:
        have = ", ".join(f"{p}->{c}" for p, c in sorted(seen)) or "none"
        raise FileFormatError(
            f"topic {topic} of bag {path} has no transform {parent}->{child}; it has: {have}"
        )
    return _series(np.array(stamps, dtype=np.int64), np.array(rows), POSE_FIELDS, POSE_UNITS,
                   path, f"{topic}:{parent}->{child}")


def _joint_series(messages: Iterator[tuple[Any, int]], path: Path, topic: str) -> _Series:
    names: tuple[str, ...] = ()
    stamps, rows = [], []
    for message, log_time in messages:
        names = names or tuple(message.name)
        by_name = dict(zip(message.name, np.asarray(message.position, dtype=np.float64),
                           strict=False))
        missing = [n for n in names if n not in by_name]
        if missing:
            raise FileFormatError(
                f"topic {topic} of bag {path}: a JointState lacks the position of {missing}"
            )
        stamps.append(_stamp(message, log_time))
        rows.append(tuple(by_name[n] for n in names))
    if not names:
        raise FileFormatError(f"topic {topic} of bag {path} has no joint positions")
    return _series(np.array(stamps, dtype=np.int64), np.array(rows), names,
                   ("rad",) * len(names), path, topic)


def _series(stamps: NDArray[np.int64], values: NDArray[np.float64], fields: tuple[str, ...],
            units: tuple[str, ...], path: Path, topic: str) -> _Series:
    if len(stamps) < 2:
        raise FileFormatError(f"topic {topic} of bag {path} has {len(stamps)} message(s),"
                              " need at least 2")
    order = np.argsort(stamps, kind="stable")
    stamps, values = stamps[order], values[order]
    keep = np.concatenate(([True], np.diff(stamps) > 0))  # a repeated stamp: keep the first
    if not np.all(np.isfinite(values[keep])):
        raise FileFormatError(f"topic {topic} of bag {path} holds NaN or inf values")
    values = values[keep].copy()
    if fields == POSE_FIELDS:
        values[:, 3:] = continuous_hemisphere(
            normalized_quaternions(f"topic {topic} of bag {path}", values[:, 3:]))
    return _Series(stamps[keep], values, fields, units)


def _align(series: list[_Series], names: list[str], dt: float | None, path: Path
           ) -> Demonstration:
    origin = min(int(s.stamps[0]) for s in series)
    times = [(s.stamps - origin) * 1e-9 for s in series]
    start = max(T[0] for T in times)
    stop = min(T[-1] for T in times)
    if stop <= start:
        raise FileFormatError(f"the topics of bag {path} do not overlap in time: {names}")
    if dt is None:
        clock = times[0][(times[0] >= start) & (times[0] <= stop)]
    else:
        clock = start + dt * np.arange(int(np.floor((stop - start) / dt + 1e-9)) + 1)
    if len(clock) < 2:
        raise FileFormatError(f"the topics of bag {path} overlap in fewer than 2 samples")
    columns, units, blocks = [], [], []
    for s, T, name in zip(series, times, names, strict=True):
        prefix = name.lstrip("/")
        demo = Demonstration(T, s.Y, tuple(f"{prefix}.{f}" for f in s.fields), s.units)
        same_clock = len(T) == len(clock) and np.array_equal(T, clock)
        blocks.append(demo.Y if same_clock else interpolate(demo, clock).Y)
        columns += demo.columns
        units += s.units
    return Demonstration(clock - clock[0], np.hstack(blocks), tuple(columns), tuple(units),
                         f"{path} ({', '.join(names)})")


def load_bag(
    path: str | os.PathLike[str], topics: Sequence[str], *, dt: float | None = None
) -> Demonstration:
    """Load and time-align topics of a ROS 1 bag (``.bag``) or ROS 2 bag (folder, ``.db3``,
    ``.mcap``) as one demonstration.

    Parameters
    ----------
    path : path-like
    topics : sequence of str
        Topics (see the module docstring for ``TOPIC:PARENT->CHILD``). Columns are named
        ``<topic>.<field>``: x, y, z, qw, qx, qy, qz (m, unit quaternion) for poses and
        transforms, fx, fy, fz, tx, ty, tz (N, Nm) for wrenches, the joint names (rad) for
        joint states.
    dt : float, optional
        Period of a uniform clock, s (default: the first topic's stamps).

    Returns
    -------
    Demonstration
        With ``T`` from 0 at the start of the common span. Header stamps are used; a message
        with a zero stamp is placed at its log time. Messages are sorted by stamp and of
        several with one stamp (e.g. a transform republished) the first is kept.
    """
    return _load(path, topics, dt)[0]


def _load(path: str | os.PathLike[str], topics: Sequence[str], dt: float | None
          ) -> tuple[Demonstration, list[_Series]]:
    path = Path(path)
    if isinstance(topics, str) or not topics:
        raise InvalidInputError(f"topics must be a non-empty sequence of topic names, got"
                                f" {topics!r}")
    dt = None if dt is None else check_positive("dt", dt)
    reader = _open_reader(path)
    try:
        series = [_read_topic(reader, path, spec) for spec in topics]
    finally:
        reader.close()
    return _align(series, list(topics), dt, path), series


def load_bag_pair(
    path: str | os.PathLike[str],
    first: Sequence[str] | str,
    second: Sequence[str] | str,
    *,
    dt: float | None = None,
) -> DemonstrationPair:
    """Two agents' demonstrations (topics ``first`` and ``second``) on one clock.

    E.g. ``load_bag_pair(bag, "/arm/pose", "/tf:world->hand")`` for a robot arm and a tracked
    hand. See :func:`load_bag` for the other arguments.
    """
    first = [first] if isinstance(first, str) else list(first)
    second = [second] if isinstance(second, str) else list(second)
    demo, series = _load(path, [*first, *second], dt)
    n_first = sum(len(s.fields) for s in series[:len(first)])
    return DemonstrationPair(
        demo.select(list(demo.columns[:n_first])), demo.select(list(demo.columns[n_first:]))
    )

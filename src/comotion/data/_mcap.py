"""Runs streamed to MCAP (the ``mcap`` library's writer), and MCAP checksums verified on load.

:class:`McapRunWriter` appends runs (channel name -> ``(T, values, kind)``, see
:mod:`comotion.data._export`) to an open binary stream: chunked, zstd-compressed, with CRCs of
every chunk, of the data section and of the summary; :meth:`McapRunWriter.flush` ends the chunk
in progress, so what was written before it reads back even if the process dies later (by a
scan of the records: the index and summary are written by :meth:`McapRunWriter.close`). Every
channel keeps the ROS 2 message and ``ros2msg`` schema of its kind (ROS 2 Humble type store),
so Foxglove, ``ros2 bag``, rosbags and the mcap readers read the file.

A channel's messages differ only in their stamp and their float64 values, so each channel's
CDR bytes are one template serialised by rosbags, copied per sample with the stamp and the
values put in place by numpy (checked against rosbags' own serialisation when the channel is
added). :func:`verify_mcap` checks the CRCs of a file.
"""

from __future__ import annotations

import mmap
import os
import struct
import zlib
from dataclasses import dataclass
from importlib.metadata import version
from pathlib import Path
from typing import Any, BinaryIO

import numpy as np
from numpy.typing import NDArray

from .._errors import FileFormatError, InvalidInputError
from ._export import MESSAGE_OF_KIND, _checked_run, _message

__all__ = ["McapRunWriter", "verify_mcap"]

_MAGIC = b"\x89MCAP0\r\n"
_CHUNK, _DATA_END, _FOOTER = 0x06, 0x0F, 0x02
_QOS = {"offered_qos_profiles": "[]"}  # what rosbags writes for a connection without QoS
_POSE_ORDER = np.array([0, 1, 2, 4, 5, 6, 3])  # x y z qw qx qy qz -> Point, Quaternion x y z w


@dataclass(frozen=True)
class _Channel:
    id: int
    kind: str
    width: int
    template: NDArray[np.uint8] | None  # None: serialised message by message (joints)
    stamped: bool


class McapRunWriter:
    """Streams runs into an MCAP file on an open binary stream.

    Parameters
    ----------
    stream : binary file object
        Where the file is written (from its first byte); the caller opens and closes it.
    start_ns : int, default=0
        Time of ``T = 0`` (ns since the epoch); header stamps and log times are
        ``start_ns + round(T * 1e9)``.
    frame_id : str, default="world"
        ``header.frame_id`` of every stamped message.
    name : str, default="the MCAP file"
        What errors call the file (its path).
    """

    def __init__(self, stream: BinaryIO, *, start_ns: int = 0, frame_id: str = "world",
                 name: str = "the MCAP file") -> None:
        from mcap.writer import CompressionType, Writer
        from rosbags.typesys import Stores, get_typestore

        if isinstance(start_ns, bool) or not isinstance(start_ns, int) or start_ns < 0:
            raise InvalidInputError(f"start_ns must be an integer >= 0, got {start_ns!r}")
        self.start_ns = start_ns
        self.frame_id = frame_id
        self.name = name
        self.n_messages = 0
        self._typestore = get_typestore(Stores.ROS2_HUMBLE)
        self._writer = Writer(stream, compression=CompressionType.ZSTD, enable_crcs=True,
                              enable_data_crcs=True)
        self._stream = stream
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, _Channel] = {}
        self._writer.start(profile="ros2", library=f"comotion-{_own_version()}; "
                                                   f"mcap-{version('mcap')}")

    def write(self, run: Any) -> None:
        """Append ``run``'s samples, in time order (channels in their order at equal times).

        A channel is added at its first run; later runs must keep its kind and width.
        """
        channels = _checked_run(run)
        encoded, stamps, keys = [], [], []
        for index, (name, (T, values, kind, _)) in enumerate(channels.items()):
            channel = self._channel(name, kind, values.shape[1])
            stamp = self.start_ns + np.round(T * 1e9).astype(np.int64)
            encoded.append((channel, self._encode(channel, name, stamp, values)))
            stamps.append(stamp)
            keys.append(np.full(len(T), index))
        stamp_all, key_all = np.concatenate(stamps), np.concatenate(keys)
        row_all = np.concatenate([np.arange(len(s)) for s in stamps])
        add = self._writer.add_message
        for i in np.lexsort((row_all, key_all, stamp_all)):
            channel, data = encoded[key_all[i]]
            stamp = int(stamp_all[i])
            add(channel.id, log_time=stamp, data=data[row_all[i]], publish_time=stamp)
        self.n_messages += len(stamp_all)

    def flush(self) -> None:
        """End the chunk in progress and hand everything written so far to the operating
        system (the caller fsyncs if it needs the data on disk)."""
        self._writer.flush()

    def close(self) -> None:
        """Write the index and summary (the stream stays open)."""
        self._writer.finish()
        self._stream.flush()

    def _channel(self, name: str, kind: str, width: int) -> _Channel:
        known = self._channels.get(name)
        if known is not None:
            if (known.kind, known.width) != (kind, width):
                raise InvalidInputError(
                    f"channel {name!r} was added as {known.kind!r} with {known.width} values per "
                    f"sample, got {kind!r} with {width}")
            return known
        msgtype = MESSAGE_OF_KIND[kind]
        if msgtype not in self._schemas:
            msgdef, _ = self._typestore.generate_msgdef(msgtype, ros_version=2)
            self._schemas[msgtype] = self._writer.register_schema(
                msgtype, "ros2msg", msgdef.encode())
        channel_id = self._writer.register_channel(f"/{name}", "cdr", self._schemas[msgtype],
                                                   _QOS)
        template = None if kind == "joints" else self._template(kind, name, width)
        channel = _Channel(channel_id, kind, width, template, _is_stamped(kind))
        self._channels[name] = channel
        return channel

    def _serialize(self, kind: str, name: str, stamp: int, row: NDArray[np.float64]) -> bytes:
        message = _message(self._typestore.types, kind, name, stamp, row, self.frame_id)
        return bytes(self._typestore.serialize_cdr(message, MESSAGE_OF_KIND[kind]))

    def _template(self, kind: str, name: str, width: int) -> NDArray[np.uint8]:
        """The channel's message bytes at stamp 0 and zero values; checked against rosbags
        with other values, so a change of the type store cannot go unnoticed."""
        template = np.frombuffer(self._serialize(kind, name, 0, _zero_row(kind, width)),
                                 dtype=np.uint8).copy()
        probe = 1.0 + np.arange(width) / 8.0
        if kind == "pose" and width == 7:
            probe[3:] /= np.linalg.norm(probe[3:])
        stamp = 1_234_567_890_123_456_789
        channel = _Channel(0, kind, width, template, _is_stamped(kind))
        ours = self._encode(channel, name, np.array([stamp]), probe[np.newaxis])[0]
        if ours != self._serialize(kind, name, stamp, probe):
            raise RuntimeError(f"the CDR layout of {kind!r} messages is not the expected one")
        return template

    def _encode(self, channel: _Channel, name: str, stamps: NDArray[np.int64],
                values: NDArray[np.float64]) -> list[bytes]:
        if channel.template is None:
            return [self._serialize(channel.kind, name, int(s), row)
                    for s, row in zip(stamps, values, strict=True)]
        n, template = len(stamps), channel.template
        buffer = np.tile(template, (n, 1))
        if channel.stamped:
            sec, nanosec = np.divmod(stamps, 1_000_000_000)
            buffer[:, 4:8] = sec.astype("<i4").view(np.uint8).reshape(n, 4)
            buffer[:, 8:12] = nanosec.astype("<u4").view(np.uint8).reshape(n, 4)
        floats = values
        if channel.kind == "pose":
            if channel.width == 3:  # identity orientation
                floats = np.hstack([values, np.tile([1.0, 0.0, 0.0, 0.0], (n, 1))])
            floats = floats[:, _POSE_ORDER]
        tail = 8 * floats.shape[1]
        buffer[:, len(template) - tail:] = (np.ascontiguousarray(floats, dtype="<f8")
                                            .view(np.uint8).reshape(n, tail))
        return [row.tobytes() for row in buffer]


def _zero_row(kind: str, width: int) -> NDArray[np.float64]:
    row = np.zeros(width)
    if kind == "pose" and width == 7:
        row[3] = 1.0
    return row


def _own_version() -> str:
    try:
        return version("comotion")
    except Exception:  # not installed (a source checkout on sys.path)
        return "unknown"


def verify_mcap(path: str | os.PathLike[str]) -> None:
    """Check the CRCs an MCAP file carries: of every chunk, the data section and the summary.

    A CRC of 0 means "not computed" (rosbags writes none), so such a file passes unchecked.

    Raises
    ------
    FileFormatError
        A CRC does not match, or the records do not fit the file (truncated or damaged).
    """
    path = Path(path)
    try:
        with path.open("rb") as handle, mmap.mmap(handle.fileno(), 0,
                                                  access=mmap.ACCESS_READ) as data:
            _verify(data, path)
    except (OSError, ValueError) as error:
        if isinstance(error, FileFormatError):
            raise
        raise FileFormatError(f"cannot read MCAP file {path}: {error}") from None


def _verify(data: mmap.mmap, path: Path) -> None:
    size = len(data)
    if size < 2 * len(_MAGIC) or data[:8] != _MAGIC or data[size - 8:] != _MAGIC:
        raise FileFormatError(f"MCAP file {path} is damaged or incomplete: no MCAP magic at "
                              "its start and end")
    position = len(_MAGIC)
    while position < size - len(_MAGIC):
        if position + 9 > size - len(_MAGIC):
            raise _damaged(path, position, "a record header runs past the end")
        opcode = data[position]
        (length,) = struct.unpack_from("<Q", data, position + 1)
        body, end = position + 9, position + 9 + length
        if end > size - len(_MAGIC):
            raise _damaged(path, position, "a record runs past the end")
        if opcode == _CHUNK:
            _check_chunk(data, body, end, path, position)
        elif opcode == _DATA_END and length >= 4:
            (crc,) = struct.unpack_from("<I", data, body)
            if crc and zlib.crc32(data[:position]) != crc:
                raise _damaged(path, position, "the data section's CRC does not match")
        elif opcode == _FOOTER and length >= 20:
            summary_start, _, crc = struct.unpack_from("<QQI", data, body)
            if crc and summary_start and (summary_start > position
                                         or zlib.crc32(data[summary_start:body + 16]) != crc):
                raise _damaged(path, position, "the summary's CRC does not match")
        position = end


def _check_chunk(data: mmap.mmap, body: int, end: int, path: Path, position: int) -> None:
    _, _, uncompressed_size, crc = struct.unpack_from("<QQQI", data, body)
    (name_length,) = struct.unpack_from("<I", data, body + 28)
    at = body + 32 + name_length
    if at + 8 > end:
        raise _damaged(path, position, "a chunk header runs past its record")
    compression = bytes(data[body + 32:at]).decode("utf-8", "replace")
    (compressed_size,) = struct.unpack_from("<Q", data, at)
    if at + 8 + compressed_size > end:
        raise _damaged(path, position, "a chunk's data runs past its record")
    if not crc:
        return
    payload = data[at + 8:at + 8 + compressed_size]
    try:
        raw = _decompress(payload, compression, uncompressed_size)
    except Exception:  # zstd and lz4 raise their own types for damaged frames
        raise _damaged(path, position, "a chunk does not decompress") from None
    if len(raw) != uncompressed_size or zlib.crc32(raw) != crc:
        raise _damaged(path, position, "a chunk's CRC does not match")


def _decompress(payload: bytes, compression: str, size: int) -> bytes:
    if compression == "":
        return payload
    if compression == "zstd":
        import zstandard

        return zstandard.ZstdDecompressor().decompress(payload, max_output_size=size)
    if compression == "lz4":
        import lz4.frame

        return lz4.frame.decompress(payload)
    raise ValueError(f"unknown chunk compression {compression!r}")


def _damaged(path: Path, offset: int, what: str) -> FileFormatError:
    return FileFormatError(f"MCAP file {path} is damaged at byte {offset}: {what}")


def _is_stamped(kind: str) -> bool:
    """Whether a kind's message carries a header (Float64MultiArray has none)."""
    return MESSAGE_OF_KIND[kind] != "std_msgs/msg/Float64MultiArray"

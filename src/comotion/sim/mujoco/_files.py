"""The files a scene names, checked before anything reads them: regular, bounded, inside.

A FIFO or a device named as a mesh would block MuJoCo's reader forever, and a sparse file of a
gigabyte would be read whole; so every scene, model and mesh file is ``stat``-ed first and must
be a regular file no larger than its limit. A ``package://`` URI must stay inside its package
folder: ``..`` and absolute remainders are refused (symlinks the package itself holds are its
own business and are followed).
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

from ..._errors import FileFormatError

__all__ = ["MAX_MESH_BYTES", "MAX_MODEL_BYTES", "MAX_SCENE_BYTES", "checked_file",
           "inside_package", "read_text", "resolved"]

MAX_SCENE_BYTES = 1 << 20  # a scene file: a few kB of TOML
MAX_MODEL_BYTES = 32 << 20  # an MJCF or URDF arm model or stage
MAX_MESH_BYTES = 128 << 20  # a mesh (the Panda's largest is 4 MB)


def resolved(path: Path, label: str) -> Path:
    """``path`` made absolute with its symlinks resolved; a symlink loop is one error line."""
    try:
        return path.expanduser().resolve()
    except (RuntimeError, OSError) as error:  # RuntimeError: a symlink loop (Python < 3.13)
        raise FileFormatError(f"{label} {str(path)!r} cannot be resolved: "
                              f"{_reason(error)}") from None


def checked_file(path: Path, label: str, limit: int) -> Path:
    """``path`` if it is a regular file of at most ``limit`` bytes; else one error line.

    Only ``stat`` is called: nothing is opened, so a FIFO cannot block.
    """
    try:
        info = os.stat(path)
    except FileNotFoundError:
        raise FileFormatError(f"{label} file {str(path)!r} does not exist") from None
    except OSError as error:
        raise FileFormatError(f"{label} file {str(path)!r} cannot be read: "
                              f"{_reason(error)}") from None
    if not stat.S_ISREG(info.st_mode):
        raise FileFormatError(f"{label} {str(path)!r} is not a regular file")
    if info.st_size > limit:
        raise FileFormatError(f"{label} {str(path)!r} has {info.st_size} bytes, more than "
                              f"the {limit} bytes allowed")
    return path


def read_text(path: Path, label: str, limit: int) -> str:
    """The UTF-8 text of a checked file (:func:`checked_file`), read without blocking."""
    checked_file(path, label, limit)
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
        with os.fdopen(fd, "rb") as handle:
            data = handle.read(limit + 1)
    except OSError as error:
        raise FileFormatError(f"{label} {str(path)!r} cannot be read: "
                              f"{_reason(error)}") from None
    if len(data) > limit:  # it grew since the stat
        raise FileFormatError(f"{label} {str(path)!r} has more than the {limit} bytes allowed")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as error:
        raise FileFormatError(f"{label} {str(path)!r} is not UTF-8 text (byte "
                              f"{error.start})") from None


def inside_package(root: Path, rest: str, uri: str, label: str) -> Path:
    """``root / rest`` if it stays inside the package folder ``root``; else one error line."""
    candidate = os.path.normpath(os.path.join(root, rest))
    if (os.path.isabs(rest) or os.path.commonpath([candidate, os.path.normpath(root)])
            != os.path.normpath(root)):
        raise FileFormatError(f"{label}: {uri!r} leaves its package folder {str(root)!r}")
    return Path(candidate)


def _reason(error: BaseException) -> str:
    if isinstance(error, OSError) and error.strerror:
        return error.strerror
    return str(error) or type(error).__name__

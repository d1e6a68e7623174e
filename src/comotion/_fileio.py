"""Atomic file writes: a temporary file beside the target, fsync, rename, fsync of the folder.

A save keeps what a plain ``open(path, "w")`` keeps: an existing file's permission bits (a new
file gets ``0o666 & ~umask``), and a symlink stays a link (the file it points to is replaced).
Temporary files are named ``.<name>.<pid>-<random>.comotion-tmp``; one left by a save that was
killed (its process is gone) is removed by the next save of the same file. Errors name the
caller's path, never the temporary one. :func:`atomic_open` streams large content into
such a temporary file.
"""

from __future__ import annotations

import contextlib
import os
import re
import secrets
import stat
from collections.abc import Iterator
from pathlib import Path
from typing import BinaryIO

__all__ = ["TEMP_SUFFIX", "atomic_open", "atomic_write_bytes", "atomic_write_text",
           "named_os_error"]

TEMP_SUFFIX = ".comotion-tmp"


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> Path:
    """Write ``data`` to ``path`` so that readers see either the old or the new file, never half.

    Returns ``path`` as a :class:`~pathlib.Path`. Raises the :class:`OSError` of the failing
    step, with ``path`` as its file name.
    """
    with atomic_open(path) as handle:
        handle.write(data)
    return Path(path)


def atomic_write_text(path: str | os.PathLike[str], text: str) -> Path:
    """Write UTF-8 ``text`` to ``path`` atomically."""
    return atomic_write_bytes(path, text.encode("utf-8"))


def named_os_error(error: OSError, path: str | os.PathLike[str]) -> OSError:
    """``error`` (same type, errno and text) with ``path`` as its file name."""
    return type(error)(error.errno, error.strerror or str(error), str(path))


@contextlib.contextmanager
def atomic_open(path: str | os.PathLike[str]) -> Iterator[BinaryIO]:
    """A binary handle on a temporary file that replaces ``path`` when the block ends.

    Content too large to build in memory is streamed into the handle; nothing appears at
    ``path`` until the block ends without an exception (then fsync, rename, fsync of the
    folder), and the temporary file is removed when it raises. Every :class:`OSError`, of the
    block's writes too, names ``path``.
    """
    target = Path(path)
    real = Path(os.path.realpath(target))
    try:
        real.parent.mkdir(parents=True, exist_ok=True)
        mode = _mode_for(real)
        _remove_stale_temps(real)
        tmp = real.parent / f".{real.name}.{os.getpid()}-{secrets.token_hex(4)}{TEMP_SUFFIX}"
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    except OSError as error:
        raise named_os_error(error, target) from None
    try:
        with os.fdopen(fd, "wb") as handle:
            os.fchmod(handle.fileno(), mode)
            yield handle
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, real)
        _fsync_folder(real.parent)
    except BaseException as error:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        if isinstance(error, OSError):
            raise named_os_error(error, target) from None
        raise


def _mode_for(real: Path) -> int:
    """The existing file's permission bits, else what ``open()`` would give a new file."""
    try:
        return stat.S_IMODE(os.stat(real).st_mode)
    except FileNotFoundError:
        return 0o666 & ~_umask()


def _umask() -> int:
    # Reading the umask with os.umask() briefly changes it for every thread; Linux reports it.
    with contextlib.suppress(OSError, ValueError), open("/proc/self/status") as status:
        for line in status:
            if line.startswith("Umask:"):
                return int(line.split()[1], 8)
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _remove_stale_temps(real: Path) -> None:
    """Delete temporary files of ``real`` whose writing process no longer exists."""
    pattern = re.compile(rf"^\.{re.escape(real.name)}\.(\d+)-[0-9a-f]+{re.escape(TEMP_SUFFIX)}$")
    with contextlib.suppress(OSError):
        for entry in os.scandir(real.parent):
            found = pattern.match(entry.name)
            if found and not _process_alive(int(found.group(1))):
                with contextlib.suppress(OSError):
                    os.unlink(entry.path)


def _process_alive(pid: int) -> bool:
    if pid == os.getpid():
        return True  # another thread of ours may be writing it
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _fsync_folder(folder: Path) -> None:
    """Make the rename durable: without this a crash may bring the old file back."""
    fd = os.open(folder, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
    try:
        os.fsync(fd)
    finally:
        os.close(fd)

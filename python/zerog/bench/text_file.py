"""Reading a user's text input file (a URDF, a gains file) with one kind of error for every
way it can fail: a path that is not there, a folder, a FIFO or a device, a file larger than
the input can be, bytes that are not text."""
from __future__ import annotations

import os
import stat
from pathlib import Path
from typing import Type, Union

#: What ``os.fspath`` accepts: ``str``, ``bytes`` and ``os.PathLike`` paths.
UserPath = Union[str, bytes, "os.PathLike[str]", "os.PathLike[bytes]"]

_KINDS = (
    (stat.S_ISDIR, "a folder"),
    (stat.S_ISFIFO, "a FIFO (named pipe)"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISSOCK, "a socket"),
)


def user_path(path: UserPath) -> Path:
    """``path`` as a :class:`Path`, whichever of Python's path types it is."""
    return Path(os.fsdecode(os.fspath(path)))


def file_kind(mode: int) -> str:
    """What a file of ``st_mode`` ``mode`` is, in words."""
    return next((words for test, words in _KINDS if test(mode)), "not a regular file")


def read_text_file(path: UserPath, what: str, error: Type[Exception], max_bytes: int) -> str:
    """The text of ``path``; ``error`` naming ``what`` and the path when it does not exist, is
    not a regular file, is larger than ``max_bytes``, cannot be read or is not UTF-8 text.

    Only a regular file is opened, without blocking, and checked again on its descriptor before
    any byte is read: a FIFO would otherwise wait for a writer forever and ``/dev/zero`` fill
    the memory.
    At most ``max_bytes + 1`` bytes are read, since a size in ``stat`` can be wrong (``/proc``)."""
    if not os.fspath(path):
        raise error(f"{what}: expected a path, got an empty one")
    p = user_path(path)
    name = f"{what} {str(p)!r}"
    fd = -1
    try:
        # stat first: opening a device can act (a tape rewinds, a watchdog arms), so only a
        # regular file is opened; fstat on the open file closes the race of a swap between.
        mode = os.stat(p).st_mode
        if stat.S_ISREG(mode):
            fd = os.open(p, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
            mode = os.fstat(fd).st_mode
    except FileNotFoundError:
        raise error(f"{name} does not exist") from None
    except OSError as e:
        raise error(f"{name} cannot be opened: {e.strerror or e}") from None
    if not stat.S_ISREG(mode):
        if fd >= 0:
            os.close(fd)
        raise error(f"{name} is {file_kind(mode)}, expected a regular file")
    with os.fdopen(fd, "rb") as f:
        try:
            data = f.read(max_bytes + 1)
        except OSError as e:
            raise error(f"{name} cannot be read: {e.strerror or e}") from None
    if len(data) > max_bytes:
        raise error(f"{name} is larger than {max_bytes // 2**20} MiB, more than {what} can be")
    try:
        # utf-8-sig: a byte-order mark, as some editors write, is not part of the text.
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        raise error(f"{name} cannot be read as text: byte {e.start} is not UTF-8") from None

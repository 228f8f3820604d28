"""Opening an input file: a regular file only, its size checked before it is read.

A FIFO given as a scene would block a reader for ever, ``/dev/zero`` as a ROS map YAML would
fill memory, and opening some devices has side effects; so the path is ``stat``-ed first
(following symbolic links) and anything but a regular file is refused without being opened.
The file is then opened non-blocking (in case it was swapped for a FIFO in between),
checked again on the open descriptor, and read up to its limit and not a byte beyond (a
file that grows while it is read is caught too). Every file read is recorded in the command's
ledger (:mod:`affordnav.inputs.ledger`).
"""

from __future__ import annotations

import errno
import os
import stat
from pathlib import Path

from affordnav.errors import SceneError
from affordnav.inputs import ledger

_KINDS = (
    (stat.S_ISFIFO, "a FIFO (named pipe)"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISSOCK, "a socket"),
)


def kind_of(mode: int) -> str:
    """What a file of this ``st_mode`` is, in words ("a FIFO (named pipe)", ...)."""
    if stat.S_ISDIR(mode):
        return "a directory"
    if stat.S_ISREG(mode):
        return "a regular file"
    for test, name in _KINDS:
        if test(mode):
            return name
    return "not a regular file"


def read_input(
    path: str | os.PathLike[str],
    *,
    limit: int,
    what: str,
    source: str | None = None,
    missing: str | None = None,
) -> bytes:
    """The bytes of the regular file ``path``, at most ``limit`` of them.

    ``what`` names the kind of file in messages ("scene file", "ROS map YAML"); ``source`` is
    the name messages start with (default: the path as given); ``missing`` replaces the
    message for a path that does not exist. Every failure is a one-line SceneError.
    """
    name = source if source is not None else os.fspath(path)
    try:
        before = os.stat(path)
    except OSError as exc:
        raise SceneError(name, _os_reason(exc, what, missing)) from None
    except ValueError:  # an embedded NUL byte
        raise SceneError(name, "the file name holds a NUL character") from None
    _require_regular(before.st_mode, path, name, what)
    _require_size(before.st_size, limit, name, what)
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0)
    flags |= getattr(os, "O_CLOEXEC", 0) | getattr(os, "O_BINARY", 0)
    try:
        fd = os.open(path, flags)
    except OSError as exc:
        raise SceneError(name, _os_reason(exc, what, missing)) from None
    try:
        opened = os.fstat(fd)
        _require_regular(opened.st_mode, path, name, what)
        if (opened.st_dev, opened.st_ino) != (before.st_dev, before.st_ino):
            raise SceneError(name, "the file was replaced while it was being opened")
        _require_size(opened.st_size, limit, name, what)
        data = _read_at_most(fd, opened.st_size, limit, name, what)
    except OSError as exc:
        raise SceneError(name, _os_reason(exc, what, missing)) from None
    finally:
        os.close(fd)
    ledger.record(opened, path, what)
    return data


def read_input_text(
    path: str | os.PathLike[str],
    *,
    limit: int,
    what: str,
    source: str | None = None,
    missing: str | None = None,
) -> str:
    """:func:`read_input` decoded as UTF-8 (a leading byte-order mark is dropped)."""
    name = source if source is not None else os.fspath(path)
    data = read_input(path, limit=limit, what=what, source=source, missing=missing)
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise SceneError(
            name, f"not UTF-8 text (byte {exc.start} cannot be decoded; binary file?)"
        ) from None


def _require_regular(mode: int, path: str | os.PathLike[str], name: str, what: str) -> None:
    if stat.S_ISREG(mode):
        return
    if stat.S_ISDIR(mode):
        raise SceneError(name, f"is a directory, not a {what}")
    kind = kind_of(mode)
    if Path(path).is_symlink():
        target = os.readlink(path)
        raise SceneError(
            name, f"is a symbolic link to {kind} ({target[:200]}), not a regular file; "
            f"affordnav reads a {what} only from a regular file"
        )
    raise SceneError(
        name, f"is {kind}, not a regular file; affordnav reads a {what} only from a regular file"
    )


def _require_size(size: int, limit: int, name: str, what: str) -> None:
    if size > limit:
        raise SceneError(name, f"file of {size} bytes exceeds the limit of {limit} bytes "
                               f"for a {what}")


def _read_at_most(fd: int, size: int, limit: int, name: str, what: str) -> bytes:
    """Read to the end of file, refusing more than ``limit`` bytes (the file may grow)."""
    chunks: list[bytes] = []
    total = 0
    want = min(size, limit) + 1  # one more than expected: tells a growing file
    while True:
        chunk = os.read(fd, max(1, min(want, limit + 1 - total)))
        if not chunk:
            break
        chunks.append(chunk)
        total += len(chunk)
        if total > limit:
            raise SceneError(name, f"the file grew beyond the limit of {limit} bytes for a "
                                   f"{what} while it was read")
        want = 1 << 20
    return chunks[0] if len(chunks) == 1 else b"".join(chunks)


def _os_reason(exc: OSError, what: str, missing: str | None) -> str:
    code = exc.errno
    if code == errno.ENOENT:
        return missing or "no such file"
    if code == errno.EISDIR:
        return f"is a directory, not a {what}"
    if code in (errno.EACCES, errno.EPERM):
        return "permission denied"
    if code == errno.ELOOP:
        return "too many levels of symbolic links (a symbolic link loop?)"
    if code == errno.ENAMETOOLONG:
        return "file name too long"
    if code == errno.ENOTDIR:
        return "a component of the path is not a directory"
    if code == errno.ENXIO:
        return f"is a socket or a device without a reader, not a regular file ({what} expected)"
    return f"cannot read ({exc.strerror or exc})"

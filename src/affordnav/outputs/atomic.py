"""Atomic file writing: a reader sees the old file or the complete new one, never a part.

The data goes to a temporary file in the target's directory (so the final rename stays on one
file system), is flushed and fsynced, and then ``os.replace``-d over the target. On any
failure the temporary file is removed and the target is left as it was.
"""

from __future__ import annotations

import contextlib
import os
import stat
import tempfile
from collections.abc import Iterable
from pathlib import Path

from affordnav.errors import OutputError

_DEFAULT_MODE = 0o644


def atomic_write_bytes(
    path: str | os.PathLike[str], data: bytes, *, inputs: Iterable[str | os.PathLike[str]] = ()
) -> Path:
    """Write ``data`` to ``path`` atomically and return the path written.

    ``inputs`` are the files the data was derived from; writing over one of them is refused
    (an OutputError), since a failed run would otherwise destroy its own input.
    """
    target = Path(path)
    refuse_inputs(target, inputs)
    if target.is_symlink():
        target = target.resolve()  # replace the file the link points to, keep the link
    if target.is_dir():
        raise OutputError(str(path), "is a directory")
    directory = target.parent
    if not directory.is_dir():
        if directory.exists():
            raise OutputError(str(path), f"{str(directory)!r} is not a directory")
        raise OutputError(str(path), f"directory {str(directory)!r} does not exist")
    mode = stat.S_IMODE(target.stat().st_mode) if target.exists() else _DEFAULT_MODE
    try:
        fd, tmp_name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=directory)
    except OSError as exc:
        raise OutputError(str(path), f"cannot write here ({exc.strerror or exc})") from None
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.chmod(tmp_name, mode)
        os.replace(tmp_name, target)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp_name)
        if isinstance(exc, OSError):
            raise OutputError(str(path), f"cannot write ({exc.strerror or exc})") from None
        raise
    _fsync_directory(directory)
    return target


def atomic_write_text(
    path: str | os.PathLike[str],
    text: str,
    *,
    encoding: str = "utf-8",
    inputs: Iterable[str | os.PathLike[str]] = (),
) -> Path:
    """Write ``text`` atomically (UTF-8 by default, ``\\n`` line ends kept as they are)."""
    return atomic_write_bytes(path, text.encode(encoding), inputs=inputs)


def refuse_inputs(target: Path, inputs: Iterable[str | os.PathLike[str]]) -> None:
    """An OutputError if ``target`` is (a link to, or another name of) one of ``inputs``."""
    for source in inputs:
        src = Path(source)
        same = False
        if target.exists() and src.exists():
            same = os.path.samefile(target, src)
        else:
            same = os.path.abspath(target) == os.path.abspath(src)
        if same:
            raise OutputError(str(target), "output is the input file; refusing to overwrite it")


def _fsync_directory(directory: Path) -> None:
    """Make the rename itself durable (POSIX); silently skipped where unsupported."""
    if not hasattr(os, "O_DIRECTORY"):
        return
    try:
        fd = os.open(directory, os.O_RDONLY | os.O_DIRECTORY)
    except OSError:
        return
    try:
        with contextlib.suppress(OSError):
            os.fsync(fd)
    finally:
        os.close(fd)

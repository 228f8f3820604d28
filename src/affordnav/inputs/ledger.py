"""The files a command has read, so that none of its outputs replaces one of them.

A scene names further inputs (its ROS map YAML, which names a PGM); a query names a scene.
Rather than have every command list them, each read through :func:`affordnav.inputs.files.
read_input` is entered in the ledger of the running command, and the atomic writer refuses a
target that is (another name of) any file in it. Files are identified by device and inode,
so a hard link or a symbolic link to an input is caught as well as the same path.

The CLI opens one ledger per command (:func:`command_ledger`); library callers may open their
own. Outside a ledger nothing is recorded and writers check only the ``inputs`` they are given.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import dataclass, field


@dataclass
class Ledger:
    """Inputs read so far: ``(st_dev, st_ino)`` → (what it is, the path as it was given)."""

    files: dict[tuple[int, int], tuple[str, str]] = field(default_factory=dict)

    def record(self, status: os.stat_result, path: str | os.PathLike[str], what: str) -> None:
        self.files.setdefault((status.st_dev, status.st_ino), (what, os.fspath(path)))

    def holds(self, path: str | os.PathLike[str]) -> tuple[str, str] | None:
        """``(what, path)`` of the recorded input that ``path`` names (links followed)."""
        try:
            status = os.stat(path)
        except (OSError, ValueError):
            return None
        return self.files.get((status.st_dev, status.st_ino))


_CURRENT: ContextVar[Ledger | None] = ContextVar("affordnav_input_ledger", default=None)


def current() -> Ledger | None:
    """The ledger of the running command, if one is open."""
    return _CURRENT.get()


def record(status: os.stat_result, path: str | os.PathLike[str], what: str) -> None:
    """Enter a file just read (``what``: "scene file", ...) in the running command's ledger
    (no-op outside one)."""
    ledger = _CURRENT.get()
    if ledger is not None:
        ledger.record(status, path, what)


@contextmanager
def command_ledger() -> Iterator[Ledger]:
    """Open a fresh ledger for one command; every input read inside it is recorded."""
    ledger = Ledger()
    token = _CURRENT.set(ledger)
    try:
        yield ledger
    finally:
        _CURRENT.reset(token)

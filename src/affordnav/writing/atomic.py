"""Atomic file writing, the one writer of the package: a reader sees the old file or the
complete new one, never a part, and nothing the command read is ever replaced.

The data goes to a temporary file in the target's directory (so the final rename stays on one
file system), is flushed and fsynced, given the mode a new file would have (``0o666`` less
the umask, or the mode of the file it replaces) and then ``os.replace``-d over the target. On
any failure the temporary file is removed and the target is left as it was.

A target is refused (:class:`OutputError`, exit code 3) when it is

- one of the command's inputs: the ``inputs`` a caller names, every file read in the running
  command's ledger (:mod:`affordnav.inputs.ledger`: the scene, its ROS map YAML and PGM, a
  query file) and affordnav's own data files (the TBox, the shapes, the bundled queries);
- not a regular file: a directory, a device, a FIFO, a socket (``-o /dev/null`` would replace
  the device node with a file) — or a symbolic link, whose target a planted link could
  otherwise make us overwrite; the name of a link can be removed, the file behind it is safe;
- in a directory that does not exist or cannot be written, or a name the system refuses
  (too long, a symbolic link loop on the way).

:func:`write_files` commits several files together: all are written and fsynced first, then
renamed with Ctrl-C and SIGTERM held back, so an interrupted command leaves the old set of
files (or the whole new one), never a mixture.
"""

from __future__ import annotations

import contextlib
import errno
import os
import signal
import stat
import tempfile
from collections.abc import Callable, Iterable, Iterator, Sequence
from pathlib import Path

from affordnav.errors import OutputError
from affordnav.inputs import ledger

PathLike = str | os.PathLike[str]


def atomic_write_bytes(path: PathLike, data: bytes, *, inputs: Iterable[PathLike] = ()) -> Path:
    """Write ``data`` to ``path`` atomically and return the path written.

    ``inputs`` are the files the data was derived from (beyond those in the command's
    ledger); writing over one of them is refused, since a failed run would otherwise destroy
    its own input.
    """
    return write_files([(path, data)], inputs=inputs)[0]


def atomic_write_text(
    path: PathLike,
    text: str,
    *,
    encoding: str = "utf-8",
    inputs: Iterable[PathLike] = (),
) -> Path:
    """Write ``text`` atomically (UTF-8 by default, ``\\n`` line ends kept as they are)."""
    return atomic_write_bytes(path, text.encode(encoding), inputs=inputs)


def write_files(
    files: Sequence[tuple[PathLike, bytes | Callable[[], bytes]]], *,
    inputs: Iterable[PathLike] = (),
) -> list[Path]:
    """Write every ``(path, data)`` atomically, as one commit (module docstring). ``data``
    may be a function giving the bytes: it is called when that file's turn comes, after every
    target was checked, so that only one file's content need be in memory at a time."""
    inputs = list(inputs)
    targets = [check_target(path, inputs=inputs) for path, _ in files]
    if len({os.path.abspath(t) for t in targets}) != len(targets):
        raise OutputError(str(targets[0]), "the same file is named twice among the outputs")
    temporaries: list[tuple[str, Path, str]] = []  # (temporary, target, name as given)
    try:
        for (path, data), target in zip(files, targets, strict=True):
            content = data() if callable(data) else data
            temporaries.append((_write_temporary(target, content, str(path)), target,
                                str(path)))
        with _signals_held():
            while temporaries:
                tmp, target, shown = temporaries[0]
                check_target(target, inputs=inputs)  # again: the world may have changed
                try:
                    os.replace(tmp, target)
                except OSError as exc:
                    raise OutputError(shown, f"cannot write ({_reason(exc)})") from None
                temporaries.pop(0)
    finally:
        for tmp, _target, _shown in temporaries:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
    for directory in {t.parent for t in targets}:
        _fsync_directory(directory)
    return targets


def check_target(path: PathLike, *, inputs: Iterable[PathLike] = ()) -> Path:
    """``path`` as a target the writer accepts; an OutputError saying why not otherwise.

    Commands call it before a long computation, so that a bad ``-o`` is refused at once; the
    writer calls it again just before it writes.
    """
    target = Path(path)
    shown = os.fspath(path)
    if not target.name or shown.endswith(os.sep):
        raise OutputError(shown, "names a directory, not a file")
    refuse_inputs(target, inputs)
    try:
        status = os.lstat(target)
    except FileNotFoundError:
        status = None
    except NotADirectoryError:
        raise OutputError(shown, f"{str(_first_non_directory(target))!r} is not a "
                                 "directory") from None
    except (OSError, ValueError) as exc:
        raise OutputError(shown, f"cannot write here ({_reason(exc)})") from None
    if status is not None:
        mode = status.st_mode
        if stat.S_ISLNK(mode):
            raise OutputError(shown, f"is a symbolic link (to {_link_target(target)}); "
                                     "affordnav does not write through links: remove the link "
                                     "or name the file itself")
        if stat.S_ISDIR(mode):
            raise OutputError(shown, "is a directory")
        if not stat.S_ISREG(mode):
            raise OutputError(shown, f"is {_kind(mode)}, not a regular file; affordnav writes "
                                     "only regular files (-o - writes to standard output)")
    directory = target.parent
    try:
        parent = os.stat(directory)
    except FileNotFoundError:
        raise OutputError(shown, f"directory {str(directory)!r} does not exist") from None
    except (OSError, ValueError) as exc:
        raise OutputError(shown, f"cannot write here ({_reason(exc)})") from None
    if not stat.S_ISDIR(parent.st_mode):
        raise OutputError(shown, f"{str(directory)!r} is not a directory")
    return target


def refuse_inputs(target: Path, inputs: Iterable[PathLike]) -> None:
    """An OutputError if ``target`` is (a link to, or another name of) one of ``inputs``, of
    the files the running command has read, or of affordnav's own data files."""
    shown = str(target)
    for source in inputs:
        if _same_file(target, Path(source)):
            raise OutputError(shown, "output is the input file; refusing to overwrite it")
    current = ledger.current()
    if current is not None:
        entry = current.holds(target)
        if entry is not None:
            what, name = entry
            raise OutputError(shown, f"output is the {what} {name!r} that this command "
                                     "read; refusing to overwrite an input")
    data_dir = _data_directory_of(target)
    if data_dir is not None:
        raise OutputError(shown, f"is inside affordnav's data files ({data_dir}); refusing "
                                 "to overwrite the TBox, the shapes or the bundled queries")


def _first_non_directory(target: Path) -> Path:
    """The first component of ``target``'s directory that exists but is not a directory."""
    for ancestor in reversed(target.parents):
        if ancestor.exists() and not ancestor.is_dir():
            return ancestor
    return target.parent


def _same_file(a: Path, b: Path) -> bool:
    try:
        return os.path.samefile(a, b)
    except (OSError, ValueError):
        return os.path.abspath(a) == os.path.abspath(b)


def _data_directory_of(target: Path) -> Path | None:
    from affordnav import resources

    try:
        where = target.parent.resolve() / target.name
        roots = (resources.ontology_dir().resolve(), (resources.data_root() / "shapes").resolve())
    except (OSError, RuntimeError, FileNotFoundError):
        return None
    for root in roots:
        if where == root or root in where.parents:
            return root
    return None


def _write_temporary(target: Path, data: bytes, shown: str) -> str:
    """A fsynced temporary file beside ``target`` holding ``data``, with the final mode."""
    mode = _mode_for(target)
    try:
        fd, tmp_name = tempfile.mkstemp(prefix=f".{target.name[:200]}.", suffix=".tmp",
                                        dir=target.parent)
    except OSError as exc:
        raise OutputError(shown, f"cannot write here ({_reason(exc)})") from None
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.chmod(tmp_name, mode)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp_name)
        if isinstance(exc, OSError):
            raise OutputError(shown, f"cannot write ({_reason(exc)})") from None
        raise
    return tmp_name


def _mode_for(target: Path) -> int:
    """The mode of the file being replaced, else what ``open()`` would give: 0o666 & ~umask."""
    try:
        return stat.S_IMODE(os.stat(target).st_mode)
    except OSError:
        return 0o666 & ~current_umask()


def current_umask() -> int:
    """The process umask, read without changing it where the system allows (Linux)."""
    try:
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    mask = os.umask(0o022)  # elsewhere: set and restore at once
    os.umask(mask)
    return mask


@contextlib.contextmanager
def _signals_held() -> Iterator[None]:
    """Hold back SIGINT and SIGTERM (delivered on exit) while a set of files is renamed."""
    held = {signal.SIGINT, signal.SIGTERM}
    if not hasattr(signal, "pthread_sigmask"):
        yield
        return
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, held)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


def _kind(mode: int) -> str:
    from affordnav.inputs.files import kind_of

    return kind_of(mode)


def _link_target(path: Path) -> str:
    try:
        return repr(os.readlink(path)[:200])
    except OSError:
        return "?"


def _reason(exc: OSError | ValueError) -> str:
    if isinstance(exc, ValueError):
        return "the name holds a NUL character"
    if exc.errno == errno.ELOOP:
        return "too many levels of symbolic links (a symbolic link loop?)"
    return exc.strerror or str(exc)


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

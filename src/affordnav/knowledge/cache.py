"""The on-disk cache of compiled knowledge bases, keyed by the content hash of their sources.

An entry is only ever found under the digest of exactly the files it was compiled from (the
TBox, the shapes, the bundled queries it names and the compiler's own source), so a stale
entry is never used. Anything wrong with an entry — unreadable, truncated, another format, not
owned by this user — makes it a miss: the caller compiles again and overwrites it. Writing is
atomic (a temporary file in the same directory, then ``os.replace``) and best effort: a
read-only or full disk only costs the speed-up.

Location: ``$AFFORDNAV_CACHE_DIR``, else ``$XDG_CACHE_HOME/affordnav``, else
``~/.cache/affordnav``. ``AFFORDNAV_CACHE_DIR=off`` switches the cache off.
"""

from __future__ import annotations

import contextlib
import os
import pickle
import stat
import tempfile
from pathlib import Path
from typing import Any

#: bump when the layout of a cached entry changes
FORMAT = 3
#: a cache entry larger than this is not read (the bundled TBox compiles to well under 1 MiB)
MAX_ENTRY_BYTES = 64 * 1024 * 1024


def cache_dir() -> Path | None:
    """Where entries live, or None when caching is off."""
    configured = os.environ.get("AFFORDNAV_CACHE_DIR")
    if configured is not None:
        if configured.strip().lower() in ("", "off", "0", "no", "false"):
            return None
        return Path(configured)
    xdg = os.environ.get("XDG_CACHE_HOME")
    base = Path(xdg) if xdg else Path.home() / ".cache"
    return base / "affordnav"


def _trusted(path: Path) -> bool:
    """A regular file of this user's that nobody else can write: safe to unpickle."""
    try:
        st = path.lstat()
    except OSError:
        return False
    if not stat.S_ISREG(st.st_mode) or st.st_size > MAX_ENTRY_BYTES:
        return False
    if hasattr(os, "geteuid") and st.st_uid != os.geteuid():
        return False
    return not st.st_mode & (stat.S_IWGRP | stat.S_IWOTH)


def read(name: str) -> Any | None:
    """The object stored under ``name``, or None on any miss."""
    root = cache_dir()
    if root is None:
        return None
    path = root / name
    if not _trusted(path):
        return None
    try:
        with path.open("rb") as fh:
            entry = pickle.load(fh)
    except Exception:  # a corrupt or foreign entry is a miss, never an error
        return None
    if not isinstance(entry, dict) or entry.get("format") != FORMAT or entry.get("name") != name:
        return None
    return entry.get("value")


def write(name: str, value: Any) -> bool:
    """Store ``value`` under ``name`` atomically; False when it could not be written."""
    root = cache_dir()
    if root is None:
        return False
    tmp: str | None = None
    try:
        root.mkdir(parents=True, exist_ok=True, mode=0o700)
        data = pickle.dumps({"format": FORMAT, "name": name, "value": value},
                            protocol=pickle.HIGHEST_PROTOCOL)
        fd, tmp = tempfile.mkstemp(prefix=f".{name}.", suffix=".tmp", dir=root)
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, root / name)
        tmp = None
        return True
    except (OSError, pickle.PicklingError, TypeError, AttributeError):
        return False
    finally:
        if tmp is not None:
            with contextlib.suppress(OSError):
                os.unlink(tmp)

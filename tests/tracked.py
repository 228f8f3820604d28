"""The repository's files under version control: what tests may depend on.

A user who follows the README writes files of their own (an ``.explained.owl`` beside a scene,
a ``.png``, a converted ``.json``); a test that globbed ``examples/`` would then see them and
fail or change. Tests list example files through :func:`tracked` instead.
"""

from __future__ import annotations

import fnmatch
import functools
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


@functools.cache
def _tracked_names() -> tuple[str, ...] | None:
    """Every tracked path (POSIX, relative to the root), or None outside a git checkout."""
    try:
        out = subprocess.run(
            ["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True, timeout=60,
        ).stdout.decode()
    except (OSError, subprocess.SubprocessError):
        return None
    names = tuple(n for n in out.split("\0") if n)
    return names or None


def tracked(folder: Path, pattern: str = "*", *, recursive: bool = False) -> list[Path]:
    """Files of ``folder`` whose name matches ``pattern`` that git tracks, sorted.

    ``recursive`` looks in subfolders too. Outside a git checkout (an unpacked sdist holds
    only what was shipped) it falls back to the folder's files, outputs of affordnav's own
    naming (``*.explained.owl``) left out.
    """
    folder = folder.resolve()
    names = _tracked_names()
    if names is None:
        found = folder.rglob(pattern) if recursive else folder.glob(pattern)
        return sorted(p for p in found if p.is_file() and ".explained." not in p.name)
    prefix = folder.relative_to(ROOT).as_posix()
    prefix = "" if prefix == "." else prefix + "/"
    out = []
    for name in names:
        if not name.startswith(prefix):
            continue
        rest = name[len(prefix):]
        if ("/" in rest and not recursive) or not fnmatch.fnmatchcase(rest.rsplit("/", 1)[-1],
                                                                       pattern):
            continue
        out.append(ROOT / name)
    return sorted(out)

"""Compile the C engine ``_kernel.c`` into a CPython extension module.

Used twice, with the standard library only: by the build hook (``hatch_build.py``) when a
wheel or an editable install is built, and by :mod:`affordnav.planning.engine` the first
time a source checkout (or an install whose module is missing or stale) plans, into a
per-user cache, so the compile is paid once per machine and source version, never per
command. Without a working C compiler :func:`build` returns an error message and the
planner uses its pure-Python/scipy engine (same results, slower).
"""

from __future__ import annotations

import hashlib
import os
import shlex
import shutil
import subprocess
import sysconfig
import tempfile
from pathlib import Path

SOURCE = Path(__file__).with_name("_kernel.c")
MODULE = "_kernel"
COMPILE_TIMEOUT_S = 300.0
MAX_SOURCE_BYTES = 1 << 20


def source_digest(source: Path = SOURCE) -> str:
    """SHA-256 of the C source; the built module carries it as ``SOURCE_SHA256``."""
    with source.open("rb") as fh:
        data = fh.read(MAX_SOURCE_BYTES + 1)
    if len(data) > MAX_SOURCE_BYTES:
        raise RuntimeError(f"{source} is larger than {MAX_SOURCE_BYTES} bytes")
    return hashlib.sha256(data).hexdigest()


def module_filename() -> str:
    """``_kernel`` plus this interpreter's extension suffix (``.cpython-311-…so``)."""
    suffix = sysconfig.get_config_var("EXT_SUFFIX")
    if not suffix:
        raise RuntimeError("this Python does not report an extension-module suffix")
    return MODULE + str(suffix)


def compile_command(source: Path, output: Path, digest: str) -> list[str]:
    """One compile-and-link call with the compiler that built this interpreter."""
    linker = sysconfig.get_config_var("LDSHARED")
    include = sysconfig.get_paths().get("include")
    if not linker or not include:
        raise RuntimeError("this Python does not report how to build extension modules")
    words = shlex.split(str(linker))
    if os.environ.get("CC"):  # as setuptools does: $CC replaces the compiler driver
        words[:1] = shlex.split(os.environ["CC"])
    if shutil.which(words[0]) is None:
        raise RuntimeError(f"no C compiler: {words[0]!r} not found")
    if not (Path(include) / "Python.h").is_file():
        raise RuntimeError(f"no Python headers in {include}")
    return [
        *words,
        "-O3",
        "-fPIC",
        "-std=c99",
        "-DNDEBUG",
        f'-DAFFORDNAV_KERNEL_SOURCE="{digest}"',
        "-I",
        include,
        str(source),
        "-o",
        str(output),
        "-lm",
    ]


def build(output: Path, source: Path = SOURCE) -> str | None:
    """Compile ``source`` to the extension module ``output``, atomically.

    Returns None on success, else a one-line reason (no compiler, no headers, a compile
    error); never raises for those.
    """
    try:
        digest = source_digest(source)
        output.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp_name = tempfile.mkstemp(
            prefix=f".{MODULE}-", suffix=output.suffix, dir=output.parent
        )
        os.close(fd)
        tmp = Path(tmp_name)
        try:
            cmd = compile_command(source, tmp, digest)
            done = subprocess.run(
                cmd, capture_output=True, text=True, timeout=COMPILE_TIMEOUT_S, check=False
            )
            if done.returncode != 0:
                lines = (done.stderr or done.stdout).strip().splitlines() or ["?"]
                return f"compiling {source.name} failed: {lines[0][:300]}"
            os.chmod(tmp, 0o755)
            os.replace(tmp, output)
        finally:
            tmp.unlink(missing_ok=True)
    except (OSError, RuntimeError, subprocess.SubprocessError) as exc:
        return str(exc).splitlines()[0] if str(exc) else type(exc).__name__
    return None

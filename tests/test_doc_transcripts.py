"""Every ``$ affordnav …`` transcript in docs/ runs, and prints what the docs show.

A transcript is a ``$ command`` line in a code block followed by its output. Each document's
transcripts run in order (later commands read what earlier ones wrote) in a fresh folder that
holds the tracked examples both as ``examples/<name>`` and as ``<name>`` (the docs say "in a
copy of examples/library"). Output lines the docs show must appear in that order among the
lines printed (stdout, then stderr); the docs may leave lines out, and ``...`` stands for any
text. ``mkdir`` is done; lines of other programs (``curl``, ``cat``, ``echo``), the
long-running ``store serve`` and the rest of its code block (which talks to the server) are
not run. A transcript that shows only ``affordnav: …`` error lines must exit with an error
code (2 and up), one that shows other output and no error line with 0 or 1.
"""

from __future__ import annotations

import contextlib
import glob
import io
import os
import re
import shlex
import shutil
from pathlib import Path

import pytest

from affordnav.cli import main
from tracked import ROOT, tracked

DOCS = sorted((ROOT / "docs").glob("*.md"))


def transcripts(text: str) -> list[tuple[int, int, str, list[str]]]:
    """``(block, line number, command, shown output lines)`` of the document's ``$ `` lines;
    ``block`` counts the code blocks (an indented run of lines, blank lines included)."""
    out: list[tuple[int, int, str, list[str]]] = []
    current: list[str] | None = None
    block, in_block = 0, False
    for number, raw in enumerate(text.splitlines(), 1):
        if raw.startswith("    ") and not in_block:
            block, in_block = block + 1, True
        if raw.startswith("    $ "):
            current = []
            out.append((block, number, raw[6:].strip(), current))
        elif current is not None and raw.startswith("    ") and raw.strip():
            current.append(raw[4:].rstrip())
        elif raw.strip():
            current, in_block = None, False
    return out


def _runnable(command: str) -> bool:
    """An affordnav command (not ``store serve``, which runs until Ctrl-C) or a ``mkdir``."""
    try:
        words = shlex.split(command, comments=True)
    except ValueError:  # shell beyond shlex (``$(...)`` with quotes): another program's line
        return False
    return (words[:1] == ["affordnav"] and words[1:3] != ["store", "serve"]) or (
        words[:1] == ["mkdir"])


CASES = [doc for doc in DOCS
         if any(_runnable(c) for _, _, c, _ in transcripts(doc.read_text(encoding="utf-8")))]


def _workspace(base: Path) -> Path:
    for path in tracked(ROOT / "examples", recursive=True):
        rel = path.relative_to(ROOT)
        for target in (base / rel, base / rel.relative_to("examples")):
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(path, target)
    return base


def _matches(shown: str, printed: str) -> bool:
    pattern = ".*".join(re.escape(part) for part in re.split(r"\.\.\.|…", shown))
    return re.fullmatch(pattern, printed.rstrip()) is not None


def _run(argv: list[str]) -> tuple[int, list[str]]:
    stdout, stderr = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
        code = main(argv)
    return code, stdout.getvalue().splitlines() + stderr.getvalue().splitlines()


@pytest.mark.parametrize("doc", CASES, ids=[d.name for d in CASES])
def test_transcripts_print_what_the_docs_show(doc: Path, tmp_path: Path) -> None:
    work = _workspace(tmp_path)
    cwd = os.getcwd()
    os.chdir(work)
    try:
        served = 0  # the block in which ``store serve`` runs: what follows there needs it
        for block, number, command, shown in transcripts(doc.read_text(encoding="utf-8")):
            if "store serve" in command:
                served = block
            if block == served or not _runnable(command):
                continue
            words = shlex.split(command, comments=True)
            if words[0] == "mkdir":
                for folder in words[1:]:
                    if not folder.startswith("-"):
                        Path(folder).mkdir(parents=True, exist_ok=True)
                continue
            argv = [match for w in words[1:]
                    for match in (sorted(glob.glob(w)) if "*" in w else [w])]
            code, printed = _run(argv)
            errors = [line.startswith("affordnav: ") for line in shown
                      if line.strip() not in ("...", "…")]
            if errors and all(errors):  # the docs show an error: the command must fail
                assert code not in (0, 1), f"{doc.name}:{number}: `{command}` exited {code}"
            elif errors and not any(errors):  # output, no error: it ran (1: a scene invalid)
                assert code in (0, 1), f"{doc.name}:{number}: `{command}` exited {code}"
            remaining = iter(printed)
            for line in shown:
                if line.strip() in ("...", "…"):
                    continue
                assert any(_matches(line, p) for p in remaining), (
                    f"{doc.name}:{number}: `{command}` did not print\n  {line}\n"
                    f"it printed:\n  " + "\n  ".join(printed[:40]))
    finally:
        os.chdir(cwd)

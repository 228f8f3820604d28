"""The README's short tour, run as a newcomer runs it: in a fresh copy of the repository, every
command of its code blocks in order, through a shell, with the installed ``affordnav``.

Afterwards the copy's ``git status`` shows nothing but the tour's documented output folder
(``out/``), and the test suite still collects; files a user leaves beside the examples (the
default place of ``--format owl``) change no test (tests read tracked files
only, tests/tracked.py). About 30 s.
"""

from __future__ import annotations

import json
import os
import re
import shlex
import shutil
import signal
import socket
import subprocess
import sys
import urllib.parse
import urllib.request
from pathlib import Path

import pytest

from tracked import ROOT, _tracked_names

README = ROOT / "README.md"
#: where the README says every output of the tour goes
OUTPUT_FOLDER = "out/"
BIN = Path(sys.executable).parent
#: a scene a user made beside the examples, named as a glob of them would match it
USER_SCENE = "scene_t999"


def tour_section(text: str) -> str:
    """The README's "A short tour" section, up to the next heading."""
    match = re.search(r"^## A short tour\n(.*?)(?=^## )", text, re.S | re.M)
    assert match, "README.md has no '## A short tour' section"
    return match.group(1)


def shell_commands(section: str) -> list[str]:
    """The commands of the section's indented code blocks, continuation lines joined."""
    commands: list[str] = []
    pending = ""
    for line in section.splitlines():
        if not line.startswith("    ") or not line.strip():
            assert not pending, f"a continued command ends without its next line: {pending!r}"
            continue
        code = line[4:]
        if code.startswith(" ") and not pending:
            continue  # an indented comment line under a command (as in the README)
        code = pending + code.strip() if pending else code
        if code.rstrip().endswith("\\"):
            pending = code.rstrip()[:-1] + " "
            continue
        pending = ""
        commands.append(code)
    return commands


def python_blocks(section: str) -> list[str]:
    return re.findall(r"```python\n(.*?)```", section, re.S)


def test_tour_has_what_a_newcomer_needs() -> None:
    """The tour's first command makes the output folder; every command runs from the root."""
    commands = shell_commands(tour_section(README.read_text(encoding="utf-8")))
    assert commands[0].startswith(f"mkdir -p {OUTPUT_FOLDER.rstrip('/')}")
    assert any("store serve" in c for c in commands) and len(commands) >= 10
    assert all(c.split()[0] in ("affordnav", "mkdir") for c in commands), commands


def _copy_of_the_repository(dest: Path) -> Path:
    """The tracked files (as they are in the work tree) in a new git repository."""
    names = _tracked_names()
    if names is None:
        pytest.skip("not a git checkout: the tour's git status check needs one")
    for name in names:
        src = ROOT / name
        if not src.is_file():  # deleted in the work tree, not yet committed
            continue
        target = dest / name
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(src, target)
    env = {**os.environ, "GIT_AUTHOR_NAME": "tour", "GIT_AUTHOR_EMAIL": "tour@example.org",
           "GIT_COMMITTER_NAME": "tour", "GIT_COMMITTER_EMAIL": "tour@example.org"}
    for args in (["init", "-q"], ["add", "-A"], ["commit", "-q", "-m", "fresh copy"]):
        subprocess.run(["git", *args], cwd=dest, env=env, check=True, capture_output=True,
                       timeout=120)
    return dest


def _env() -> dict[str, str]:
    return {**os.environ, "PATH": f"{BIN}{os.pathsep}{os.environ.get('PATH', '')}",
            "PYTHONDONTWRITEBYTECODE": "1", "MPLBACKEND": "Agg"}


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _serve(command: str, cwd: Path) -> None:
    """``store serve`` runs until Ctrl-C: start it (on a free port, so that parallel runs do
    not collide on 7878), ask it one SPARQL query over HTTP, then press Ctrl-C."""
    port = _free_port()
    process = subprocess.Popen(
        [*shlex.split(command, comments=True), "--port", str(port)], cwd=cwd, env=_env(),
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
    )
    try:
        assert process.stdout is not None
        url = ""
        for line in process.stdout:  # the server prints its address once it listens
            if "http://" in line:
                url = line[line.index("http://"):].split()[0]
                break
        assert url, process.stderr.read() if process.stderr else command
        count = "SELECT (COUNT(*) AS ?n) { GRAPH ?g { ?s ?p ?o } }"
        query = urllib.parse.urlencode({"query": count})
        request = urllib.request.Request(f"{url}?{query}",
                                         headers={"Accept": "application/sparql-results+json"})
        with urllib.request.urlopen(request, timeout=30) as answer:
            rows = json.load(answer)["results"]["bindings"]
        assert int(rows[0]["n"]["value"]) > 0, "the served store is empty"
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGINT)  # what Ctrl-C in the terminal does
        code = process.wait(timeout=30)
    assert code in (0, 130), f"{command}: exit {code} after Ctrl-C"


def _status(repo: Path) -> list[str]:
    out = subprocess.run(
        ["git", "status", "--porcelain", "--ignored", "--untracked-files=all"], cwd=repo,
        capture_output=True, text=True, check=True, timeout=60,
    ).stdout
    return [line for line in out.splitlines() if line]


def test_readme_tour_in_a_fresh_copy(tmp_path: Path) -> None:
    if not (BIN / "affordnav").exists():
        pytest.skip(f"no affordnav command beside {sys.executable} (install the package)")
    repo = _copy_of_the_repository(tmp_path / "affordnav")
    section = tour_section((repo / "README.md").read_text(encoding="utf-8"))

    for command in shell_commands(section):
        if "store serve" in command:
            _serve(command, repo)
            continue
        run = subprocess.run(["bash", "-o", "pipefail", "-c", command], cwd=repo, env=_env(),
                             capture_output=True, text=True, timeout=300)
        assert run.returncode == 0, f"{command}: exit {run.returncode}\n{run.stderr[-2000:]}"
    for code in python_blocks(section):
        run = subprocess.run([sys.executable, "-c", code], cwd=repo, env=_env(),
                             capture_output=True, text=True, timeout=300)
        assert run.returncode == 0, run.stderr[-2000:]
        printed = [line for line in code.splitlines() if line.startswith("# ")]
        assert run.stdout.splitlines() == [line[2:] for line in printed]

    # nothing modified, nothing new outside the documented output folder
    left = [line for line in _status(repo) if not line[3:].startswith(OUTPUT_FOLDER)]
    assert left == [], f"the tour left files outside {OUTPUT_FOLDER}: {left}"
    assert (repo / OUTPUT_FOLDER / "scene_t000.explained.owl").is_file()

    # a user's files beside the examples (the default places) never reach a test
    # (the default place of --format owl, and scenes of their own named like the examples)
    beside = ("from affordnav.cli import main\n"
              "for scene in ('library/scene_t000.owl', 'joint/scene.owl'):\n"
              "    joint = ['--joint'] if 'joint' in scene else []\n"
              "    assert main(['explain', 'examples/' + scene, *joint, '--format', 'owl']) == 0\n"
              "for suffix in ('.owl', '.json'):\n"
              "    assert main(['convert', 'examples/library/scene_t000.json',\n"
              f"                 'examples/library/{USER_SCENE}' + suffix]) == 0\n")
    subprocess.run([sys.executable, "-c", beside], cwd=repo, env=_env(), check=True,
                   capture_output=True, timeout=300)
    untracked = {Path(line[3:]).name for line in _status(repo)
                 if not line[3:].startswith(OUTPUT_FOLDER)}
    assert {"scene_t000.explained.owl", f"{USER_SCENE}.owl"} <= untracked
    collect = subprocess.run(
        [sys.executable, "-m", "pytest", "--collect-only", "-q", "-p", "no:cacheprovider"],
        cwd=repo, env=_env(), capture_output=True, text=True, timeout=300,
    )
    assert collect.returncode == 0, collect.stdout[-3000:] + collect.stderr[-2000:]
    ids = [line for line in collect.stdout.splitlines() if "::" in line]
    assert len(ids) > 500, collect.stdout[-2000:]
    picked = [i for i in ids if USER_SCENE in i]  # a glob over examples/ would list it
    assert picked == [], f"tests that read a user's untracked files: {picked[:5]}"


def test_no_test_lists_the_examples_folder_itself() -> None:
    """A test that globbed examples/ (or a folder under it) would see a user's files: every
    listing of it goes through tests/tracked.py."""
    listing = re.compile(r"\.(r?glob|iterdir|walk)\(|os\.(listdir|scandir|walk)\(|glob\.glob\(")
    found = []
    for test in sorted((ROOT / "tests").glob("*.py")):
        if test.name == "tracked.py":
            continue
        source = test.read_text(encoding="utf-8")
        names = set(re.findall(r"^([A-Z_][A-Z0-9_]*)\s*[:=].*[\"']examples[\"']", source, re.M))
        pattern = re.compile("|".join([r"[\"']examples[\"']", *map(re.escape, sorted(names))]))
        for number, line in enumerate(source.splitlines(), 1):
            if listing.search(line) and pattern.search(line) and "tracked(" not in line:
                found.append(f"{test.name}:{number}: {line.strip()}")
    assert found == [], "list tracked files with tests/tracked.py:\n" + "\n".join(found)

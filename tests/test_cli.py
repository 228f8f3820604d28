"""The command line: exit codes, one-line errors, documented JSON, atomic outputs."""

from __future__ import annotations

import hashlib
import json
import subprocess
import sys
from pathlib import Path

import pytest

from affordnav.cli import main
from tracked import tracked

ROOT = Path(__file__).resolve().parent.parent
LIBRARY = ROOT / "examples" / "library"
T0 = LIBRARY / "scene_t000.owl"


def _digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def test_validate_examples_exit_0(capsys: pytest.CaptureFixture[str]) -> None:
    files = sorted(str(p) for p in tracked(LIBRARY, "scene_t*.*"))
    assert main(["validate", *files]) == 0
    assert capsys.readouterr().out.count(": valid") == len(files)


def test_validate_unreadable_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    empty = tmp_path / "empty.owl"
    empty.write_bytes(b"")
    assert main(["validate", str(empty)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "empty.owl" in err[0]


def test_validate_unknown_suffix_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    f = tmp_path / "scene.txt"
    f.write_text("x")
    assert main(["validate", str(f)]) == 2
    assert "unknown scene format" in capsys.readouterr().err


def test_validate_invalid_json_scene_exit_1(tmp_path: Path, capsys) -> None:
    doc = json.loads((LIBRARY / "scene_t000.json").read_text())
    doc["objects"][0]["affordances"] = {"openable": False}  # a chair does not afford openable
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(doc))
    assert main(["validate", str(bad)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert err and all(line.startswith("bad.json: ") for line in err)
    assert any("openable" in line for line in err)


def test_info_table(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["info", str(T0)]) == 0
    out = capsys.readouterr().out
    assert "cabinet_1" in out and "openable" in out and "front" in out


def test_convert_round_trip(tmp_path: Path) -> None:
    owl = tmp_path / "s.owl"
    back = tmp_path / "s.json"
    src = LIBRARY / "scene_t001.json"
    before = _digest(src)
    assert main(["convert", str(src), str(owl)]) == 0
    assert main(["convert", str(owl), str(back)]) == 0
    assert back.read_text() == src.read_text()
    assert _digest(src) == before


def test_convert_refuses_output_equal_input(tmp_path: Path, capsys) -> None:
    f = tmp_path / "s.json"
    f.write_bytes((LIBRARY / "scene_t000.json").read_bytes())
    before = _digest(f)
    assert main(["convert", str(f), str(f)]) == 3
    assert "refusing" in capsys.readouterr().err
    assert _digest(f) == before


def test_explain_text(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["explain", str(T0)]) == 0
    out = capsys.readouterr().out
    assert out.splitlines()[0] == (
        "Please open the cabinet in front of me so I can continue to the bookshelf."
    )


def test_explain_json_documented_keys(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["explain", str(T0), "--format", "json", "--top", "3"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert {"scene", "timestep", "baseline_cost", "factors"} <= set(doc)
    assert doc["scene"] == "scene_t000.owl" and doc["timestep"] == 0
    assert doc["baseline_cost"] is None
    assert [f["rank"] for f in doc["factors"]] == [1, 2, 3]
    first = doc["factors"][0]
    for key in ("rank", "object", "type", "affordance", "relation", "hypothetical_cost",
                "utility", "restores_feasibility", "sentence"):
        assert key in first
    assert (first["object"], first["affordance"], first["relation"]) == (
        "cabinet_1", "openable", "front")
    assert first["restores_feasibility"] is True and first["hypothetical_cost"] == 12


def test_explain_owl_writes_beside_input(tmp_path: Path) -> None:
    scene = tmp_path / "scene_t000.owl"
    scene.write_bytes(T0.read_bytes())
    before = _digest(scene)
    assert main(["explain", str(scene), "--format", "owl"]) == 0
    assert (tmp_path / "scene_t000.explained.owl").is_file()
    assert _digest(scene) == before


def test_unknown_profile_is_one_line(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["explain", str(T0), "--profile", "nope"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "nope" in err[0]


def test_python_m_affordnav_runs() -> None:
    done = subprocess.run(
        [sys.executable, "-m", "affordnav", "validate", "-q", str(T0)],
        capture_output=True, text=True, check=False,
    )
    assert done.returncode == 0, done.stderr
    assert "Traceback" not in done.stderr


BAD_SCENES = ROOT / "tests" / "data" / "bad_scenes"


@pytest.mark.parametrize(
    "fixture",
    sorted(p for p in BAD_SCENES.glob("*Shape*.owl")),
    ids=lambda p: p.stem,
)
def test_every_bad_scene_fixture_exits_1_with_one_line_messages(
    fixture: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    before = _digest(fixture)
    assert main(["validate", str(fixture)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert err and all(line.startswith(f"{fixture}: ") for line in err), err
    assert "Traceback" not in "\n".join(err)
    assert _digest(fixture) == before


@pytest.mark.parametrize("fixture", ["AdmittedAffordanceShape.owl", "several_violations.owl"])
def test_validate_engines_print_the_same_lines(
    fixture: str, capsys: pytest.CaptureFixture[str]
) -> None:
    path = str(BAD_SCENES / fixture)
    assert main(["validate", path]) == 1
    shacl = capsys.readouterr().err
    assert main(["validate", "--engine", "native", path]) == 1
    assert capsys.readouterr().err == shacl


def test_option_ranges_are_the_documented_ones() -> None:
    """docs/cli.md's range table says what the code checks (cli/options.py callers)."""
    from affordnav.bench.varied import MAX_SIZE, MIN_SIZE
    from affordnav.cli import bench, explain
    from affordnav.outputs import query_limits

    text = (ROOT / "docs" / "cli.md").read_text(encoding="utf-8")

    def spaced(n: int) -> str:
        return f"{n:_}".replace("_", " ")

    assert f"1 … {explain.MAX_TOP}" in text
    assert f"0 … {explain.MAX_EXACT_LIMIT}" in text and f"2^{explain.MAX_EXACT_LIMIT}" in text
    assert f"1 … {spaced(explain.MAX_SAMPLES)}" in text
    assert explain.MAX_SEED == 2**63 - 1 and "0 … 2^63 − 1" in text
    assert f"1 … {spaced(bench.MAX_SEEDS)}" in text
    assert f"{MIN_SIZE} … {MAX_SIZE}" in text
    assert (f"(0, {spaced(int(query_limits.MAX_SECONDS))}] s / 1 … "
            f"{spaced(query_limits.MAX_ROWS)} / 1 … {spaced(query_limits.MAX_CHARACTERS)}") in text


@pytest.mark.parametrize(("command", "options"), [
    ("query", ["--timeout", "--max-rows", "--max-chars"]),
    ("explain", ["--top", "--lambda", "--exact-limit", "--samples", "--seed"]),
    ("bench", ["--seeds", "--jobs", "--dask"]),
])
def test_help_names_the_limits(command: str, options: list[str],
                               capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        main([command, "--help"])
    out = capsys.readouterr().out
    for option in options:
        assert option in out


def test_an_out_of_range_option_is_refused_before_any_work(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """The range check comes first: no scene is read (a missing one would say so)."""
    assert main(["explain", str(tmp_path / "missing.json"), "--top", "0"]) == 2
    assert capsys.readouterr().err.strip() == "affordnav: --top: must lie in 1..100, got 0"

"""What a newcomer reads in the first hour says the same thing everywhere (issue 14, items 5,
7 and 8): costs, cells and probabilities worded alike, the numbers of ``--uncertain`` labelled
and consistent with its sentence, a usage error for joint-only options without ``--joint``, a
hint where ``--joint`` would help."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from affordnav.cli import main

ROOT = Path(__file__).resolve().parent.parent
LIBRARY = ROOT / "examples" / "library" / "scene_t000.owl"
JOINT = ROOT / "examples" / "joint" / "scene.owl"
UNCERTAIN = ROOT / "examples" / "uncertain"


@pytest.mark.parametrize("option", [["--max-changes", "2"], ["--method", "exhaustive"]])
def test_joint_option_without_joint_is_a_usage_error(
    option: list[str], capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["explain", str(LIBRARY), *option]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.splitlines() == [
        f"affordnav: {option[0]}: applies to a joint explanation only; add --joint"
    ]
    assert main(["explain", str(JOINT), "--joint", *option]) == 0  # with --joint it applies


def test_no_single_change_hints_at_joint(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["explain", str(JOINT)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == "No single change I know of would let me reach the bookshelf."
    assert lines[-1] == (f"hint: a set of changes may give the route back: affordnav explain "
                         f"{JOINT} --joint (docs/joint.md)")
    assert main(["explain", str(LIBRARY)]) == 0  # a single change helps: no hint
    assert "hint:" not in capsys.readouterr().out
    assert main(["explain", str(JOINT), "--format", "json"]) == 0  # JSON stays data
    assert "hint" not in json.loads(capsys.readouterr().out)


def test_no_route_is_worded_alike(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["explain", str(JOINT)]) == 0
    plain = capsys.readouterr().out
    assert main(["explain", str(JOINT), "--joint"]) == 0
    joint = capsys.readouterr().out
    assert "baseline cost: no route" in plain and "cost no route -> 10" in joint
    assert "inf" not in plain + joint


def test_info_names_a_probability_by_its_state(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["info", str(UNCERTAIN / "library_uncertain.owl")]) == 0
    out = capsys.readouterr().out
    assert "closed, P(open) = 0.30" in out  # the cabinet is closed; P(open) = 0.3
    assert "not moved, P(moved) = 0.10" in out
    assert "(p=" not in out
    # cells as (x, y) everywhere in the text, as in the table
    assert "robot at (1, 3) heading east" in out and "task (1, 3) -> (11, 3)" in out
    assert not re.search(r"\[\d+, \d+\]|\(\d+,\d+\)", out)


def test_info_on_an_explained_file_names_the_scene(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "scene_t000.explained.owl"
    assert main(["explain", str(LIBRARY), "--format", "owl", "-o", str(out)]) == 0
    capsys.readouterr()
    assert main(["info", str(LIBRARY)]) == 0
    original = capsys.readouterr().out.splitlines()[0]
    assert main(["info", str(out)]) == 0
    assert capsys.readouterr().out.splitlines()[0] == original == "scene library, timestep 0"


@pytest.mark.parametrize("scene", ["library_uncertain.owl", "corridor.owl"])
def test_uncertain_numbers_match_the_sentence(
    scene: str, capsys: pytest.CaptureFixture[str]
) -> None:
    """Each factor's costs are its representative world's, labelled so, and the saving its
    sentence states is that world's saving; the ranking number is E[U]."""
    path = str(UNCERTAIN / scene)
    assert main(["explain", path, "--uncertain", "--format", "json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    by_change = {(u["object"], u["affordance"]): u for u in doc["uncertainty"]["candidates"]}
    for factor in doc["factors"]:
        world = factor["representative_world"]
        assert factor["hypothetical_cost"] == world["hypothetical_cost"]
        assert factor["utility"] == by_change[(factor["object"], factor["affordance"])][
            "expected_utility"]
        assert 0 < world["probability"] <= 1
        shorter = re.search(r"(\d+) steps? shorter", factor["sentence"])
        if shorter:
            assert world["baseline_cost"] - world["hypothetical_cost"] == int(shorter.group(1))
        else:  # "so I can continue": the route comes back in that world
            assert world["baseline_cost"] is None and world["hypothetical_cost"] is not None
    assert main(["explain", path, "--uncertain", "--top", "1"]) == 0
    text = capsys.readouterr().out
    assert "baseline cost in the most likely world: " in text
    assert re.search(r"1\. \w+ \w+ \(.*\): expected utility [\d.]+\n"
                     r" +in the likeliest world where it helps \(P = [\d.e-]+\): cost ", text)

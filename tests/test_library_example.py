"""The bundled library example, timestep by timestep, against hand-computed oracles.

The map (examples/library/build_library.py): main aisle row 3 from x=1 to the bookshelf at
(11, 3), widened by row 4 for x=1..5; side corridor row 1 joined at x=1 and x=11.
"""

from __future__ import annotations

import importlib.util
import math
import sys
from pathlib import Path

import pytest
from rdflib import Graph
from rdflib.compare import isomorphic

from affordnav.explanation.explainer import explain
from affordnav.explanation.result import Status
from affordnav.validation import load
from tracked import tracked

LIBRARY = Path(__file__).resolve().parent.parent / "examples" / "library"


def _builder():
    spec = importlib.util.spec_from_file_location("build_library", LIBRARY / "build_library.py")
    assert spec and spec.loader
    module = importlib.util.module_from_spec(spec)
    sys.modules["build_library"] = module
    spec.loader.exec_module(module)
    return module


def _catalog(path: Path) -> dict[str, Path]:
    import xml.etree.ElementTree as ET

    entries = ET.parse(path).getroot().iter("{urn:oasis:names:tc:entity:xmlns:xml:catalog}uri")
    return {e.get("name", ""): (path.parent / e.get("uri", "")).resolve() for e in entries}


def test_committed_files_are_the_builder_output(tmp_path: Path) -> None:
    _builder().main(tmp_path)
    produced = sorted(p.name for p in tmp_path.iterdir())
    committed = sorted([*(p.name for p in tracked(LIBRARY, "scene_t*.*")), "catalog-v001.xml"])
    assert produced == committed
    for name in produced:
        if name == "catalog-v001.xml":  # both map the TBox IRIs to the same file
            assert _catalog(tmp_path / name) == _catalog(LIBRARY / name)
        elif name.endswith(".json"):
            assert (tmp_path / name).read_text() == (LIBRARY / name).read_text(), name
        else:
            fresh = Graph().parse(tmp_path / name, format="xml")
            kept = Graph().parse(LIBRARY / name, format="xml")
            assert isomorphic(fresh, kept), name


@pytest.mark.parametrize("suffix", [".owl", ".json"])
def test_t0_open_the_cabinet(suffix: str) -> None:
    result = explain(LIBRARY / f"scene_t000{suffix}")
    assert result.status is Status.BLOCKED_EXPLAINED
    assert math.isinf(result.baseline_cost)
    top = [(f.object_id, f.affordance, f.hypothetical_cost, f.utility) for f in result.factors]
    assert top == [("cabinet_1", "openable", 12.0, 1000.0), ("cabinet_1", "movable", 12.0, 1000.0)]
    assert result.sentence == (
        "Please open the cabinet in front of me so I can continue to the bookshelf."
    )
    by_pair = {(c.object_id, c.affordance): c for c in result.candidates}
    assert by_pair[("cart_1", "movable")].hypothetical_cost == 14.0
    assert by_pair[("chair_1", "movable")].utility == 0.0
    assert set(by_pair) == {
        ("chair_1", "movable"), ("cabinet_1", "movable"), ("cabinet_1", "openable"),
        ("cart_1", "movable"),
    }


def test_t0_paper_profile_needs_both_cabinet_affordances() -> None:
    result = explain(LIBRARY / "scene_t000.owl", profile="paper")
    # Under "all affordances fulfilled" neither cabinet change alone clears it: the cart wins.
    assert [(f.object_id, f.affordance) for f in result.factors] == [("cart_1", "movable")]
    assert result.factors[0].hypothetical_cost == 14.0


def test_t2_the_chair_only_shortens_the_route() -> None:
    result = explain(LIBRARY / "scene_t002.owl")
    assert result.status is Status.ROUTE_IMPROVABLE
    assert result.baseline_cost == 11.0
    assert [(f.object_id, f.affordance, f.utility) for f in result.factors] == [
        ("chair_1", "movable", 2.0)
    ]


def test_t3_the_person_in_the_aisle() -> None:
    result = explain(LIBRARY / "scene_t003.owl")
    assert result.baseline_cost == 18.0
    # Person aside: 11 (saves 7). Cart moved: the side corridor, 15 (saves 3). Chair: 16 (2).
    assert [(f.object_id, f.affordance, f.utility) for f in result.factors] == [
        ("person_1", "can_step_aside", 7.0),
        ("cart_1", "movable", 3.0),
    ]
    chair = next(c for c in result.candidates if c.object_id == "chair_1")
    assert chair.utility == 2.0


def test_t4_route_clear() -> None:
    result = explain(LIBRARY / "scene_t004.owl")
    assert result.status is Status.ROUTE_CLEAR
    assert result.factors == ()
    assert result.sentence == "My route to the bookshelf is clear."


def test_every_timestep_valid_and_owl_equals_json() -> None:
    for owl in tracked(LIBRARY, "scene_t*.owl"):
        assert load.load(owl) == load.load(owl.with_suffix(".json"))

"""The Python API's entry points refuse a bad argument with one ArgumentError naming the
parameter and the reason, before any work: not a TypeError from deep inside (``top_k="2"``),
not a silently accepted value (``max_changes=2.5``), not a check left to the end of the run
(``method="bad"`` after SHACL, rules and planning, and not at all without candidates)."""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

import affordnav
from affordnav.errors import AffordnavError, ArgumentError, UsageError
from affordnav.explanation.joint import explain_joint
from affordnav.explanation.stream import Explainer
from affordnav.explanation.uncertainty import explain_uncertain
from affordnav.outputs.query import run_query
from affordnav.outputs.query_limits import QueryLimits

ROOT = Path(__file__).resolve().parent.parent
SCENE = affordnav.load_scene(ROOT / "examples" / "library" / "scene_t000.owl")
CLEAR = SCENE.with_state("cabinet_1", "openable", True).with_state("chair_1", "movable", True) \
    .with_state("cart_1", "movable", True).with_state("cabinet_1", "movable", True)

ENTRY: dict[str, Callable[..., Any]] = {
    "explain": affordnav.explain,
    "explain_joint": explain_joint,
    "explain_uncertain": explain_uncertain,
    "Explainer": Explainer,
}

#: (entry points, keyword, value, message); every entry point shares the first block
CASES: list[tuple[tuple[str, ...], str, object, str]] = [
    *[(tuple(e for e in ENTRY if e != "explain_joint"), kw, value, message)
      for kw, value, message in [
          ("top_k", 0, "top_k: must be at least 1, got 0"),
          ("top_k", -1, "top_k: must be at least 1, got -1"),
          ("top_k", "2", "top_k: expected an integer, got '2' (str)"),
          ("top_k", 1.5, "top_k: expected an integer, got 1.5"),
          ("top_k", None, "top_k: expected an integer, got None (NoneType)"),
          ("lam", math.nan, "lam: must be a finite number in (0, inf), got nan"),
          ("lam", -1, "lam: must be a finite number in (0, inf), got -1.0"),
          ("lam", "1", "lam: expected a number, got '1' (str)"),
          ("beta", math.nan, "beta: must be a finite number in [0, inf), got nan"),
          ("beta", "x", "beta: expected a number, got 'x' (str)"),
          ("ranking", "bad", "ranking: must be 'utility', 'effort' or 'lexicographic', "
                             "got 'bad' (str)"),
      ]],
    *[(tuple(ENTRY), kw, value, message) for kw, value, message in [
        ("connectivity", 6, "connectivity: must be 4 or 8, got 6"),
        ("connectivity", "4", "connectivity: must be 4 or 8, got '4' (str)"),
    ]],
    (("explain",), "method", "bad", "method: must be 'fast' or 'brute', got 'bad' (str)"),
    (("explain", "explain_joint"), "reasoner", "hermit",
     "reasoner: must be 'native' or 'pellet', got 'hermit' (str)"),
    (("explain_joint",), "max_changes", 0, "max_changes: must be at least 1, got 0"),
    (("explain_joint",), "max_changes", "2", "max_changes: expected an integer, got '2' (str)"),
    (("explain_joint",), "max_changes", 2.5, "max_changes: expected an integer, got 2.5"),
    (("explain_joint",), "method", "bad",
     "method: must be 'auto', 'layered' or 'exhaustive', got 'bad' (str)"),
    (("explain_uncertain",), "exact_limit", -1, "exact_limit: must lie in 0..16, got -1"),
    (("explain_uncertain",), "samples", 0, "samples: must lie in 1..100000, got 0"),
    (("explain_uncertain",), "seed", -1, "seed: must be at least 0, got -1"),
    (("explain_uncertain",), "seed", "x", "seed: expected an integer, got 'x' (str)"),
    (("explain_uncertain",), "epsilon", 0.0, "epsilon: must be a finite number in (0, 1), "
                                             "got 0.0"),
    (("explain_uncertain",), "delta", 1.0, "delta: must be a finite number in (0, 1), got 1.0"),
]


@pytest.mark.parametrize(
    ("entry", "keyword", "value", "message"),
    [(e, kw, v, m) for entries, kw, v, m in CASES for e in entries],
    ids=lambda x: x if isinstance(x, str) and len(x) < 20 else repr(x)[:20],
)
def test_a_bad_argument_is_one_line_naming_the_parameter(
    entry: str, keyword: str, value: object, message: str
) -> None:
    with pytest.raises(ArgumentError) as caught:
        ENTRY[entry](SCENE, **{keyword: value})
    assert str(caught.value) == message
    assert isinstance(caught.value, ValueError) and caught.value.exit_code == 2


def test_an_unknown_method_is_refused_even_when_there_is_nothing_to_evaluate() -> None:
    """With no candidate, ``method="bad"`` used to pass unnoticed."""
    assert affordnav.explain(CLEAR).candidates == ()
    with pytest.raises(ArgumentError, match="^method: "):
        affordnav.explain(CLEAR, method="bad")  # type: ignore[arg-type]


def test_good_arguments_of_other_numeric_types_are_taken() -> None:
    """numpy integers and floats are numbers, as the scene model takes them."""
    import numpy as np

    result = affordnav.explain(SCENE, top_k=np.int64(1), lam=np.float64(500.0), beta=np.int32(2))
    assert len(result.factors) == 1 and result.factors[0].utility == 500.0


def test_argument_errors_are_affordnav_errors() -> None:
    assert issubclass(ArgumentError, AffordnavError)
    assert issubclass(ArgumentError, UsageError)


# -- what a call is given to work on: scenes, paths, knowledge bases, changes ---------------

LIBRARY = ROOT / "examples" / "library" / "scene_t000.owl"
NOT_A_PATH = "expected the path of a scene file (str or pathlib.Path)"
REL = "examples/library/scene_t000.owl"  # as a string (its repr is short enough to quote)


@pytest.mark.parametrize(("call", "message"), [
    (lambda: affordnav.load_scene(None), f"path: {NOT_A_PATH}, got None (NoneType)"),
    (lambda: affordnav.load_scene(SCENE),
     f"path: {NOT_A_PATH}, got a Scene; it is loaded already"),
    (lambda: affordnav.load_scene(REL.encode()), f"path: {NOT_A_PATH}, got b'{REL}' (bytes)"),
    (lambda: affordnav.load_scene(""), "path: is an empty path; name a file"),
    (lambda: affordnav.load_scene(LIBRARY, validate=False, kb="ontology/affordnav.owl"),
     "kb: expected a KnowledgeBase (affordnav.load_knowledge(path) reads a TBox), got "
     "'ontology/affordnav.owl' (str)"),
    (lambda: affordnav.validate(123),
     "data: expected the path of a scene file, an rdflib Graph or a pyoxigraph Store, got 123"),
    (lambda: affordnav.validate(SCENE),
     "data: expected the path of a scene file, an rdflib Graph or a pyoxigraph Store, got a "
     "Scene; affordnav.validation.load.check(scene, name) validates one"),
    (lambda: affordnav.validate(LIBRARY, engine="hermit"),
     "engine: must be 'native', 'pyshacl' or 'shacl', got 'hermit' (str)"),
    (lambda: affordnav.save_scene(SCENE, None), f"path: {NOT_A_PATH}, got None (NoneType)"),
    (lambda: affordnav.save_scene(SCENE, "x.owl", kb="ontology/affordnav.owl"),
     "kb: expected a KnowledgeBase (affordnav.load_knowledge(path) reads a TBox), got "
     "'ontology/affordnav.owl' (str)"),
    (lambda: affordnav.save_scene(REL, "x.json"),
     f"scene: expected a Scene (affordnav.load_scene reads one), got '{REL}' (str)"),
    (lambda: affordnav.explain(None),
     "scene: expected a Scene, a loaded SceneInput or the path of a scene file (str or "
     "pathlib.Path), got None (NoneType)"),
    (lambda: affordnav.explain({}),
     "scene: expected a Scene, a loaded SceneInput or the path of a scene file (str or "
     "pathlib.Path), got {} (dict)"),
    (lambda: affordnav.explain(SCENE, kb="ontology/affordnav.owl"),
     "kb: expected a KnowledgeBase (affordnav.load_knowledge(path) reads a TBox), got "
     "'ontology/affordnav.owl' (str)"),
    (lambda: explain_joint(None),
     "scene: expected a Scene, a loaded SceneInput or the path of a scene file (str or "
     "pathlib.Path), got None (NoneType)"),
    (lambda: explain_uncertain(123),
     "scene: expected a Scene or the path of a scene file (str or pathlib.Path), got 123"),
    (lambda: Explainer(REL),
     f"scene: expected a Scene (affordnav.load_scene reads one), got '{REL}' (str)"),
    (lambda: affordnav.load_knowledge(123),
     "tbox: expected the path of a TBox file (str or pathlib.Path), got 123"),
    (lambda: affordnav.load_knowledge(shapes=b"shapes.ttl"),
     "shapes: expected the path of a shapes file (str or pathlib.Path), got b'shapes.ttl' "
     "(bytes)"),
    (lambda: run_query(None, "all-factors"), "scene: expected the path of a scene file or an "
     "rdflib Graph (str or pathlib.Path), got None (NoneType)"),
    (lambda: run_query(LIBRARY, None),
     "query: expected a .rq path or the name of a bundled query, got None (NoneType)"),
    (lambda: run_query(LIBRARY, "objects-and-states", ["cabinet_1"]),
     "bindings: expected a mapping of variable names to values, got ['cabinet_1'] (list)"),
    (lambda: run_query(LIBRARY, "objects-and-states", limits=30),
     "limits: expected a QueryLimits, got 30"),
], ids=lambda x: None)
def test_what_a_call_works_on_is_checked_first(call: Callable[[], object], message: str) -> None:
    with pytest.raises(ArgumentError) as caught:
        call()
    assert str(caught.value) == message


@pytest.mark.parametrize(("bindings", "message"), [
    ({"objectId": None}, "bindings: ?objectId: expected a str, int, float, bool, rdflib URIRef "
                         "or Literal, got NoneType None"),
    ({"objectId": [1, 2]}, "bindings: ?objectId: expected a str, int, float, bool, rdflib "
                           "URIRef or Literal, got list [1, 2]"),
    ({"objectId": b"cabinet_1"}, "bindings: ?objectId: expected a str, int, float, bool, "
                                 "rdflib URIRef or Literal, got bytes b'cabinet_1'"),
    ({"objectId": math.inf}, "bindings: ?objectId: inf is not a finite number"),
    ({1: "cabinet_1"}, "bindings: each key must be a variable name such as 'objectId', got 1"),
    ({"?": "cabinet_1"}, "bindings: each key must be a variable name such as 'objectId', "
                         "got '?'"),
    ({"object id": "cabinet_1"}, "bindings: each key must be a variable name such as "
                                 "'objectId', got 'object id'"),
    ({"?a-b": "cabinet_1"}, "bindings: each key must be a variable name such as 'objectId', "
                            "got '?a-b'"),
], ids=lambda x: None)
def test_a_binding_no_values_block_can_hold_is_named(bindings: dict[Any, Any],
                                                     message: str) -> None:
    """None, bytes and lists became literals that matched nothing (an empty answer), an int
    key was a TypeError (exit 70), a non-finite float was blamed on '--bind'; a key that is no
    SPARQL variable name ('object id') was a plain UsageError ('no variable ?object id'), where
    docs/api.md promises an ArgumentError naming bindings."""
    for limits in (None, QueryLimits()):
        with pytest.raises(ArgumentError) as caught:
            run_query(LIBRARY, "factors-about-object", bindings, limits=limits)
        assert str(caught.value) == message


def test_a_blank_node_or_a_variable_is_no_binding() -> None:
    """Both are strings to Python (rdflib terms subclass str): they were taken as literals."""
    from rdflib import BNode, Variable

    for value in (BNode("b0"), Variable("x")):
        with pytest.raises(ArgumentError, match=r"^bindings: \?objectId: expected a str, .*, "
                                                f"got {type(value).__name__} "):
            run_query(LIBRARY, "factors-about-object", {"objectId": value})


def test_a_parameter_left_unbound_is_worded_for_the_caller(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    """The API's error told a Python caller to 'give --bind objectId=VALUE'; the command line
    still says so, from ``affordnav query`` and ``affordnav store query`` alike."""
    from affordnav.cli import main
    from affordnav.outputs import store

    needs = ("factors-about-object.rq: needs ?objectId (the object's id as a string, e.g. "
             "cabinet_1): ")
    for limits in (None, QueryLimits()):
        with pytest.raises(UsageError) as caught:
            run_query(LIBRARY, "factors-about-object", limits=limits)
        assert str(caught.value) == needs + "pass bindings={'objectId': VALUE}"
    explained, path = tmp_path / "t000.explained.owl", tmp_path / "s.store"
    assert main(["explain", str(LIBRARY), "--format", "owl", "-o", str(explained)]) == 0
    store.add(path, [explained])
    capsys.readouterr()
    with pytest.raises(UsageError) as caught:
        store.query(path, "factors-about-object", limits=QueryLimits())
    assert str(caught.value) == needs + "pass bindings={'objectId': VALUE}"
    for argv in (["query", str(LIBRARY), "factors-about-object"],
                 ["store", "query", str(path), "factors-about-object"]):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert err == f"affordnav: {needs}give --bind objectId=VALUE\n", argv


def test_explain_series_names_the_item_that_is_no_scene() -> None:
    from affordnav.explanation.stream import explain_series

    with pytest.raises(ArgumentError) as caught:
        list(explain_series([SCENE, REL]))
    assert str(caught.value) == (
        f"scenes[1]: expected a Scene or a (source, Scene) pair, got '{REL}' (str)")


@pytest.mark.parametrize("scenes", ["examples/series", Path("examples/series"), 42])
def test_explain_series_names_scenes_that_are_no_sequence(scenes: object) -> None:
    """A folder's path was iterated character by character ("scenes[0]: … got 'e'"), a number
    was a bare TypeError."""
    from affordnav.explanation.stream import explain_series

    with pytest.raises(ArgumentError, match=r"^scenes: expected scenes or \(source, Scene\) "
                                            r"pairs, got .*; load the files first"):
        list(explain_series(scenes))  # type: ignore[arg-type]


def test_explain_timeline_names_the_input_that_is_no_timed_scene() -> None:
    """A plain Scene among the inputs was an AttributeError ('Scene' has no 'scene')."""
    from affordnav.explanation.timeline import explain_timeline

    with pytest.raises(ArgumentError) as caught:
        list(explain_timeline([SCENE]))
    assert str(caught.value).startswith("inputs[0]: expected a timed scene (time_ns, seconds, "
                                        "scene: affordnav.rosbag.scenes.TimedScene), got ")
    with pytest.raises(ArgumentError, match="^inputs: expected timed scenes"):
        list(explain_timeline(7))  # type: ignore[arg-type]


def test_an_update_names_what_is_no_change() -> None:
    from affordnav.explanation.stream import SetState

    ex = Explainer(SCENE)
    with pytest.raises(ArgumentError) as caught:
        ex.update(SetState("cabinet_1", "openable", True))  # type: ignore[arg-type]
    assert str(caught.value) == (
        "changes: expected a Scene or a list of scene changes, got a SetState; put one change "
        "in a list")
    with pytest.raises(ArgumentError) as caught:
        ex.update([SetState("cabinet_1", "openable", True), "open it"])  # type: ignore[list-item]
    assert str(caught.value) == "changes[1]: not a scene change: 'open it' (str)"
    assert ex.scene == SCENE


# -- names of things that do not exist ----------------------------------------------------

KB = affordnav.load_knowledge()


@pytest.mark.parametrize(("call", "message"), [
    (lambda: affordnav.explain(SCENE, profile="papr"),
     "profile: unknown cost profile 'papr' (known: affordnav, paper)"),
    (lambda: explain_joint(SCENE, profile="papr"),
     "profile: unknown cost profile 'papr' (known: affordnav, paper)"),
    (lambda: explain_uncertain(SCENE, profile="papr"),
     "profile: unknown cost profile 'papr' (known: affordnav, paper)"),
    (lambda: Explainer(SCENE, profile="papr"),
     "profile: unknown cost profile 'papr' (known: affordnav, paper)"),
    (lambda: KB.profile("papr"), "profile: unknown cost profile 'papr' (known: affordnav, paper)"),
    (lambda: KB.profile("paper").cell_cost("sofa", False),
     "type_name: cost profile 'paper' has no cost rule for object type 'sofa' (types: cabinet, "
     "cart, chair, door, person)"),
    (lambda: KB.vocabulary.effort("sofa", "movable"),
     "type_name: unknown object type 'sofa' (known: cabinet, cart, chair, door, person)"),
    (lambda: KB.vocabulary.effort("chair", "openable"),
     "affordance: object type 'chair' does not admit affordance 'openable' (it admits: "
     "movable)"),
    (lambda: SCENE.object("chair_9"), "object_id: no object 'chair_9' in scene 'library'"),
    (lambda: SCENE.with_state("chair_9", "movable", True),
     "object_id: no object 'chair_9' in scene 'library'"),
    (lambda: SCENE.without_object("chair_9"), "object_id: no object 'chair_9' in scene 'library'"),
    (lambda: SCENE.move_object("chair_9", [(1, 1)]),
     "object_id: no object 'chair_9' in scene 'library'"),
    (lambda: SCENE.with_state("chair_1", "openable", True),
     "affordance: chair_1 has no affordance 'openable' (it has: movable)"),
], ids=lambda x: None)
def test_a_name_that_does_not_exist_is_one_line_naming_it(
    call: Callable[[], object], message: str
) -> None:
    """An ArgumentError that is still the KeyError these lookups raised, without KeyError's
    quotes round the message."""
    with pytest.raises(ArgumentError) as caught:
        call()
    assert str(caught.value) == message and isinstance(caught.value, KeyError)


def test_a_change_naming_a_missing_object_names_the_change() -> None:
    from affordnav.explanation.stream import RemoveObject, SetState

    ex = Explainer(SCENE)
    with pytest.raises(ArgumentError) as caught:
        ex.update([RemoveObject("chair_1"), SetState("chair_1", "movable", True)])
    assert str(caught.value) == "changes[1]: no object 'chair_1' in scene 'library'"
    assert ex.scene == SCENE


def test_an_unknown_profile_on_the_command_line_names_the_option(
    capsys: pytest.CaptureFixture[str],
) -> None:
    from affordnav.cli import main

    assert main(["explain", str(LIBRARY), "--profile", "papr"]) == 2
    assert capsys.readouterr().err == (
        "affordnav: --profile: unknown cost profile 'papr' (known: affordnav, paper)\n")


# -- the write-back -----------------------------------------------------------------------


def test_the_write_back_names_a_swapped_or_foreign_argument(tmp_path: Path) -> None:
    """Swapped arguments and a path for the scene gave AttributeErrors ('Scene' object has no
    attribute 'scene_name'); an explanation of another timestep a bare ValueError."""
    from affordnav.outputs.writeback import write_explained

    result = affordnav.explain(SCENE)
    out = tmp_path / "t0.explained.owl"
    for args, message in [
        ((result, SCENE, out), "scene: expected a Scene (affordnav.load_scene reads one), got "
                               "an Explanation"),
        ((SCENE, SCENE, out), "explanation: expected an Explanation, got a Scene"),
        ((REL, result, out), f"scene: expected a Scene (affordnav.load_scene reads one), got "
                             f"'{REL}' (str)"),
        ((SCENE.step(), result, out), "explanation: the explanation of 'library' t=0 does not "
                                      "belong to scene 'library' t=1"),
        ((SCENE, result, 7), "out_path: expected the path of the file to write (str or "
                             "pathlib.Path), got 7"),
    ]:
        with pytest.raises(ArgumentError) as caught:
            write_explained(*args)  # type: ignore[arg-type]
        assert str(caught.value) == message
    assert not out.exists()
    assert write_explained(SCENE, result, str(out)) == out


def test_explain_rosbag_names_a_bag_or_read_options_of_the_wrong_kind() -> None:
    """explain_rosbag(None) was a TypeError, explain_rosbag(bag, "topics.yaml") an
    AttributeError ('str' object has no attribute 'name')."""
    from affordnav.explanation.timeline import explain_rosbag

    bag = ROOT / "examples" / "rosbag" / "library_run"
    with pytest.raises(ArgumentError) as caught:
        explain_rosbag(None)  # type: ignore[arg-type]
    assert str(caught.value) == ("bag: expected the path of a rosbag2 folder or of its "
                                 ".mcap/.db3 file (str or pathlib.Path), got None (NoneType)")
    with pytest.raises(ArgumentError) as caught:
        explain_rosbag(bag, "examples/rosbag/topics.yaml")  # type: ignore[arg-type]
    assert str(caught.value) == (
        "read: expected an affordnav.rosbag.scenes.ReadOptions (topics, every, ...), got "
        "'examples/rosbag/topics.yaml' (str)")


def test_the_store_api_names_its_parameters_not_the_commands_options(tmp_path: Path) -> None:
    """store.serve(path, port=0) said '--port: ...', timeout_s=0 '--timeout: ...' and a bad
    IRI among endpoint_text's bindings '--bind-iri: ...' (the command line still says so:
    tests/test_store.py)."""
    from rdflib import URIRef

    from affordnav.outputs import store

    missing = tmp_path / "none"
    for kwargs, message in [({"port": 0}, "port: 0 is not a port number (1-65535)"),
                            ({"timeout_s": 0}, "timeout_s: must be at least 1 second")]:
        with pytest.raises(ArgumentError) as caught:
            store.serve(missing, **kwargs)  # type: ignore[arg-type]
        assert str(caught.value) == message
    with pytest.raises(ArgumentError, match="^bindings: "):
        store.values_clause({"objectId": URIRef("not an iri")})
    assert not missing.exists()


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"every": math.nan}, "every: must be a finite number in (0, inf), got nan"),
    ({"every": "2"}, "every: expected a number, got '2' (str)"),
    ({"lethal": 0}, "lethal: must lie in 1..100, got 0"),
    ({"lethal": 99.5}, "lethal: expected an integer, got 99.5"),
    ({"costmap_scale": -1.0}, "costmap_scale: must be a finite number in [0, 1e+06], got -1.0"),
    ({"costmap_scale": 1e308},
     "costmap_scale: must be a finite number in [0, 1e+06], got 1e+308"),
    ({"topics": "examples/rosbag/topics.yaml"},
     "topics: expected a Topics, got 'examples/rosbag/topics.yaml' (str)"),
], ids=lambda x: None)
def test_read_options_refuse_what_explain_rosbag_cannot_use(kwargs: dict[str, object],
                                                            message: str) -> None:
    """every='2' or lethal=99.5 were TypeErrors or taken; NaN and the ranges bare
    ValueErrors."""
    from affordnav.rosbag.scenes import ReadOptions

    with pytest.raises(ArgumentError) as caught:
        ReadOptions(**kwargs)  # type: ignore[arg-type]
    assert str(caught.value) == message


def test_every_error_class_the_api_page_names_is_exported() -> None:
    """docs/api.md said load_knowledge raises 'TBoxError (or ShapesError)', but
    affordnav.ShapesError did not exist (an AttributeError in the except clause)."""
    import re

    page = (ROOT / "docs" / "api.md").read_text(encoding="utf-8")
    intro = page.split("\n\n", 2)[1]
    named = set(re.findall(r"`(\w+(?:Error|Failed))`", intro))
    assert {"ShapesError", "ArgumentError", "TBoxError"} <= named
    for name in named:
        assert name in affordnav.__all__ and issubclass(getattr(affordnav, name), AffordnavError)


def test_render_names_a_swapped_argument_a_format_and_a_suffix(tmp_path: Path) -> None:
    """render_bytes(result, scene) was an AttributeError ('Explanation' object has no
    attribute 'map'), render_bytes(..., 'gif') wrote a GIF the docs do not promise, and
    render(..., 'x.gif') a bare ValueError (the command line says '-o: ...': test_bad_inputs)."""
    from affordnav.outputs.render import render, render_bytes

    result = affordnav.explain(SCENE)
    for call, message in [
        (lambda: render_bytes(result, SCENE),  # type: ignore[arg-type]
         "scene: expected a Scene (affordnav.load_scene reads one), got an Explanation"),
        (lambda: render_bytes(SCENE, SCENE),  # type: ignore[arg-type]
         "explanation: expected an Explanation or a JointExplanation, got a Scene"),
        (lambda: render_bytes(SCENE, result, "gif"),
         "fmt: must be 'png', 'svg', 'pdf' or 'jpeg', got 'gif' (str)"),
        (lambda: render(SCENE, result, tmp_path / "x.gif"),
         "out_path: a picture is written as .png, .svg, .pdf, .jpg, .jpeg; '.gif' is none of "
         "them"),
        # another timestep's explanation: drawn over this scene without a word before, while
        # the write-back refused it
        (lambda: render(SCENE.step(), result, tmp_path / "x.png"),
         "explanation: the explanation of 'library' t=0 does not belong to scene 'library' t=1"),
    ]:
        with pytest.raises(ArgumentError) as caught:
            call()
        assert str(caught.value) == message
    assert not (tmp_path / "x.gif").exists() and not (tmp_path / "x.png").exists()


def test_an_unknown_benchmark_profile_is_one_unknown_name_line() -> None:
    """bench.profiles.get_profile('papr') raised a KeyError, printed with quotes round it."""
    from affordnav.bench.profiles import get_profile

    with pytest.raises(ArgumentError) as caught:
        get_profile("papr")
    assert str(caught.value).startswith("profile: unknown benchmark profile 'papr' (known: "
                                        "paper, affordnav, ")
    assert isinstance(caught.value, KeyError)

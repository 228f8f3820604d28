"""Expected-utility explanations over uncertain affordance states."""

from __future__ import annotations

import importlib.util
import itertools
import json
import math
from dataclasses import replace
from pathlib import Path
from types import ModuleType

import pytest

from affordnav.cli import main
from affordnav.explanation.explainer import explain, reason, resolve_profile
from affordnav.explanation.result import Candidate
from affordnav.explanation.uncertainty import (
    explain_uncertain,
    hedged,
    hoeffding_epsilon,
    hoeffding_samples,
    likelihood_word,
    uncertain_states,
    world_scene,
)
from affordnav.scene.model import Scene
from affordnav.scene.relations import Relation
from affordnav.validation import load

ROOT = Path(__file__).resolve().parents[1]


def _module(path: Path) -> ModuleType:
    spec = importlib.util.spec_from_file_location(path.stem, path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


LIBRARY: list[Scene] = _module(ROOT / "examples" / "library" / "build_library.py").timesteps()
EFFORT: list[Scene] = _module(ROOT / "examples" / "effort" / "build_effort.py").scenes()
UNCERTAIN = _module(ROOT / "examples" / "uncertain" / "build_uncertain.py")


def _certain_probabilities(scene: Scene) -> Scene:
    """Every state given the probability 0 or 1 that matches its boolean."""
    objects = tuple(
        replace(o, probabilities={a: float(s) for a, s in o.affordances.items()})
        for o in scene.objects
    )
    return replace(scene, objects=objects)


@pytest.mark.parametrize("scene", LIBRARY + EFFORT, ids=lambda s: f"{s.name}{s.timestep}")
def test_probabilities_in_0_1_give_the_deterministic_explanation(scene: Scene) -> None:
    certain = _certain_probabilities(scene)
    result = explain_uncertain(certain, validate=False)
    assert result.method == "exact" and result.worlds == 1
    assert result.explanation == explain(scene, validate=False)
    for mode in ("effort", "lexicographic"):
        assert explain_uncertain(certain, ranking=mode, beta=3.0, validate=False).explanation \
            == explain(scene, ranking=mode, beta=3.0, validate=False)


def _oracle(scene: Scene) -> tuple[dict[tuple[str, str], float], float]:
    """E[U] and P(no route) by explaining every world from scratch (ontology included)."""
    probs = uncertain_states(scene)
    keys = list(probs)
    eu: dict[tuple[str, str], float] = {}
    blocked = 0.0
    for values in itertools.product((False, True), repeat=len(keys)):
        p = math.prod(probs[k] if v else 1 - probs[k] for k, v in zip(keys, values, strict=True))
        world = world_scene(scene, dict(zip(keys, values, strict=True)))
        result = explain(world, validate=False, top_k=50)
        blocked += p if math.isinf(result.baseline_cost) else 0.0
        for c in result.candidates:
            eu[(c.object_id, c.affordance)] = eu.get((c.object_id, c.affordance), 0.0) \
                + p * c.utility
    return eu, blocked


def _three_states() -> Scene:
    scene = UNCERTAIN.library_uncertain()
    chair = scene.object("chair_1")
    return scene.replace_object(replace(chair, probabilities={"movable": 0.4}))


@pytest.mark.parametrize("build", [UNCERTAIN.library_uncertain, _three_states])
def test_exact_expected_utility_matches_explaining_every_world(build) -> None:  # type: ignore[no-untyped-def]
    scene = build()
    result = explain_uncertain(scene, validate=False)
    assert result.method == "exact"
    eu, blocked = _oracle(scene)
    got = {(u.candidate.object_id, u.candidate.affordance): u.expected_utility
           for u in result.candidates}
    assert got.keys() >= eu.keys()
    for key, value in got.items():
        assert value == pytest.approx(eu.get(key, 0.0), abs=1e-9)
    assert result.p_blocked == pytest.approx(blocked)


def test_library_uncertain_by_hand() -> None:
    result = explain_uncertain(UNCERTAIN.library_uncertain())
    eu = {(u.candidate.object_id, u.candidate.affordance): u for u in result.candidates}
    # blocked iff the cabinet is closed (0.7) and the cart not moved (0.9)
    assert result.p_blocked == pytest.approx(0.63)
    # opening the cabinet: restores when blocked (0.63 · Λ), saves 2 steps when only the
    # cart was moved (0.7 · 0.1 · 2)
    assert eu[("cabinet_1", "openable")].expected_utility == pytest.approx(630.14)
    assert eu[("cabinet_1", "openable")].p_unfulfilled == pytest.approx(0.7)
    assert eu[("cart_1", "movable")].expected_utility == pytest.approx(630.0)
    assert eu[("chair_1", "movable")].expected_utility == pytest.approx(0.3 * 2)
    assert result.sentence == ("The cabinet in front of me is probably closed; please open it "
                               "so I can continue to the bookshelf.")
    assert result.explanation.factors[0].candidate.utility == pytest.approx(630.14)


def test_candidate_set_per_world_is_the_query_answer() -> None:
    scene = _three_states()
    probs = uncertain_states(scene)
    pessimistic = world_scene(scene, {k: False for k in probs})
    all_pairs = reason(pessimistic, resolve_profile(None), validate=False).pairs
    for values in itertools.product((False, True), repeat=len(probs)):
        states = dict(zip(probs, values, strict=True))
        world = world_scene(scene, states)
        filtered = [p.affordance + p.object_id for p in all_pairs
                    if not world.object(p.object_id).affordances[p.affordance]]
        pairs = reason(world, resolve_profile(None), validate=False).pairs
        assert filtered == [p.affordance + p.object_id for p in pairs]


def test_irrelevant_states_are_ignored() -> None:
    # the cabinet is certainly open: whether it was also moved changes no cost
    t2 = LIBRARY[2]
    cab = t2.object("cabinet_1")
    scene = t2.replace_object(replace(cab, probabilities={"movable": 0.5, "openable": 1.0}))
    result = explain_uncertain(scene, validate=False)
    assert result.ignored_states == (("cabinet_1", "movable"),)
    assert result.uncertain_states == ()
    eu = {(u.candidate.object_id, u.candidate.affordance): u.expected_utility
          for u in result.candidates}
    assert eu[("cabinet_1", "movable")] == 0.0
    assert result.explanation == explain(t2, validate=False)


def _four_states() -> Scene:
    scene = _three_states()
    cab = scene.object("cabinet_1")
    return scene.replace_object(replace(cab, probabilities={"openable": 0.3, "movable": 0.2}))


def test_sampling_is_seeded_and_within_the_hoeffding_bound() -> None:
    scene = _four_states()
    exact = explain_uncertain(scene, validate=False)
    assert exact.method == "exact" and exact.worlds == 16
    sampled = explain_uncertain(scene, validate=False, exact_limit=2, samples=400, seed=7)
    assert sampled.method == "sampled" and sampled.worlds == 400
    assert sampled.confidence == pytest.approx(0.95)
    assert sampled.error_bound == pytest.approx(
        hoeffding_epsilon(len(sampled.candidates), 400, 0.05) * 1000.0  # blockable: R = Λ
    )
    truth = {(u.candidate.object_id, u.candidate.affordance): u.expected_utility
             for u in exact.candidates}
    for u in sampled.candidates:
        key = (u.candidate.object_id, u.candidate.affordance)
        assert abs(u.expected_utility - truth[key]) <= sampled.error_bound
    again = explain_uncertain(scene, validate=False, exact_limit=2, samples=400, seed=7)
    assert again == sampled
    other = explain_uncertain(scene, validate=False, exact_limit=2, samples=400, seed=8)
    assert [u.expected_utility for u in other.candidates] != [
        u.expected_utility for u in sampled.candidates
    ]


def test_hoeffding_sample_count() -> None:
    n = hoeffding_samples(10, 0.05, 0.05)
    assert n == math.ceil(math.log(400) / (2 * 0.05**2))
    assert hoeffding_epsilon(10, n, 0.05) <= 0.05
    with pytest.raises(ValueError):
        hoeffding_samples(10, 0.0, 0.05)


@pytest.mark.parametrize("epsilon", [1e-300, 1e-160, 1e-3])
def test_a_tiny_epsilon_samples_the_most_worlds_there_may_be(epsilon: float) -> None:
    """2ε² underflowed to 0 (ZeroDivisionError) or N to inf (OverflowError): both exit 70
    through the API. A tiny ε asks for more worlds than MAX_SAMPLES, and gets that many."""
    from affordnav.explanation.uncertainty import MAX_SAMPLES

    assert hoeffding_samples(10, epsilon, 0.05) >= MAX_SAMPLES
    scene = UNCERTAIN.corridor()
    result = explain_uncertain(scene, validate=False, epsilon=epsilon, top_k=1)
    assert result.method == "sampled" and result.worlds == MAX_SAMPLES


def test_default_sampling_beyond_the_limit() -> None:
    scene = UNCERTAIN.corridor()
    assert len(uncertain_states(scene)) == 14
    result = explain_uncertain(scene, validate=False, epsilon=0.2)
    assert result.method == "sampled"
    assert result.worlds == hoeffding_samples(len(result.candidates), 0.2, 0.05)
    # no world is blocked, so U <= C0 of the all-closed world and the bound is in steps
    assert result.p_blocked == 0.0
    assert result.error_bound < 0.2 * 100
    assert result.sentence.startswith("The door in front of me is probably closed; please open it")


def test_hedge_words() -> None:
    assert likelihood_word(1.0) is None
    assert likelihood_word(0.95) == "almost certainly"
    assert likelihood_word(0.7) == "probably"
    assert likelihood_word(0.3) == "possibly"
    person = Candidate("person_1", "person", "can_step_aside",
                       Relation("front", "near", 1.0, "in front of me"), math.inf, 5.0, 1000.0, 1.0)
    assert hedged(person, "bookshelf", 0.7) == (
        "The person in front of me is probably in the way; could they please step aside so I "
        "can continue to the bookshelf?")
    assert hedged(person, "bookshelf", 1.0).startswith("Could the person in front of me")


def test_cli_uncertain(capsys: pytest.CaptureFixture[str]) -> None:
    path = ROOT / "examples" / "uncertain" / "library_uncertain.owl"
    assert main(["explain", str(path), "--uncertain"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("The cabinet in front of me is probably closed;")
    assert "exact over 4 worlds" in out
    assert main(["explain", str(path), "--uncertain", "--format", "json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["uncertainty"]["method"] == "exact"
    assert data["uncertainty"]["p_blocked"] == pytest.approx(0.63)
    assert main(["explain", str(path), "--uncertain", "--samples", "0", "--exact-limit", "0"]) == 2


@pytest.mark.parametrize("option", [["--samples", "50"], ["--exact-limit", "0"],
                                    ["--seed", "7"], ["--seed", "0"]])
def test_cli_uncertain_options_without_uncertain_are_a_usage_error(
        capsys: pytest.CaptureFixture[str], option: list[str]) -> None:
    """``--samples 50`` (or ``--exact-limit``, ``--seed``) without ``--uncertain`` gave the
    deterministic explanation with exit 0, as if the option had not been given; like
    ``--max-changes`` without ``--joint``, it is one line and exit 2."""
    path = ROOT / "examples" / "uncertain" / "library_uncertain.owl"
    for where in ([str(path)], ["--series", str(ROOT / "examples" / "series")]):
        assert main(["explain", *where, *option]) == 2
        captured = capsys.readouterr()
        assert captured.out == "" and captured.err == (
            f"affordnav: {option[0]}: applies to an uncertain explanation only; add "
            "--uncertain\n")
    assert main(["explain", str(path), "--uncertain", *option]) == 0
    assert capsys.readouterr().out.startswith("The cabinet in front of me is probably closed")


def test_cli_uncertain_refuses_pellet(capsys: pytest.CaptureFixture[str]) -> None:
    """``--uncertain --reasoner pellet`` ran the native rules with exit 0 (explain_uncertain
    has no reasoner); it is refused, as ``--series`` and ``--rosbag`` refuse it."""
    path = ROOT / "examples" / "uncertain" / "library_uncertain.owl"
    assert main(["explain", str(path), "--uncertain", "--reasoner", "pellet"]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err == (
        "affordnav: --reasoner: --uncertain explains with the native rules only\n")


def test_example_files_are_what_the_script_builds() -> None:

    for scene in UNCERTAIN.scenes():
        for suffix in (".owl", ".json"):
            loaded = load.load(ROOT / "examples" / "uncertain" / f"{scene.name}{suffix}")
            assert loaded == scene

"""Sentences: restoring vs shortening, the person's own action, numbers, honest summaries."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from affordnav.explanation import verbalize
from affordnav.explanation.result import Candidate, Factor, Status
from affordnav.knowledge.base import bundled
from affordnav.scene.relations import Relation

ROOT = Path(__file__).resolve().parent.parent


@dataclass(frozen=True)
class _Type:
    label: str


@dataclass(frozen=True)
class _Aff:
    label: str
    verb: str
    past_participle: str
    unfulfilled_label: str
    performed_by_object: bool = False


@dataclass(frozen=True)
class _Vocab:
    types: dict[str, _Type]
    affordances: dict[str, _Aff]


VOCAB = _Vocab(
    types={"cabinet": _Type("cabinet"), "chair": _Type("Chair"), "person": _Type("person")},
    affordances={
        "openable": _Aff("openable", "open", "opened", "closed"),
        "movable": _Aff("movable", "move", "moved", "not moved"),
        "can_step_aside": _Aff("can step aside", "step aside", "stepped aside", "in the way",
                               performed_by_object=True),
    },
)

PHRASES = {"front": "in front of me", "behind": "behind me", "left": "on my left",
           "right": "on my right"}
FRONT = Relation("front", "near", 1.0, PHRASES["front"])
LEFT = Relation("left", "near", 2.0, PHRASES["left"])


def cand(obj: str, typ: str, aff: str, rel: Relation, c0: float, c: float) -> Candidate:
    return Candidate(obj, typ, aff, rel, c0, c, 0.0, 1.0)


RESTORE = cand("cabinet_1", "cabinet", "openable", FRONT, math.inf, 14.0)
SHORTEN = cand("chair_2", "chair", "movable", LEFT, 30.0, 18.0)
PERSON = cand("p", "person", "can_step_aside", FRONT, math.inf, 9.0)


def test_restoring_sentences() -> None:
    assert verbalize.suggestive(RESTORE, "bookshelf", vocab=VOCAB) == (
        "Please open the cabinet in front of me so I can continue to the bookshelf."
    )
    assert verbalize.descriptive(RESTORE, "bookshelf", vocab=VOCAB) == (
        "I cannot continue because the cabinet in front of me is closed."
    )
    assert verbalize.counterfactual(RESTORE, "bookshelf", vocab=VOCAB) == (
        "If the cabinet in front of me were opened, I could reach the bookshelf in 14 steps."
    )


def test_shortening_sentences_differ_from_restoring() -> None:
    assert verbalize.counterfactual(SHORTEN, "bookshelf", vocab=VOCAB) == (
        "If the chair on my left were moved, my route would be 12 steps shorter."
    )
    assert verbalize.suggestive(SHORTEN, "bookshelf", vocab=VOCAB) == (
        "Please move the chair on my left so my route to the bookshelf is 12 steps shorter."
    )
    assert verbalize.descriptive(SHORTEN, "bookshelf", vocab=VOCAB) == (
        "My route to the bookshelf is 12 steps longer than it could be because the chair on "
        "my left is not moved."
    )


def test_person_is_asked_to_act_itself() -> None:
    assert verbalize.suggestive(PERSON, "bookshelf", vocab=VOCAB) == (
        "Could the person in front of me please step aside so I can continue to the bookshelf?"
    )
    assert verbalize.counterfactual(PERSON, "bookshelf", vocab=VOCAB) == (
        "If the person in front of me were to step aside, I could reach the bookshelf in 9 steps."
    )
    assert verbalize.descriptive(PERSON, "bookshelf", vocab=VOCAB) == (
        "I cannot continue because the person in front of me is in the way."
    )


def test_who_acts_is_the_tboxs_word_not_the_labels(tmp_path: Path) -> None:
    """The mood came from the English label starting "can ": a label edit turned the person's
    request into "Please step aside the person …", and no other affordance could be asked of
    its object. It is ``an:performedByObject`` on the affordance class now."""
    from affordnav.explanation.explainer import explain
    from affordnav.validation.load import load
    from kb_edits import edited_kb

    person = "<performedByObject rdf:datatype=\"&xsd;boolean\">true</performedByObject>"
    relabelled = edited_kb(tmp_path / "relabelled", [(
        '<rdfs:label xml:lang="en">can step aside</rdfs:label>',
        '<rdfs:label xml:lang="en">stepping aside</rdfs:label>')])
    assert relabelled.vocabulary.affordances["can_step_aside"].performed_by_object
    assert verbalize.suggestive(PERSON, "bookshelf", vocab=relabelled.vocabulary).startswith(
        "Could the person in front of me please step aside")
    movable = edited_kb(tmp_path / "movable", [(
        "<unfulfilledStateLabel>not moved</unfulfilledStateLabel>",
        f"<unfulfilledStateLabel>not moved</unfulfilledStateLabel>{person}")])
    scene = load(ROOT / "examples" / "library" / "scene_t000.owl", kb=movable)
    sentences = [f.sentence for f in explain(scene, kb=movable).factors]
    assert "Could the cabinet in front of me please move so I can continue to the bookshelf?" \
        in sentences, sentences
    assert "Please open the cabinet in front of me so I can continue to the bookshelf." \
        in sentences


@pytest.mark.parametrize(
    ("cost", "text"),
    [(12.0, "12 steps"), (1.0, "1 step"), (12.5, "12.5 steps"), (2 * math.sqrt(2), "2.8 steps"),
     (0.30000000000000004, "0.3 steps"), (3.0000000000001, "3 steps")],
)
def test_numbers(cost: float, text: str) -> None:
    assert verbalize.steps(cost) == text


def test_no_effect_is_said_honestly_and_never_suggested() -> None:
    useless = cand("chair_2", "chair", "movable", LEFT, 30.0, 30.0)
    still_blocked = cand("cabinet_1", "cabinet", "openable", FRONT, math.inf, math.inf)
    assert verbalize.counterfactual(useless, "bookshelf", vocab=VOCAB) == (
        "If the chair on my left were moved, my route would be no shorter."
    )
    assert verbalize.counterfactual(still_blocked, "bookshelf", vocab=VOCAB) == (
        "Even if the cabinet in front of me were opened, I could not reach the bookshelf."
    )
    with pytest.raises(ValueError, match="would not help"):
        verbalize.suggestive(useless, "bookshelf", vocab=VOCAB)
    with pytest.raises(ValueError, match="would not help"):
        verbalize.descriptive(still_blocked, "bookshelf", vocab=VOCAB)


def test_unknown_affordance_is_an_error() -> None:
    odd = cand("x", "chair", "liftable", FRONT, math.inf, 3.0)
    with pytest.raises(ValueError, match="liftable"):
        verbalize.suggestive(odd, "bookshelf", vocab=VOCAB)


def _factor(rank: int, c: Candidate) -> Factor:
    return Factor(rank, c, (), (), verbalize.factor_sentence(c, "bookshelf", vocab=VOCAB))


def test_summary_sentences() -> None:
    s = verbalize.summary_sentence
    assert s(Status.ROUTE_CLEAR, (), "bookshelf", vocab=VOCAB) == (
        "My route to the bookshelf is clear."
    )
    assert s(Status.BLOCKED_UNEXPLAINED, (), "bookshelf", vocab=VOCAB) == (
        "No single change I know of would let me reach the bookshelf."
    )
    factors = (_factor(2, PERSON), _factor(1, RESTORE))
    assert s(Status.BLOCKED_EXPLAINED, factors, "bookshelf", vocab=VOCAB) == factors[1].sentence
    assert s(Status.ROUTE_IMPROVABLE, (_factor(1, SHORTEN),), "Bookshelf", vocab=VOCAB) == (
        "Please move the chair on my left so my route to the bookshelf is 12 steps shorter."
    )


@pytest.mark.parametrize(
    ("status", "factors"),
    [(Status.ROUTE_CLEAR, "one"), (Status.BLOCKED_UNEXPLAINED, "one"),
     (Status.BLOCKED_EXPLAINED, "none"), (Status.ROUTE_IMPROVABLE, "none"),
     (Status.ROUTE_IMPROVABLE, "one")],
)
def test_summary_rejects_contradictions(status: Status, factors: str) -> None:
    given_factors = (_factor(1, RESTORE),) if factors == "one" else ()
    with pytest.raises(ValueError):
        verbalize.summary_sentence(status, given_factors, "bookshelf", vocab=VOCAB)


@given(
    c0=st.floats(min_value=1.0, max_value=1e4),
    saving=st.floats(min_value=0.05, max_value=1e4),
    direction=st.sampled_from(["front", "behind", "left", "right"]),
)
def test_shortening_sentence_is_deterministic_and_well_formed(
    c0: float, saving: float, direction: str
) -> None:
    relation = Relation(direction, "far", 5.0, PHRASES[direction])
    c = cand("chair_2", "chair", "movable", relation, c0 + saving, c0)
    first = verbalize.counterfactual(c, "bookshelf", vocab=VOCAB)
    assert first == verbalize.counterfactual(c, "bookshelf", vocab=VOCAB)
    assert first.startswith("If the chair ") and first.endswith(" shorter.")
    assert "inf" not in first and "nan" not in first and "  " not in first
    number = first.split("would be ")[1].split(" step")[0]
    assert abs(float(number) - saving) <= 0.05 + 1e-6


def test_real_tbox_labels() -> None:
    """With the TBox's own annotations the paper's sentences come out."""

    vocab = bundled().vocabulary
    lib = cand("cabinet_1", "cabinet", "openable", FRONT, math.inf, 14.0)
    assert verbalize.suggestive(lib, "bookshelf", vocab=vocab) == (
        "Please open the cabinet in front of me so I can continue to the bookshelf."
    )
    with_default = verbalize.suggestive(lib, "bookshelf")
    assert with_default == verbalize.suggestive(lib, "bookshelf", vocab=vocab)
    person = cand("p", "person", "can_step_aside", FRONT, math.inf, 9.0)
    assert verbalize.suggestive(person, "bookshelf") == (
        "Could the person in front of me please step aside so I can continue to the bookshelf?"
    )

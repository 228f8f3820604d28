"""English sentences for explanation factors, built from TBox labels and robot-centred relations.

Three moods per candidate h(x, a), all from the same pieces: the object type's label, the
relation phrase seen from the robot ("in front of me") and the affordance's annotations
(``an:verb``, ``an:pastParticiple``, ``an:unfulfilledStateLabel``):

- suggestive: "Please open the cabinet in front of me so I can continue to the bookshelf."
- descriptive: "I cannot continue because the cabinet in front of me is closed."
- counterfactual: "If the chair on my left were moved, my route would be 12 steps shorter."

A *restoring* candidate (C0 = ∞, C < ∞) gives a route back; a *shortening* one (both finite,
C < C0) saves cost. An affordance the TBox marks ``an:performedByObject true`` ("can step
aside") is an ability of the object itself, so the object is asked to act ("Could the person
in front of me please step aside …?") instead of being acted upon. See docs/sentences.md.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Mapping, Sequence
from typing import Protocol

from affordnav.explanation.result import Candidate, Factor, Status


class TypeLabels(Protocol):
    @property
    def label(self) -> str: ...


class AffordanceLabels(Protocol):
    @property
    def label(self) -> str: ...
    @property
    def verb(self) -> str: ...
    @property
    def past_participle(self) -> str: ...
    @property
    def unfulfilled_label(self) -> str: ...
    @property
    def performed_by_object(self) -> bool: ...


class Labels(Protocol):
    """What verbalisation reads from the vocabulary (``knowledge.tbox.Vocabulary`` fits)."""

    @property
    def types(self) -> Mapping[str, TypeLabels]: ...
    @property
    def affordances(self) -> Mapping[str, AffordanceLabels]: ...


class Effect(enum.Enum):
    """What fulfilling the candidate's affordance would do to the route."""

    RESTORES = "restores"
    """No route now (C0 = ∞), a route afterwards (C < ∞)."""
    SHORTENS = "shortens"
    """A route now and afterwards, and the latter is cheaper."""
    NONE = "none"
    """Nothing changes for the better."""


def effect(candidate: Candidate) -> Effect:
    c0, c = candidate.baseline_cost, candidate.hypothetical_cost
    if math.isinf(c0):
        return Effect.RESTORES if not math.isinf(c) else Effect.NONE
    if not math.isinf(c) and c < c0:
        return Effect.SHORTENS
    return Effect.NONE


def steps(cost: float) -> str:
    """A cost as a count of steps: integers without decimals, others with one ("12.5 steps")."""
    if math.isnan(cost) or math.isinf(cost):
        raise ValueError(f"cannot say {cost!r} steps")
    nearest = round(cost)
    if math.isclose(cost, nearest, rel_tol=0.0, abs_tol=1e-9):
        number = str(int(nearest))
        return f"{number} step" if int(nearest) == 1 else f"{number} steps"
    return f"{cost:.1f} steps"


def _vocab(vocab: Labels | None) -> Labels:
    if vocab is not None:
        return vocab
    from affordnav.knowledge.base import bundled

    return bundled().vocabulary


def mid_sentence(label: str) -> str:
    """A label as it reads inside a sentence: "Cabinet" → "cabinet", but "TV" stays.

    Runs of whitespace become one space.
    """
    label = " ".join(label.split())
    if len(label) > 1 and label[0].isupper() and not label[1].isupper():
        return label[0].lower() + label[1:]
    return label


def goal_phrase(goal_label: str) -> str:
    """The goal as a noun phrase: "Bookshelf" → "the bookshelf"; "" → "the goal".

    A label already starting with "the " keeps it ("The kitchen" → "the kitchen").
    """
    goal = mid_sentence(goal_label.strip()) or "goal"
    return goal if goal.lower().startswith("the ") else f"the {goal}"


def arrived(goal_label: str) -> str:
    """What the robot says when it already stands on its goal cell."""
    return f"I am already at {goal_phrase(goal_label)}."


class _Parts:
    """The words of one candidate's sentences."""

    def __init__(self, candidate: Candidate, vocab: Labels | None) -> None:
        v = _vocab(vocab)
        type_info = v.types.get(candidate.object_type)
        type_label = (
            type_info.label if type_info is not None else candidate.object_type.replace("_", " ")
        )
        aff = v.affordances.get(candidate.affordance)
        if aff is None:
            raise ValueError(
                f"affordance {candidate.affordance!r} of {candidate.object_id!r} is not in the "
                "TBox; it has no verb to say it with"
            )
        self.thing = f"the {mid_sentence(type_label)} {candidate.relation.phrase}"
        self.verb = aff.verb.strip()
        self.participle = aff.past_participle.strip()
        self.state = aff.unfulfilled_label.strip()
        self.agentive = aff.performed_by_object


def _saving(candidate: Candidate) -> str:
    return steps(candidate.baseline_cost - candidate.hypothetical_cost)


def _helpful(candidate: Candidate) -> Effect:
    kind = effect(candidate)
    if kind is Effect.NONE:
        raise ValueError(
            f"fulfilling {candidate.affordance!r} of {candidate.object_id!r} would not help; "
            "there is nothing to suggest or blame"
        )
    return kind


def suggestive(candidate: Candidate, goal_label: str, *, vocab: Labels | None = None) -> str:
    """The request that would help: "Please open the cabinet in front of me so I can …"."""
    kind = _helpful(candidate)
    p = _Parts(candidate, vocab)
    if kind is Effect.RESTORES:
        purpose = f"so I can continue to {goal_phrase(goal_label)}"
    else:
        purpose = f"so my route to {goal_phrase(goal_label)} is {_saving(candidate)} shorter"
    if p.agentive:
        return f"Could {p.thing} please {p.verb} {purpose}?"
    return f"Please {p.verb} {p.thing} {purpose}."


def descriptive(candidate: Candidate, goal_label: str, *, vocab: Labels | None = None) -> str:
    """What is wrong now: "I cannot continue because the cabinet in front of me is closed."."""
    kind = _helpful(candidate)
    p = _Parts(candidate, vocab)
    if kind is Effect.RESTORES:
        return f"I cannot continue because {p.thing} is {p.state}."
    return (
        f"My route to {goal_phrase(goal_label)} is {_saving(candidate)} longer than it could be "
        f"because {p.thing} is {p.state}."
    )


def counterfactual(candidate: Candidate, goal_label: str, *, vocab: Labels | None = None) -> str:
    """What would happen: "If the chair on my left were moved, my route would be 12 steps shorter."

    Also says honestly when a change would not help.
    """
    kind = effect(candidate)
    p = _Parts(candidate, vocab)
    condition = f"{p.thing} were to {p.verb}" if p.agentive else f"{p.thing} were {p.participle}"
    if kind is Effect.RESTORES:
        return (
            f"If {condition}, I could reach {goal_phrase(goal_label)} in "
            f"{steps(candidate.hypothetical_cost)}."
        )
    if kind is Effect.SHORTENS:
        return f"If {condition}, my route would be {_saving(candidate)} shorter."
    if math.isinf(candidate.baseline_cost):
        return f"Even if {condition}, I could not reach {goal_phrase(goal_label)}."
    return f"If {condition}, my route would be no shorter."


def factor_sentence(candidate: Candidate, goal_label: str, *, vocab: Labels | None = None) -> str:
    """The sentence an explanation factor carries: the suggestive request."""
    return suggestive(candidate, goal_label, vocab=vocab)


def summary_sentence(
    status: Status,
    factors: Sequence[Factor],
    goal_label: str,
    *,
    vocab: Labels | None = None,
) -> str:
    """The explanation's one sentence: the top factor's request, or an honest statement.

    Raises ``ValueError`` when the status and the factors contradict each other.
    """
    if status is Status.ROUTE_CLEAR:
        if factors:
            raise ValueError("a clear route has no explanation factors")
        return f"My route to {goal_phrase(goal_label)} is clear."
    if status is Status.BLOCKED_UNEXPLAINED:
        if factors:
            raise ValueError("an unexplained blockage has no explanation factors")
        return f"No single change I know of would let me reach {goal_phrase(goal_label)}."
    if not factors:
        raise ValueError(f"status {status.value} needs at least one factor")
    top = min(factors, key=lambda f: f.rank).candidate
    wanted = Effect.RESTORES if status is Status.BLOCKED_EXPLAINED else Effect.SHORTENS
    if effect(top) is not wanted:
        raise ValueError(f"status {status.value} does not match the top factor's effect")
    return factor_sentence(top, goal_label, vocab=vocab)

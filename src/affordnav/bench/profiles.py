"""Benchmark profiles: what a benchmark run may vary without touching the generator.

A profile fixes the choices on which the paper's reference benchmark and affordnav differ:
the affordances of each object type (and their names), the cost rule that turns an object's
affordance states into the cost of entering its cell, the ranking key that orders the
evaluated candidates, how ids compare, and which objects count as "shortcut" blockers. The
random draws of the generator depend only on the *number* of affordances per type, so
renaming an affordance changes no number.

``paper`` keeps every quirk of the reference; ``affordnav`` fixes them, taking its costs and
efforts from the TBox (``tbox.load_vocabulary()``). The ``paper+…`` variants fix one quirk
each, so that each fix's effect can be measured on its own (``docs/benchmark.md``).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from types import MappingProxyType
from typing import TYPE_CHECKING

from affordnav.explanation.ranking import DEFAULT_LAMBDA, natural_key
from affordnav.explanation.ranking import ranking_key as affordnav_ranking_key
from affordnav.knowledge.tbox import load_vocabulary
from affordnav.scene.model import Heading, Robot, SceneObject
from affordnav.scene.relations import relation_of

if TYPE_CHECKING:
    from affordnav.bench.records import Candidate

#: the robot faces east: towards the goal on the paper's map; varied maps start it at the
#: west end of a corridor
ROBOT_HEADING = Heading.EAST

CostRule = Callable[[str, Mapping[str, int]], float]
RankingKey = Callable[["Candidate"], tuple[object, ...]]
IdKey = Callable[[str], object]
#: qualitative direction of an object cell seen from the robot cell, both (x, y)
Relation = Callable[[tuple[int, int], tuple[int, int]], str]


@dataclass(frozen=True)
class BenchProfile:
    """The interchangeable parts of a benchmark run (see the module docstring)."""

    name: str
    #: object types in the generator's draw order, each with its affordances in order
    type_affordances: Mapping[str, tuple[str, ...]]
    object_cost: CostRule
    ranking_key: RankingKey
    #: tie-break on object ids wherever ids are compared (also in the semantic-only baseline)
    id_key: IdKey
    relation: Relation
    lam: float = DEFAULT_LAMBDA
    #: the TBox cost profile the ontology pipeline uses (``explain(profile=...)``)
    tbox_profile: str = "paper"
    #: (type, bench affordance name) → TBox affordance name, where they differ
    ontology_names: Mapping[tuple[str, str], str] = field(default_factory=dict)
    #: distractors that sit on the direct corridor count as blockers (by what they do)
    corridor_blockers: bool = False
    #: the ontology pipeline's own order is the ranking (else re-sorted by ``ranking_key``)
    ontology_ranks: bool = False
    #: the example sentence: the reference's wording, or affordnav's verbaliser
    affordnav_sentences: bool = False

    @property
    def types(self) -> tuple[str, ...]:
        """Object types in the order ``random.choice`` draws from."""
        return tuple(self.type_affordances)

    def ontology_name(self, type_name: str, affordance: str) -> str:
        """The TBox name of a bench affordance (``person``/``movable`` → ``can_step_aside``)."""
        return self.ontology_names.get((type_name, affordance), affordance)

    def bench_name(self, type_name: str, ontology_affordance: str) -> str:
        """The inverse of :meth:`ontology_name`."""
        for (t, bench), onto in self.ontology_names.items():
            if t == type_name and onto == ontology_affordance:
                return bench
        return ontology_affordance

    def effort(self, type_name: str, affordance: str) -> float:
        """The TBox intervention effort of h(x, a) for an object of ``type_name``."""
        return load_vocabulary().effort(type_name, self.ontology_name(type_name, affordance))


_PERSON_PAPER = MappingProxyType({("person", "movable"): "can_step_aside"})


def paper_cost(type_name: str, states: Mapping[str, int]) -> float:
    """The reference's rule: 1 once *all* affordances hold; else door 5, person 8, others ∞."""
    if all(value == 1 for value in states.values()):
        return 1.0
    if type_name == "door":
        return 5.0
    if type_name == "person":
        return 8.0
    return math.inf


def paper_relation(robot: tuple[int, int], cell: tuple[int, int]) -> str:
    """The reference's direction words, computed on (row, col): "front"/"back" follow the row axis.

    With the robot at row 7 and every free cell in rows 0..7, "front" never occurs.
    """
    d_row, d_col = cell[1] - robot[1], cell[0] - robot[0]
    if abs(d_row) >= abs(d_col):
        return "front" if d_row > 0 else "back"
    return "right" if d_col > 0 else "left"


def paper_ranking_key(candidate: Candidate) -> tuple[object, ...]:
    """The reference's order: U descending, then object id *as a string* ("o10" < "o2")."""
    return (-candidate.utility, candidate.object_id, candidate.affordance)


PAPER = BenchProfile(
    name="paper",
    type_affordances=MappingProxyType(
        {
            "chair": ("movable",),
            "door": ("openable",),
            "cabinet": ("movable", "openable"),
            # The reference calls the person's affordance "movable"; the sentences it
            # publishes say so, hence the paper profile keeps that name.
            "person": ("movable",),
            "cart": ("movable",),
        }
    ),
    object_cost=paper_cost,
    ranking_key=paper_ranking_key,
    id_key=str,
    relation=paper_relation,
    tbox_profile="paper",
    # affordnav's TBox admits only CanStepAside on a Person: the ontology pipeline asserts
    # that and the bench maps it back to the reference's name
    ontology_names=_PERSON_PAPER,
)



def tbox_cost(
    profile_name: str, names: Mapping[tuple[str, str], str] | None = None
) -> CostRule:
    """The cost rule of a TBox cost profile (``CostProfile.object_cost``) on 0/1 states.

    ``names`` maps (type, bench affordance) to the TBox's name where they differ.
    """
    renames = dict(names or {})

    def cost(type_name: str, states: Mapping[str, int]) -> float:
        vocab = load_vocabulary()
        return vocab.profile(profile_name).object_cost(
            type_name, {renames.get((type_name, a), a): bool(v) for a, v in states.items()}
        )

    return cost


def affordnav_relation(robot: tuple[int, int], cell: tuple[int, int]) -> str:
    """affordnav's direction word (``scene.relations``) on (x, y), the robot facing east."""
    obj = SceneObject("x", "chair", (cell,), {"movable": False})
    return relation_of(obj, Robot(robot, ROBOT_HEADING)).direction


def affordnav_ranking(candidate: Candidate) -> tuple[object, ...]:
    """affordnav's ranking (``ranking.ranking_key``): U, hypothetical cost, effort, natural id."""
    return affordnav_ranking_key(candidate)


def natural_ranking(candidate: Candidate) -> tuple[object, ...]:
    """The reference's order with ids in natural order ("o2" < "o10")."""
    return (-candidate.utility, natural_key(candidate.object_id), candidate.affordance)


def _natural_id(text: str) -> object:
    return natural_key(text)


_AFFORDNAV_TYPES = MappingProxyType(
    {
        "chair": ("movable",),
        "door": ("openable",),
        "cabinet": ("movable", "openable"),
        "person": ("can_step_aside",),
        "cart": ("movable",),
    }
)

AFFORDNAV = BenchProfile(
    name="affordnav",
    type_affordances=_AFFORDNAV_TYPES,
    object_cost=tbox_cost("affordnav"),
    ranking_key=affordnav_ranking,
    id_key=_natural_id,
    relation=affordnav_relation,
    tbox_profile="affordnav",
    corridor_blockers=True,
    ontology_ranks=True,
    affordnav_sentences=True,
)

#: the paper profile with one quirk fixed each (same draws, same world unless the cost changes)
VARIANTS: tuple[BenchProfile, ...] = (
    replace(PAPER, name="paper+natural_ids", ranking_key=natural_ranking, id_key=_natural_id),
    replace(PAPER, name="paper+step_aside", type_affordances=_AFFORDNAV_TYPES,
            object_cost=tbox_cost("paper"), ontology_names={}),
    replace(PAPER, name="paper+cost_ties", ranking_key=affordnav_ranking, id_key=_natural_id),
    replace(PAPER, name="paper+corridor_blockers", corridor_blockers=True),
    replace(PAPER, name="paper+any_clearing",
            object_cost=tbox_cost("affordnav", _PERSON_PAPER), tbox_profile="affordnav"),
)

PROFILES: Mapping[str, BenchProfile] = MappingProxyType(
    {p.name: p for p in (PAPER, AFFORDNAV, *VARIANTS)}
)
#: the profiles the CLI offers by default (the variants are for the quirk table)
MAIN_PROFILES = (PAPER.name, AFFORDNAV.name)


def get_profile(name: str) -> BenchProfile:
    """The profile called ``name``; ``KeyError`` names the known ones."""
    try:
        return PROFILES[name]
    except KeyError:
        known = ", ".join(PROFILES)
        raise KeyError(f"unknown benchmark profile {name!r}; known: {known}") from None

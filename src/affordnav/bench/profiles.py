"""Benchmark profiles: what a benchmark run may vary without touching the generator.

A profile fixes the choices on which the paper's reference benchmark and affordnav differ:
the TBox cost profile, the ranking key that orders the evaluated candidates, how ids compare,
the names the outputs give affordances, and which objects count as "shortcut" blockers.

Everything about the domain comes from the knowledge base the profile is bound to
(:meth:`BenchProfile.bind`): the affordances of each object type, what the rules conclude for
an object in given states (admissible interventions, passable or not:
``reasoning/semantics.py``) and so the cost of its cells, the free-cell cost and the efforts.
The generator's random draws depend only on the *number* of affordances per type, so naming
an affordance differently in the outputs changes no number.

``paper`` keeps every quirk of the reference (string-ordered ids, its sentences and direction
words, the name "movable" for a person's affordance in its outputs); ``affordnav`` fixes them.
The ``paper+…`` variants fix one quirk each, so that each fix's effect can be measured on its
own (``docs/benchmark.md``).
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from types import MappingProxyType
from typing import TYPE_CHECKING, Protocol

from affordnav.errors import TBoxError, UnknownName
from affordnav.explanation.ranking import DEFAULT_LAMBDA
from affordnav.explanation.ranking import ranking_key as affordnav_ranking_key
from affordnav.knowledge.base import KnowledgeBase, bundled
from affordnav.knowledge.frozen import FrozenDict
from affordnav.knowledge.model import CostProfile
from affordnav.reasoning.semantics import ObjectSemantics, object_semantics
from affordnav.scene.ids import natural_key
from affordnav.scene.model import Heading, Robot
from affordnav.scene.relations import direction_of

if TYPE_CHECKING:
    from affordnav.bench.records import Candidate

#: the robot faces east: towards the goal on the paper's map; varied maps start it at the
#: west end of a corridor
ROBOT_HEADING = Heading.EAST
#: the object types the paper's generator draws from, in its draw order (``random.choice``
#: over this list decides every object's type, so the order is part of the benchmark)
REFERENCE_TYPES = ("chair", "door", "cabinet", "person", "cart")

class BenchObject(Protocol):
    """What the profile reads of a benchmark object (``bench.paper.BenchObject``)."""

    @property
    def type_name(self) -> str: ...
    @property
    def states(self) -> Mapping[str, int]: ...
    @property
    def pattern(self) -> int: ...


RankingKey = Callable[["Candidate"], tuple[object, ...]]
IdKey = Callable[[str], object]
#: qualitative direction of an object cell seen from the robot cell, both (x, y)
Relation = Callable[[tuple[int, int], tuple[int, int]], str]


@dataclass(frozen=True)
class BenchProfile:
    """The interchangeable parts of a benchmark run (see the module docstring)."""

    name: str
    ranking_key: RankingKey
    #: tie-break on object ids wherever ids are compared (also in the semantic-only baseline)
    id_key: IdKey
    relation: Relation
    lam: float = DEFAULT_LAMBDA
    #: the TBox cost profile that costs the cells (and that the ontology pipeline uses)
    tbox_profile: str = "paper"
    #: (type, TBox affordance name) → the name the outputs use, where they differ
    output_names: Mapping[tuple[str, str], str] = field(default_factory=FrozenDict)
    #: distractors that sit on the direct corridor count as blockers (by what they do)
    corridor_blockers: bool = False
    #: the ontology pipeline's own order is the ranking (else re-sorted by ``ranking_key``)
    ontology_ranks: bool = False
    #: the example sentence: the reference's wording, or affordnav's verbaliser
    affordnav_sentences: bool = False
    #: draw, after the reference's types, every other object type of the TBox too
    extra_types: bool = False
    kb: KnowledgeBase | None = field(default=None, compare=False, repr=False)
    #: what the rules concluded per object pattern (type, states) in this run: the knowledge
    #: base's table asked once per pattern, not a copy of its costs (fresh for every bind)
    _concluded: dict[tuple[str, tuple[tuple[str, int], ...]], tuple[float, tuple[str, ...]]] = (
        field(default_factory=dict, init=False, compare=False, repr=False)
    )
    _by_pattern: dict[int, tuple[float, tuple[str, ...]]] = field(
        default_factory=dict, init=False, compare=False, repr=False)
    _fulfilled: dict[tuple[object, frozenset[str]], float] = field(
        default_factory=dict, init=False, compare=False, repr=False)
    _efforts: dict[tuple[str, str], float] = field(
        default_factory=dict, init=False, compare=False, repr=False)
    _subsets: dict[int, tuple[tuple[str, ...], Mapping[frozenset[str], float]]] = field(
        default_factory=dict, init=False, compare=False, repr=False)
    _alone: dict[int, tuple[tuple[str, float], ...]] = field(
        default_factory=dict, init=False, compare=False, repr=False)
    _interventions: dict[int, tuple[tuple[str, float, float], ...]] = field(
        default_factory=dict, init=False, compare=False, repr=False)
    _draw: list[tuple[tuple[str, ...], Mapping[str, tuple[str, ...]]]] = field(
        default_factory=list, init=False, compare=False, repr=False)
    _free: list[float] = field(default_factory=list, init=False, compare=False, repr=False)

    # -- the knowledge base --------------------------------------------------------------

    def bind(self, kb: KnowledgeBase) -> BenchProfile:
        """This profile costing with ``kb``; a TBoxError if ``kb`` lacks what it needs."""
        vocab = kb.vocabulary
        if self.tbox_profile not in vocab.profiles:
            raise TBoxError(kb.source, self.tbox_profile,
                            f"benchmark profile {self.name!r} needs this cost profile")
        missing = [t for t in REFERENCE_TYPES if t not in vocab.types]
        if missing:
            raise TBoxError(kb.source, ", ".join(missing),
                            "the paper's benchmark draws these object types; the TBox has none")
        return replace(self, kb=kb)

    @property
    def knowledge(self) -> KnowledgeBase:
        return self.kb if self.kb is not None else bundled()

    @property
    def semantics(self) -> ObjectSemantics:
        return object_semantics(self.knowledge)

    @property
    def cost_profile(self) -> CostProfile:
        return self.knowledge.profile(self.tbox_profile)

    @property
    def draw_tables(self) -> tuple[tuple[str, ...], Mapping[str, tuple[str, ...]]]:
        """(``types``, ``type_affordances``), read once per bound profile."""
        if not self._draw:
            self._draw.append(_tables(self))
        return self._draw[0]

    @property
    def types(self) -> tuple[str, ...]:
        """Object types in the order ``random.choice`` draws from."""
        return _tables(self)[0]

    @property
    def type_affordances(self) -> Mapping[str, tuple[str, ...]]:
        """Each drawn type's affordances (the TBox's, in its order), by their output names."""
        return _tables(self)[1]

    @property
    def free_cost(self) -> float:
        """What entering a free cell costs (the TBox profile's an:freeCellCost)."""
        if not self._free:
            self._free.append(self.cost_profile.free_cell_cost)
        return self._free[0]

    # -- names ---------------------------------------------------------------------------

    def ontology_name(self, type_name: str, affordance: str) -> str:
        """The TBox name of an output name (``person``/``movable`` → ``can_step_aside``)."""
        for (t, onto), out in self.output_names.items():
            if t == type_name and out == affordance:
                return onto
        return affordance

    def bench_name(self, type_name: str, ontology_affordance: str) -> str:
        """The output name of a TBox affordance (the inverse of :meth:`ontology_name`)."""
        return self.output_names.get((type_name, ontology_affordance), ontology_affordance)

    def _states(self, type_name: str, states: Mapping[str, int]) -> dict[str, bool]:
        return {self.ontology_name(type_name, a): bool(v) for a, v in states.items()}

    # -- what the rules conclude ---------------------------------------------------------

    def concluded(
        self, type_name: str, states: Mapping[str, int]
    ) -> tuple[float, tuple[str, ...]]:
        """(cell cost, admissible interventions) of an object of this type in these (0/1)
        states, as the knowledge base's rules conclude (asked once per pattern and run)."""
        key = (type_name, tuple(states.items()))
        hit = self._concluded.get(key)
        if hit is None:
            semantics, onto = self.semantics, self._states(type_name, states)
            cost = semantics.cell_cost(self.cost_profile, type_name, onto)
            found = set(semantics.candidates(type_name, onto))
            hit = (cost, tuple(a for a in states if self.ontology_name(type_name, a) in found))
            self._concluded[key] = hit
        return hit

    def cost_of(self, obj: BenchObject) -> float:
        """``object_cost`` of a benchmark object as it is."""
        hit = self._by_pattern.get(obj.pattern)
        return (hit if hit is not None else self._of(obj))[0]

    def candidates_of(self, obj: BenchObject) -> tuple[str, ...]:
        """``candidates`` of a benchmark object as it is."""
        hit = self._by_pattern.get(obj.pattern)
        return (hit if hit is not None else self._of(obj))[1]

    def _of(self, obj: BenchObject) -> tuple[float, tuple[str, ...]]:
        hit = self._by_pattern.get(obj.pattern)
        if hit is None:
            hit = self._by_pattern[obj.pattern] = self.concluded(obj.type_name, obj.states)
        return hit

    def cost_fulfilled(self, obj: BenchObject, affordances: frozenset[str]) -> float:
        """``object_cost`` of ``obj`` with ``affordances`` fulfilled (h(x, a) for one or more a)."""
        key = (obj.pattern, affordances)
        hit = self._fulfilled.get(key)
        if hit is None:
            states = {a: 1 if a in affordances else v for a, v in obj.states.items()}
            hit = self._fulfilled[key] = self.object_cost(obj.type_name, states)
        return hit

    def subset_costs(
        self, obj: BenchObject
    ) -> tuple[tuple[str, ...], Mapping[frozenset[str], float]]:
        """``obj``'s admissible interventions, and its cost (:meth:`cost_fulfilled`) for every
        subset of them fulfilled (asked once per object pattern and run)."""
        hit = self._subsets.get(obj.pattern)
        if hit is None:
            affs = self.candidates_of(obj)
            table = {frozenset(subset): self.cost_fulfilled(obj, frozenset(subset))
                     for r in range(len(affs) + 1)
                     for subset in itertools.combinations(affs, r)}
            hit = self._subsets[obj.pattern] = (affs, table)
        return hit

    def intervention_costs(self, obj: BenchObject) -> tuple[tuple[str, float], ...]:
        """Per admissible intervention of ``obj``, in order: (affordance, ``obj``'s cost with
        it alone fulfilled) (once per object pattern and run)."""
        hit = self._alone.get(obj.pattern)
        if hit is None:
            affs, table = self.subset_costs(obj)
            hit = self._alone[obj.pattern] = tuple((a, table[frozenset((a,))]) for a in affs)
        return hit

    def interventions_of(self, obj: BenchObject) -> tuple[tuple[str, float, float], ...]:
        """:meth:`intervention_costs` with each intervention's :meth:`effort`: per admissible
        intervention of ``obj``, in order, (affordance, cost alone fulfilled, effort) (once
        per object pattern and run)."""
        hit = self._interventions.get(obj.pattern)
        if hit is None:
            hit = self._interventions[obj.pattern] = tuple(
                (a, c, self.effort(obj.type_name, a)) for a, c in self.intervention_costs(obj))
        return hit

    def object_cost(self, type_name: str, states: Mapping[str, int]) -> float:
        """The cost of entering a cell of an object of this type in these (0/1) states: the
        TBox cost rule, passable or not as the rules and the criterion conclude."""
        return self.concluded(type_name, states)[0]

    def candidates(self, type_name: str, states: Mapping[str, int]) -> tuple[str, ...]:
        """The admissible interventions the rules conclude for such an object, by output
        name, in the order of ``states``."""
        return self.concluded(type_name, states)[1]

    def effort(self, type_name: str, affordance: str) -> float:
        """The TBox intervention effort of h(x, a) for an object of ``type_name``."""
        hit = self._efforts.get((type_name, affordance))
        if hit is None:
            hit = self._efforts[(type_name, affordance)] = self.knowledge.vocabulary.effort(
                type_name, self.ontology_name(type_name, affordance))
        return hit


_TABLES: dict[tuple[object, ...], tuple[tuple[str, ...], Mapping[str, tuple[str, ...]]]] = {}


def _tables(profile: BenchProfile) -> tuple[tuple[str, ...], Mapping[str, tuple[str, ...]]]:
    key = (profile.knowledge.digest, profile.extra_types, tuple(profile.output_names.items()))
    hit = _TABLES.get(key)
    if hit is None:
        hit = _TABLES[key] = _build_tables(profile)
    return hit


def _build_tables(
    profile: BenchProfile,
) -> tuple[tuple[str, ...], Mapping[str, tuple[str, ...]]]:
    vocab = profile.knowledge.vocabulary
    types = list(REFERENCE_TYPES)
    if profile.extra_types:
        types += sorted(t for t, info in vocab.types.items() if t not in types and info.leaf)
    affordances = {
        t: tuple(profile.bench_name(t, a) for a in vocab.types[t].affordances) for t in types
    }
    return tuple(types), MappingProxyType(affordances)


# -- the reference's quirks ------------------------------------------------------------------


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


def affordnav_relation(robot: tuple[int, int], cell: tuple[int, int]) -> str:
    """affordnav's direction word (``scene.relations``) on (x, y), the robot facing east."""
    return direction_of((cell,), Robot(robot, ROBOT_HEADING))[0]


def affordnav_ranking(candidate: Candidate) -> tuple[object, ...]:
    """affordnav's ranking (``ranking.ranking_key``): U, hypothetical cost, effort, natural id."""
    return affordnav_ranking_key(candidate)


def natural_ranking(candidate: Candidate) -> tuple[object, ...]:
    """The reference's order with ids in natural order ("o2" < "o10")."""
    return (-candidate.utility, natural_key(candidate.object_id), candidate.affordance)


def _natural_id(text: str) -> object:
    return natural_key(text)


#: the reference calls the person's affordance "movable" (its published sentences say so);
#: the TBox admits only CanStepAside on a Person, so the outputs rename it
_PERSON_PAPER = FrozenDict({("person", "can_step_aside"): "movable"})

PAPER = BenchProfile(
    name="paper",
    ranking_key=paper_ranking_key,
    id_key=str,
    relation=paper_relation,
    tbox_profile="paper",
    output_names=_PERSON_PAPER,
)

AFFORDNAV = BenchProfile(
    name="affordnav",
    ranking_key=affordnav_ranking,
    id_key=_natural_id,
    relation=affordnav_relation,
    tbox_profile="affordnav",
    corridor_blockers=True,
    ontology_ranks=True,
    affordnav_sentences=True,
    extra_types=True,
)

#: the paper profile with one quirk fixed each (same draws, same world unless the cost changes)
VARIANTS: tuple[BenchProfile, ...] = (
    replace(PAPER, name="paper+natural_ids", ranking_key=natural_ranking, id_key=_natural_id),
    replace(PAPER, name="paper+step_aside", output_names=FrozenDict()),
    replace(PAPER, name="paper+cost_ties", ranking_key=affordnav_ranking, id_key=_natural_id),
    replace(PAPER, name="paper+corridor_blockers", corridor_blockers=True),
    replace(PAPER, name="paper+any_clearing", tbox_profile="affordnav"),
)

PROFILES: Mapping[str, BenchProfile] = MappingProxyType(
    {p.name: p for p in (PAPER, AFFORDNAV, *VARIANTS)}
)
#: the profiles the CLI offers by default (the variants are for the quirk table)
MAIN_PROFILES = (PAPER.name, AFFORDNAV.name)


def get_profile(name: str, kb: KnowledgeBase | None = None) -> BenchProfile:
    """The profile called ``name``, bound to ``kb`` (default: the bundled knowledge base);
    an UnknownName (a KeyError) names the known ones."""
    try:
        profile = PROFILES[name]
    except (KeyError, TypeError):  # TypeError: a name that is not hashable
        known = ", ".join(PROFILES)
        raise UnknownName("profile", f"unknown benchmark profile {name!r} (known: "
                                     f"{known})") from None
    return profile.bind(kb or bundled())

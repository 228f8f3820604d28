"""The TBox data affordnav reads: object types, affordances, cost profiles, efforts, landmarks.

This is the only module that reads TBox *data* (see docs/architecture.md). Everything comes
from ``ontology/affordnav.owl`` by direct triple access; there are no costs or labels in Python.
Names of types and affordances are the snake_case of the class local name
(``an:CanStepAside`` → ``"can_step_aside"``).
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from types import MappingProxyType

from rdflib import Graph, Literal, URIRef
from rdflib.namespace import RDF, RDFS, SKOS

from affordnav.knowledge import vocab
from affordnav.resources import tbox_path

ALL_FULFILLED = "all_affordances_fulfilled"
ANY_CLEARING_FULFILLED = "any_clearing_affordance_fulfilled"
_COMBINATIONS = {
    vocab.allAffordancesFulfilled: ALL_FULFILLED,
    vocab.anyClearingAffordanceFulfilled: ANY_CLEARING_FULFILLED,
}


# TBox terms that only this module uses (not in vocab.py)
EFFORT_RULE = vocab.EffortRule
APPLIES_TO_AFFORDANCE = vocab.appliesToAffordance


class TBoxError(ValueError):
    """The TBox lacks data affordnav needs (a broken installation or a bad edit in Protégé)."""


# -- names ---------------------------------------------------------------------------------


def snake_case(local_name: str) -> str:
    """``CanStepAside`` → ``can_step_aside``; ``GridMap`` → ``grid_map``."""
    spaced = re.sub(r"(?<=[a-z0-9])(?=[A-Z])|(?<=[A-Z])(?=[A-Z][a-z])", "_", local_name)
    return spaced.lower()


def local_name(iri: str) -> str:
    """The part of an IRI after the last ``#`` or ``/``."""
    return re.split(r"[#/]", str(iri))[-1]


def name_of(iri: str) -> str:
    """The Python/JSON name of a type or affordance class IRI."""
    return snake_case(local_name(iri))


# -- data classes --------------------------------------------------------------------------


@dataclass(frozen=True)
class AffordanceInfo:
    """An affordance class with its state names, verb forms and default effort."""

    name: str
    iri: str
    label: str
    verb: str
    past_participle: str
    fulfilled_label: str
    unfulfilled_label: str
    clears_passage: bool
    effort: float

    def state_label(self, fulfilled: bool) -> str:
        """The name of the state: ``"open"`` / ``"closed"`` for openable."""
        return self.fulfilled_label if fulfilled else self.unfulfilled_label


@dataclass(frozen=True)
class ObjectTypeInfo:
    """An object type (a subclass of an:SemanticObject) and the affordances it admits."""

    name: str
    iri: str
    label: str
    affordances: tuple[str, ...]


@dataclass(frozen=True)
class CostRule:
    """The cell costs of one object type in one profile (``math.inf`` = impassable)."""

    type_name: str
    iri: str
    blocked_cost: float
    cleared_cost: float
    clearing_affordances: tuple[str, ...]
    admitted_affordances: tuple[str, ...] = ()


@dataclass(frozen=True)
class CostProfile:
    """A cost profile: a passability criterion and a cost rule per object type."""

    name: str
    iri: str
    label: str
    combination: str
    is_default: bool
    rules: Mapping[str, CostRule]

    def rule(self, type_name: str) -> CostRule:
        try:
            return self.rules[type_name]
        except KeyError:
            raise KeyError(
                f"cost profile {self.name!r} has no cost rule for object type {type_name!r}"
            ) from None

    def is_passable(self, type_name: str, states: Mapping[str, bool]) -> bool:
        """Whether an object of this type with these affordance states clears its cells.

        ``states`` holds the object's own affordances. Under ``all_affordances_fulfilled``
        every one must be fulfilled (an object without affordances is never passable);
        under ``any_clearing_affordance_fulfilled`` one fulfilled clearing affordance suffices.
        """
        rule = self.rule(type_name)
        unknown = sorted(set(states) - set(rule.admitted_affordances))
        if unknown:
            raise ValueError(f"object type {type_name!r} does not admit affordances {unknown}")
        if self.combination == ALL_FULFILLED:
            return bool(states) and all(bool(s) for s in states.values())
        return any(bool(states.get(a, False)) for a in rule.clearing_affordances)

    def object_cost(self, type_name: str, states: Mapping[str, bool]) -> float:
        """The cost of entering a cell the object occupies."""
        rule = self.rule(type_name)
        return rule.cleared_cost if self.is_passable(type_name, states) else rule.blocked_cost


@dataclass(frozen=True)
class Vocabulary:
    """Everything the code needs from the TBox, keyed by snake_case names."""

    types: Mapping[str, ObjectTypeInfo]
    affordances: Mapping[str, AffordanceInfo]
    profiles: Mapping[str, CostProfile]
    default_profile: str
    landmarks: Mapping[str, str]
    efforts: Mapping[tuple[str, str], float]

    def profile(self, name: str | None = None) -> CostProfile:
        """The named profile, or the default one."""
        key = self.default_profile if name is None else name
        try:
            return self.profiles[key]
        except KeyError:
            known = ", ".join(sorted(self.profiles))
            raise KeyError(f"unknown cost profile {key!r} (known: {known})") from None

    def effort(self, type_name: str, affordance: str) -> float:
        """The intervention effort of fulfilling ``affordance`` on an object of ``type_name``."""
        if type_name not in self.types:
            raise KeyError(f"unknown object type {type_name!r}")
        if affordance not in self.types[type_name].affordances:
            raise KeyError(f"object type {type_name!r} does not admit affordance {affordance!r}")
        return self.efforts[(type_name, affordance)]

    def type_iri(self, name: str) -> str:
        return self.types[name].iri

    def affordance_iri(self, name: str) -> str:
        return self.affordances[name].iri

    def type_name(self, iri: str) -> str:
        """The name of an object type class IRI; ``KeyError`` if it is not a type."""
        for info in self.types.values():
            if info.iri == str(iri):
                return info.name
        raise KeyError(f"{iri} is not an object type of the TBox")

    def affordance_name(self, iri: str) -> str:
        """The name of an affordance class IRI; ``KeyError`` if it is not an affordance."""
        for info in self.affordances.values():
            if info.iri == str(iri):
                return info.name
        raise KeyError(f"{iri} is not an affordance class of the TBox")


# -- reading -------------------------------------------------------------------------------


@cache
def tbox_graph() -> Graph:
    """The bundled TBox as an rdflib Graph (parsed once; do not modify it)."""
    return _parse(tbox_path())


@cache
def load_vocabulary() -> Vocabulary:
    """The vocabulary of the bundled TBox (cached)."""
    return vocabulary_from_graph(tbox_graph())


def read_vocabulary(path: str | Path) -> Vocabulary:
    """The vocabulary of another TBox file (not cached), e.g. one edited in Protégé."""
    return vocabulary_from_graph(_parse(Path(path)))


#: a TBox file larger than this is refused unread (the bundled one is ~0.1 MiB)
MAX_TBOX_BYTES = 64 * 1024 * 1024


def _parse(path: Path) -> Graph:
    """The TBox file, read bounded and screened like a scene (``affordnav.inputs``)."""
    from affordnav.inputs.files import read_input
    from affordnav.inputs.rdfxml import parse_rdfxml

    data = read_input(path, limit=MAX_TBOX_BYTES, what="TBox", source=str(path))
    return parse_rdfxml(data, str(path), base=path.resolve().as_uri())


def vocabulary_from_graph(g: Graph) -> Vocabulary:
    """Build the vocabulary from a parsed TBox graph."""
    affordance_iris = _affordance_classes(g)
    affordances = {name_of(a): _affordance_info(g, a) for a in affordance_iris}
    types = _object_types(g, affordance_iris)
    efforts = _efforts(g, types, affordances)
    profiles = {p.name: p for p in _profiles(g, types, affordances)}
    defaults = [p.name for p in profiles.values() if p.is_default]
    if len(defaults) != 1:
        raise TBoxError(
            f"exactly one cost profile must have an:isDefaultProfile true, found {defaults}"
        )
    return Vocabulary(
        types=MappingProxyType(types),
        affordances=MappingProxyType(affordances),
        profiles=MappingProxyType(profiles),
        default_profile=defaults[0],
        landmarks=MappingProxyType(_landmarks(g)),
        efforts=MappingProxyType(efforts),
    )


def _text(g: Graph, subject: URIRef, prop: URIRef, required: bool = True) -> str:
    """An annotation's text, preferring English or untagged literals."""
    values = [o for o in g.objects(subject, prop) if isinstance(o, Literal)]
    values.sort(key=lambda lit: (lit.language not in (None, "en"), str(lit)))
    if values:
        return str(values[0])
    if required:
        raise TBoxError(f"{subject} lacks {local_name(prop)}")
    return ""


def _number(g: Graph, subject: URIRef, prop: URIRef) -> float | None:
    value = g.value(subject, prop)
    if value is None:
        return None
    if not isinstance(value, Literal):
        raise TBoxError(f"{subject} {local_name(prop)} must be a number, got {value}")
    try:
        number = float(value.toPython())
    except (TypeError, ValueError):
        raise TBoxError(f"{subject} {local_name(prop)} is not a number: {value!r}") from None
    if math.isnan(number):
        raise TBoxError(f"{subject} {local_name(prop)} is NaN")
    return number


def _boolean(g: Graph, subject: URIRef, prop: URIRef) -> bool | None:
    value = g.value(subject, prop)
    if value is None:
        return None
    python = value.toPython() if isinstance(value, Literal) else value
    if isinstance(python, bool):
        return python
    raise TBoxError(f"{subject} {local_name(prop)} must be an xsd:boolean, got {value!r}")


def _uris(nodes: Iterable[object]) -> list[URIRef]:
    """The IRIs among ``nodes`` (blank nodes and literals dropped), sorted."""
    return sorted({n for n in nodes if isinstance(n, URIRef)})


def _named_subclasses(g: Graph, root: URIRef) -> list[URIRef]:
    """Named classes below ``root`` by asserted rdfs:subClassOf, in a stable order."""
    below = g.transitive_subjects(RDFS.subClassOf, root)
    return [c for c in _uris(below) if c != root]


def _named_superclasses(g: Graph, cls: URIRef) -> Iterator[URIRef]:
    """``cls`` and its named ancestors, nearest first (breadth first)."""
    seen: set[URIRef] = set()
    frontier = [cls]
    while frontier:
        nxt: list[URIRef] = []
        for c in frontier:
            if c in seen:
                continue
            seen.add(c)
            yield c
            nxt.extend(o for o in g.objects(c, RDFS.subClassOf) if isinstance(o, URIRef))
        frontier = nxt


def _affordance_classes(g: Graph) -> list[URIRef]:
    """Affordance classes: named subclasses of an:Affordance that carry an:verb."""
    return [c for c in _named_subclasses(g, vocab.Affordance) if (c, vocab.verb, None) in g]


def _affordance_info(g: Graph, iri: URIRef) -> AffordanceInfo:
    effort = _number(g, iri, vocab.interventionEffort)
    if effort is None:
        raise TBoxError(f"affordance {iri} lacks an:interventionEffort")
    return AffordanceInfo(
        name=name_of(iri),
        iri=str(iri),
        label=_text(g, iri, RDFS.label),
        verb=_text(g, iri, vocab.verb),
        past_participle=_text(g, iri, vocab.pastParticiple),
        fulfilled_label=_text(g, iri, vocab.fulfilledStateLabel),
        unfulfilled_label=_text(g, iri, vocab.unfulfilledStateLabel),
        clears_passage=bool(_boolean(g, iri, vocab.clearsPassage)),
        effort=effort,
    )


def _admitted(g: Graph, cls: URIRef, affordance_iris: Iterable[URIRef]) -> tuple[str, ...]:
    known = set(affordance_iris)
    admitted: list[URIRef] = []
    for c in _named_superclasses(g, cls):
        for a in g.objects(c, vocab.admitsAffordance):
            if not isinstance(a, URIRef) or a not in known:
                raise TBoxError(f"{c} admits {a}, which is not an affordance class")
            if a not in admitted:
                admitted.append(a)
    return tuple(name_of(a) for a in sorted(admitted))


def _object_types(g: Graph, affordance_iris: list[URIRef]) -> dict[str, ObjectTypeInfo]:
    """Object types: named subclasses of an:SemanticObject admitting at least one affordance."""
    types: dict[str, ObjectTypeInfo] = {}
    for cls in _named_subclasses(g, vocab.SemanticObject):
        admitted = _admitted(g, cls, affordance_iris)
        if admitted:
            types[name_of(cls)] = ObjectTypeInfo(
                name=name_of(cls),
                iri=str(cls),
                label=_text(g, cls, RDFS.label),
                affordances=admitted,
            )
    return types


def _nearest(g: Graph, type_iri: str, by_type: Mapping[URIRef, object]) -> object | None:
    for c in _named_superclasses(g, URIRef(type_iri)):
        if c in by_type:
            return by_type[c]
    return None


def _efforts(
    g: Graph, types: Mapping[str, ObjectTypeInfo], affordances: Mapping[str, AffordanceInfo]
) -> dict[tuple[str, str], float]:
    overrides: dict[URIRef, dict[str, float]] = {}
    for rule in _uris(g.subjects(RDF.type, EFFORT_RULE)):
        t, target = g.value(rule, vocab.appliesToType), g.value(rule, APPLIES_TO_AFFORDANCE)
        value = _number(g, rule, vocab.interventionEffort)
        if not isinstance(t, URIRef) or not isinstance(target, URIRef) or value is None:
            raise TBoxError(
                f"effort rule {rule} needs appliesToType, appliesToAffordance, interventionEffort"
            )
        overrides.setdefault(t, {})[name_of(target)] = value
    efforts: dict[tuple[str, str], float] = {}
    for info in types.values():
        for a in info.affordances:
            value = affordances[a].effort
            for c in _named_superclasses(g, URIRef(info.iri)):
                if a in overrides.get(c, {}):
                    value = overrides[c][a]
                    break
            efforts[(info.name, a)] = value
    return efforts


def _profiles(
    g: Graph, types: Mapping[str, ObjectTypeInfo], affordances: Mapping[str, AffordanceInfo]
) -> Iterator[CostProfile]:
    default_clearing = tuple(a for a, info in affordances.items() if info.clears_passage)
    for profile in _uris(g.subjects(RDF.type, vocab.CostProfile)):
        criterion = g.value(profile, vocab.combination)
        combination = _COMBINATIONS.get(criterion) if isinstance(criterion, URIRef) else None
        if combination is None:
            raise TBoxError(f"cost profile {profile} needs an:combination with a known criterion")
        by_type: dict[URIRef, CostRule] = {}
        for rule in _uris(g.subjects(vocab.inProfile, profile)):
            t = g.value(rule, vocab.appliesToType)
            blocked = _blocked_cost(g, rule)
            cleared = _number(g, rule, vocab.clearedCost)
            if not isinstance(t, URIRef) or cleared is None:
                raise TBoxError(f"cost rule {rule} needs appliesToType and clearedCost")
            if not (0 < cleared < math.inf) or blocked <= 0:
                raise TBoxError(f"cost rule {rule}: costs must be finite numbers > 0")
            clearing = tuple(name_of(a) for a in _uris(g.objects(rule, vocab.clearingAffordance)))
            by_type[t] = CostRule(name_of(t), str(rule), blocked, cleared, clearing)
        rules: dict[str, CostRule] = {}
        for info in types.values():
            found = _nearest(g, info.iri, by_type)
            if isinstance(found, CostRule):
                clearing = found.clearing_affordances or default_clearing
                clearing = tuple(a for a in clearing if a in info.affordances)
                rules[info.name] = CostRule(
                    info.name,
                    found.iri,
                    found.blocked_cost,
                    found.cleared_cost,
                    clearing,
                    info.affordances,
                )
        yield CostProfile(
            name=name_of(profile),
            iri=str(profile),
            label=_text(g, profile, RDFS.label),
            combination=combination,
            is_default=bool(_boolean(g, profile, vocab.isDefaultProfile)),
            rules=MappingProxyType(rules),
        )


def _blocked_cost(g: Graph, rule: URIRef) -> float:
    """The rule's blocked cost: its finite an:blockedCost, or ``math.inf`` when it states
    an:impassableWhileBlocked true (the TBox writes no infinite literal)."""
    impassable = bool(_boolean(g, rule, vocab.impassableWhileBlocked))
    blocked = _number(g, rule, vocab.blockedCost)
    if impassable and blocked is not None:
        raise TBoxError(
            f"cost rule {rule} states both blockedCost and impassableWhileBlocked true; "
            "keep one"
        )
    if impassable:
        return math.inf
    if blocked is None:
        raise TBoxError(f"cost rule {rule} needs blockedCost or impassableWhileBlocked true")
    if math.isinf(blocked):
        raise TBoxError(
            f"cost rule {rule}: blockedCost must be finite; write impassableWhileBlocked true "
            "for an impassable object"
        )
    return blocked


def _landmarks(g: Graph) -> dict[str, str]:
    """Landmark classes below an:Landmark, keyed by their rdfs:label."""
    return {_text(g, c, RDFS.label): str(c) for c in _named_subclasses(g, vocab.Landmark)}


def definition(iri: str) -> str:
    """The skos:definition of a TBox term (empty if it has none)."""
    return _text(tbox_graph(), URIRef(iri), SKOS.definition, required=False)

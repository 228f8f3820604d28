"""The TBox data affordnav reads: object types, affordances, cost profiles, efforts, landmarks,
the words and bounds of the spatial relations.

This is the only module that reads TBox *data* (see docs/architecture.md). Everything comes
from the TBox graph by direct triple access; there are no costs, labels or type tables in
Python. Names of types and affordances are the snake_case of the class local name
(``an:CanStepAside`` → ``"can_step_aside"``).

What an object's affordance states *mean* — whether it is passable, which of its affordances
are intervention candidates — is not read here: the SWRL rules and the passability queries
decide it (``affordnav.reasoning``). A cost profile only says what a passable and a blocked
object of each type cost.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import re
from collections.abc import Callable, Iterable, Iterator, Mapping
from pathlib import Path

from rdflib import Graph, Literal, URIRef
from rdflib.namespace import OWL, RDF, RDFS, SKOS

from affordnav.errors import TBoxError
from affordnav.knowledge import vocab
from affordnav.knowledge.frozen import FrozenDict
from affordnav.knowledge.model import (
    AffordanceInfo,
    CostProfile,
    CostRule,
    ObjectTypeInfo,
    PassabilityCriterion,
    SpatialRelations,
    Vocabulary,
    local_name,
    name_of,
)

#: the prefixes a TBox message shortens IRIs with (as Protégé shows them)
_PREFIXES = (("an:", str(vocab.AN)), ("rdfs:", str(RDFS)), ("skos:", str(SKOS)),
             ("owl:", str(OWL)), ("rdf:", str(RDF)))


def _curie(iri: object) -> str:
    text = str(iri)
    for prefix, namespace in _PREFIXES:
        local = text[len(namespace):]
        if text.startswith(namespace) and re.fullmatch(r"[A-Za-z_][\w.-]*", local):
            return prefix + local
    return f"<{text}>"


# -- reading -------------------------------------------------------------------------------


#: a TBox file larger than this is refused unread (the bundled one is ~0.1 MiB)
MAX_TBOX_BYTES = 32 * 1024 * 1024
#: the markers an:displayMarker may name: matplotlib's filled markers, which ``render`` draws
#: with a black edge (the drawing engine's vocabulary, not domain knowledge)
DISPLAY_MARKERS = ("o", "v", "^", "<", ">", "8", "s", "p", "*", "h", "H", "D", "d", "P", "X")
_COLOUR = re.compile(r"#[0-9A-Fa-f]{6}")


def parse_tbox(path: str | Path) -> Graph:
    """Parse a TBox file (RDF/XML) into a graph; a one-line TBoxError if it cannot be read."""
    from affordnav.errors import SceneError
    from affordnav.inputs.files import read_input
    from affordnav.inputs.rdfxml import parse_rdfxml

    p = Path(path)  # read bounded and screened like a scene (affordnav.inputs)
    try:
        data = read_input(p, limit=MAX_TBOX_BYTES, what="TBox", source=str(p))
        return parse_rdfxml(data, str(p), base=p.resolve().as_uri())
    except SceneError as exc:
        raise TBoxError(str(p), "file", exc.reason) from None


def check_not_an_extension(g: Graph, source: str) -> None:
    """Refuse a graph that imports the affordnav ontology without being it: an extension
    module or a scene given as the TBox. Its defects would be reported as the TBox's missing
    data (no default profile, ...), and the files written with it would name it as the TBox,
    so say what is wrong instead. (A TBox that imports modules is read with them:
    ``knowledge/imports.py``; a module may import the TBox it extends.)"""
    iri = URIRef(vocab.ONTOLOGY_IRI)
    if (None, OWL.imports, iri) in g and (iri, RDF.type, OWL.Ontology) not in g:
        raise TBoxError(source, "owl:imports",
                        f"imports <{vocab.ONTOLOGY_IRI}> without being it: give the TBox itself "
                        "(a copy of ontology/affordnav.owl with your edits, which may import "
                        "your modules, or your ontology merged with it)")


def vocabulary_from_graph(g: Graph, source: str = "<TBox>") -> Vocabulary:
    """Build the vocabulary from a parsed TBox graph; ``source`` names it in errors."""
    check_not_an_extension(g, source)
    r = _Reader(g, source)
    affordance_iris = r.affordance_classes()
    affordances = {name_of(a): r.affordance_info(a) for a in affordance_iris}
    types = r.object_types(affordance_iris)
    efforts = r.efforts(types, affordances)
    profiles = {p.name: p for p in r.profiles(types)}
    defaults = [p.name for p in profiles.values() if p.is_default]
    if len(defaults) != 1:
        raise TBoxError(
            source, "an:isDefaultProfile",
            f"exactly one cost profile must be the default, found {len(defaults)}"
            + (f" ({', '.join(sorted(defaults))})" if defaults else ""),
        )
    return Vocabulary(
        types=FrozenDict(types),
        affordances=FrozenDict(affordances),
        profiles=FrozenDict(profiles),
        default_profile=defaults[0],
        landmarks=FrozenDict(r.landmarks()),
        efforts=FrozenDict(efforts),
        definitions=FrozenDict(r.definitions()),
        relations=r.relations(),
    )


def _english_rank(language: str | None) -> int:
    """How English a language tag is, best first: untagged or ``en`` (in any case, as
    language tags are compared), then a regional English (``en-GB``, ``en-US``), then any
    other language: a translation beside the English text (``"Schrank"@de``) is never the
    word the robot says."""
    tag = (language or "en").lower()
    return 0 if tag == "en" else 1 if tag.startswith("en-") else 2


class _Reader:
    """Typed access to the TBox graph; every defect is a TBoxError naming the term."""

    def __init__(self, g: Graph, source: str) -> None:
        self.g = g
        self.source = source

    def fail(self, term: object, reason: str) -> TBoxError:
        return TBoxError(self.source, _curie(term), reason)

    def text(self, subject: URIRef, prop: URIRef, required: bool = True) -> str:
        """An annotation's text, preferring English or untagged literals."""
        values = [o for o in self.g.objects(subject, prop) if isinstance(o, Literal)]
        values.sort(key=lambda lit: (_english_rank(lit.language), str(lit)))
        if values:
            return str(values[0])
        if required:
            raise self.fail(subject, f"lacks {_curie(prop)}")
        return ""

    def one(self, subject: URIRef, prop: URIRef) -> object | None:
        """The value of a property a term states once (a type, a cost, a switch): None if
        unstated, a TBoxError naming both if it has two (Protégé adds a value beside the old
        one as readily as it replaces it, and rdflib would pick one of them at random)."""
        values = list(dict.fromkeys(self.g.objects(subject, prop)))
        if len(values) > 1:
            shown = ", ".join(sorted(
                _curie(v) if isinstance(v, URIRef) else repr(str(v)[:40]) for v in values))
            raise self.fail(subject, f"has {len(values)} values of {_curie(prop)} ({shown}); "
                                     "it takes one")
        return values[0] if values else None

    def number(self, subject: URIRef, prop: URIRef) -> float | None:
        value = self.one(subject, prop)
        if value is None:
            return None
        if not isinstance(value, Literal):
            raise self.fail(subject, f"{_curie(prop)} must be a number, found <{value}>")
        try:
            number = float(value.toPython())
        except (TypeError, ValueError, OverflowError):
            raise self.fail(subject, f"{_curie(prop)} is not a number: {str(value)[:40]!r}") \
                from None
        if math.isnan(number):
            raise self.fail(subject, f"{_curie(prop)} is NaN")
        return number

    def boolean(self, subject: URIRef, prop: URIRef) -> bool | None:
        value = self.one(subject, prop)
        if value is None:
            return None
        python = value.toPython() if isinstance(value, Literal) else value
        if isinstance(python, bool) and not (isinstance(value, Literal) and value.ill_typed):
            return python  # (rdflib reads an ill-typed "yes"^^xsd:boolean as False)
        found = ("an ill-typed xsd:boolean" if isinstance(value, Literal) and value.ill_typed
                 else repr(str(value)))
        raise self.fail(subject, f"{_curie(prop)} must be an xsd:boolean (true or false), found "
                                 f"{found}")

    @staticmethod
    def uris(nodes: Iterable[object]) -> list[URIRef]:
        """The IRIs among ``nodes`` (blank nodes and literals dropped), sorted."""
        return sorted({n for n in nodes if isinstance(n, URIRef)})

    def named_subclasses(self, root: URIRef) -> list[URIRef]:
        """Named classes below ``root`` by asserted rdfs:subClassOf, in a stable order."""
        below = self.g.transitive_subjects(RDFS.subClassOf, root)
        return [c for c in self.uris(below) if c != root]

    def named_superclasses(self, cls: URIRef) -> Iterator[URIRef]:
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
                nxt.extend(o for o in self.g.objects(c, RDFS.subClassOf) if isinstance(o, URIRef))
            frontier = nxt

    # -- affordances and types ---------------------------------------------------------------

    def affordance_classes(self) -> list[URIRef]:
        """Affordance classes: named subclasses of an:Affordance that carry an:verb."""
        return [c for c in self.named_subclasses(vocab.Affordance)
                if (c, vocab.verb, None) in self.g]

    def affordance_info(self, iri: URIRef) -> AffordanceInfo:
        effort = self.number(iri, vocab.interventionEffort)
        if effort is None:
            raise self.fail(iri, "lacks an:interventionEffort")
        if not (0 <= effort < math.inf):
            raise self.fail(iri, "an:interventionEffort must be a finite number >= 0")
        return AffordanceInfo(
            name=name_of(iri),
            iri=str(iri),
            label=self.text(iri, RDFS.label),
            verb=self.text(iri, vocab.verb),
            past_participle=self.text(iri, vocab.pastParticiple),
            fulfilled_label=self.text(iri, vocab.fulfilledStateLabel),
            unfulfilled_label=self.text(iri, vocab.unfulfilledStateLabel),
            effort=effort,
            performed_by_object=bool(self.boolean(iri, vocab.performedByObject)),
        )

    def admitted(self, cls: URIRef, affordance_iris: Iterable[URIRef]) -> tuple[str, ...]:
        known = set(affordance_iris)
        admitted: list[URIRef] = []
        for c in self.named_superclasses(cls):
            for a in self.g.objects(c, vocab.admitsAffordance):
                if not isinstance(a, URIRef) or a not in known:
                    raise self.fail(c, f"admits {_curie(a)}, which is not an affordance class "
                                       "(a subclass of an:Affordance with an:verb)")
                if a not in admitted:
                    admitted.append(a)
        return tuple(name_of(a) for a in sorted(admitted))

    def object_types(self, affordance_iris: list[URIRef]) -> dict[str, ObjectTypeInfo]:
        """Object types: named subclasses of an:SemanticObject admitting an affordance."""
        types: dict[str, ObjectTypeInfo] = {}
        for cls in self.named_subclasses(vocab.SemanticObject):
            admitted = self.admitted(cls, affordance_iris)
            if admitted:
                name = name_of(cls)
                if name in types:
                    raise self.fail(cls, f"has the same name {name!r} as <{types[name].iri}>")
                types[name] = ObjectTypeInfo(
                    name=name, iri=str(cls), label=self.text(cls, RDFS.label),
                    affordances=admitted,
                    colour=self.display(cls, vocab.displayColour, _COLOUR.fullmatch,
                                        'a colour written "#rrggbb"'),
                    marker=self.display(cls, vocab.displayMarker, DISPLAY_MARKERS.__contains__,
                                        f"one of the markers {' '.join(DISPLAY_MARKERS)}"),
                )
        iris = {URIRef(info.iri) for info in types.values()}
        names = {URIRef(info.iri): name for name, info in types.items()}
        for name, info in list(types.items()):
            subtypes = set(self.g.subjects(RDFS.subClassOf, URIRef(info.iri))) & iris
            supertypes = tuple(sorted(
                names[c] for c in self.named_superclasses(URIRef(info.iri))
                if c in names and c != URIRef(info.iri)))
            types[name] = dataclasses.replace(info, leaf=not subtypes - {URIRef(info.iri)},
                                              supertypes=supertypes)
        return types

    def display(self, cls: URIRef, prop: URIRef, valid: Callable[[str], object],
                what: str) -> str | None:
        """How ``render`` draws a type: ``prop`` of its nearest class that has one."""
        for c in self.named_superclasses(cls):
            values = list(self.g.objects(c, prop))
            if not values:
                continue
            if len(values) > 1:
                raise self.fail(c, f"has {len(values)} values of {_curie(prop)} (at most one)")
            value = values[0]
            if not isinstance(value, Literal) or not valid(str(value)):
                raise self.fail(c, f"{_curie(prop)} must be {what}, found {str(value)[:40]!r}")
            return str(value)
        return None

    def nearest(self, type_iri: str, by_type: Mapping[URIRef, object]) -> object | None:
        for c in self.named_superclasses(URIRef(type_iri)):
            if c in by_type:
                return by_type[c]
        return None

    def efforts(
        self, types: Mapping[str, ObjectTypeInfo], affordances: Mapping[str, AffordanceInfo]
    ) -> dict[tuple[str, str], float]:
        overrides: dict[URIRef, dict[str, float]] = {}
        for rule in self.uris(self.g.subjects(RDF.type, vocab.EffortRule)):
            t = self.one(rule, vocab.appliesToType)
            target = self.one(rule, vocab.appliesToAffordance)
            value = self.number(rule, vocab.interventionEffort)
            if not isinstance(t, URIRef) or not isinstance(target, URIRef) or value is None:
                raise self.fail(rule, "an effort rule needs an:appliesToType, "
                                      "an:appliesToAffordance and an:interventionEffort")
            if not (0 <= value < math.inf):
                raise self.fail(rule, "an:interventionEffort must be a finite number >= 0")
            overrides.setdefault(t, {})[name_of(target)] = value
        efforts: dict[tuple[str, str], float] = {}
        for info in types.values():
            for a in info.affordances:
                value = affordances[a].effort
                for c in self.named_superclasses(URIRef(info.iri)):
                    if a in overrides.get(c, {}):
                        value = overrides[c][a]
                        break
                efforts[(info.name, a)] = value
        return efforts

    # -- cost profiles ------------------------------------------------------------------------

    def blocked_cost(self, rule: URIRef) -> float:
        """The rule's blocked cost: its finite an:blockedCost, or ``math.inf`` when it states
        an:impassableWhileBlocked true (the TBox writes no infinite literal)."""
        impassable = bool(self.boolean(rule, vocab.impassableWhileBlocked))
        blocked = self.number(rule, vocab.blockedCost)
        if impassable and blocked is not None:
            raise self.fail(rule, "states both blockedCost and impassableWhileBlocked true; "
                                  "keep one")
        if impassable:
            return math.inf
        if blocked is None:
            raise self.fail(rule, "needs an:blockedCost or an:impassableWhileBlocked true")
        if math.isinf(blocked):
            raise self.fail(rule, "an:blockedCost must be finite; write impassableWhileBlocked "
                                  "true for an impassable object")
        return blocked

    def criterion(self, profile: URIRef) -> PassabilityCriterion:
        node = self.one(profile, vocab.combination)
        if not isinstance(node, URIRef):
            raise self.fail(profile, "needs an:combination naming a passability criterion")
        klass = self.one(node, vocab.passableClass)
        query = self.one(node, vocab.passabilityQuery)
        if (klass is None) == (query is None):
            raise self.fail(node, "a passability criterion needs exactly one of "
                                  "an:passableClass and an:passabilityQuery")
        if klass is not None and not isinstance(klass, URIRef):
            raise self.fail(node, "an:passableClass must be a class IRI")
        if query is not None and not re.fullmatch(r"[a-z0-9][a-z0-9-]*", str(query)):
            raise self.fail(node, "an:passabilityQuery must name a bundled query "
                                  "(letters, digits and '-')")
        return PassabilityCriterion(
            name=name_of(node), iri=str(node), label=self.text(node, RDFS.label),
            passable_class=str(klass) if klass is not None else None,
            query=str(query) if query is not None else None,
        )

    def profiles(self, types: Mapping[str, ObjectTypeInfo]) -> Iterator[CostProfile]:
        for profile in self.uris(self.g.subjects(RDF.type, vocab.CostProfile)):
            criterion = self.criterion(profile)
            free = self.number(profile, vocab.freeCellCost)
            if free is None or not (0 < free < math.inf):
                raise self.fail(profile, "needs an:freeCellCost, a finite number > 0")
            by_type: dict[URIRef, CostRule] = {}
            for rule in self.uris(self.g.subjects(vocab.inProfile, profile)):
                t = self.one(rule, vocab.appliesToType)
                cleared = self.number(rule, vocab.clearedCost)
                if not isinstance(t, URIRef) or cleared is None:
                    raise self.fail(rule, "a cost rule needs an:appliesToType and an:clearedCost")
                blocked = self.blocked_cost(rule)
                if not (0 < cleared < math.inf) or blocked <= 0:
                    raise self.fail(rule, "costs must be finite numbers > 0")
                if t in by_type:
                    raise self.fail(rule, f"is a second cost rule for {_curie(t)} in this "
                                          "profile")
                by_type[t] = CostRule(name_of(t), str(rule), blocked, cleared)
            rules: dict[str, CostRule] = {}
            for info in types.values():
                found = self.nearest(info.iri, by_type)
                if not isinstance(found, CostRule):
                    raise self.fail(URIRef(info.iri), f"has no cost rule in profile "
                                                      f"{_curie(profile)} (nor does a supertype)")
                rules[info.name] = CostRule(
                    info.name, found.iri, found.blocked_cost, found.cleared_cost
                )
            yield CostProfile(
                name=name_of(profile),
                iri=str(profile),
                label=self.text(profile, RDFS.label),
                criterion=criterion,
                is_default=bool(self.boolean(profile, vocab.isDefaultProfile)),
                free_cell_cost=free,
                rules=FrozenDict(rules),
            )

    # -- the rest -----------------------------------------------------------------------------

    def landmarks(self) -> dict[str, str]:
        """Landmark classes below an:Landmark, keyed by their rdfs:label."""
        return {self.text(c, RDFS.label): str(c) for c in self.named_subclasses(vocab.Landmark)}

    def relations(self) -> SpatialRelations:
        """The four directions the relation engine tells apart (``scene.relations``: quarter
        planes around the heading), each an an:DirectionRelation individual with its
        an:phrase; the an:DistanceRelation individuals, each with an:maxDistanceToRobot but
        one (the relation beyond them all)."""
        phrases: dict[str, str] = {}
        for d in vocab.DIRECTIONS:
            if (d, RDF.type, vocab.DirectionRelation) not in self.g:
                raise self.fail(d, "must be an an:DirectionRelation individual (the relation "
                                   "engine computes front, behind, left and right)")
            phrases[local_name(str(d))] = self.text(d, vocab.phrase)
        bounded: list[tuple[float, str]] = []
        beyond: list[str] = []
        for d in self.uris(self.g.subjects(RDF.type, vocab.DistanceRelation)):
            bound = self.number(d, vocab.maxDistanceToRobot)
            if bound is None:
                beyond.append(local_name(str(d)))
            elif not 0.0 <= bound < math.inf:
                raise self.fail(d, "an:maxDistanceToRobot must be a finite number of cells "
                                   f"(0 or more), found {bound:g}")
            else:
                bounded.append((bound, local_name(str(d))))
        if len(beyond) != 1:
            raise TBoxError(self.source, "an:maxDistanceToRobot",
                            "exactly one an:DistanceRelation individual must have no bound "
                            f"(the one beyond all others), found {len(beyond)}"
                            + (f" ({', '.join(sorted(beyond))})" if beyond else ""))
        bounded.sort()
        for (b1, n1), (b2, n2) in itertools.pairwise(bounded):
            if b1 == b2:
                raise TBoxError(self.source, f"an:{n1}, an:{n2}",
                                f"two distance relations end at the same distance ({b1:g})")
        return SpatialRelations(
            phrases=FrozenDict(phrases),
            distances=tuple((n, b) for b, n in bounded) + ((beyond[0], math.inf),),
        )

    def definitions(self) -> dict[str, str]:
        out: dict[str, str] = {}
        for s in self.uris(self.g.subjects(SKOS.definition, None)):
            out[str(s)] = self.text(s, SKOS.definition)
        return out

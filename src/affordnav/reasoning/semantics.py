"""What the rules and queries conclude about one object, by its type and affordance states.

The explainer asks, for every hypothetical change h(x, a), "would x be passable with a
fulfilled?" — a question about a scene that does not exist. Asking the rule engine and the
passability query on a changed copy of the ABox for every candidate would be exact but slow;
instead this module asks them once per *object pattern* (a type and the states of the
affordances present) and keeps the answers:

- ``candidates``: the affordances the candidate query returns as admissible interventions
  (the rules' ``an:InterventionCandidate`` conclusions, filtered by what the type admits);
- ``passable``: per cost profile, whether the profile's criterion holds (its
  ``an:passableClass`` concluded by the rules, or its ``an:passabilityQuery`` answered).

The answers come from running the real engines — :func:`affordnav.reasoning.rules.infer`
(native or Pellet), :func:`~affordnav.reasoning.candidates.admissible_candidates`,
:func:`~affordnav.reasoning.passability.passable_objects` — on an ABox written by the scene
writer that holds one object per pattern. That is exact as long as an object's conclusions
depend only on its own type and states; :func:`check_object_local` proves that of the rule
program before anything is tabulated (a TBoxError names the rule otherwise), and a test
compares the table with full inference on random scenes.

For the native engine the table over every pattern of every type is computed once per
knowledge base and cached with it (``KnowledgeBase.derived``), so a fast path needs neither
rdflib nor the engines at run time.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

from affordnav.errors import TBoxError
from affordnav.knowledge.base import KnowledgeBase
from affordnav.knowledge.frozen import FrozenDict
from affordnav.knowledge.model import CostProfile

if TYPE_CHECKING:
    from rdflib import Graph
    from rdflib.term import Node

    from affordnav.knowledge.rules import RuleProgram
    from affordnav.knowledge.swrl import Rule
    from affordnav.scene.model import Scene, SceneObject

#: patterns per type computed ahead of use; a type with more (many affordances) is tabulated
#: lazily, pattern by pattern, as scenes need them
MAX_EAGER_PATTERNS = 729
Reasoner = str  # "native" | "pellet" (reasoning.rules.Reasoner)


@dataclass(frozen=True, order=True)
class Pattern:
    """An object as the rules see it: its type and the states of its affordances."""

    type_name: str
    states: tuple[tuple[str, bool], ...]

    @staticmethod
    def of(type_name: str, states: Mapping[str, bool]) -> Pattern:
        return Pattern(type_name, tuple(sorted((a, bool(s)) for a, s in states.items())))

    def with_fulfilled(self, affordance: str) -> Pattern:
        """This pattern after h(x, a): ``affordance`` fulfilled."""
        states = dict(self.states)
        states[affordance] = True
        return Pattern.of(self.type_name, states)


@dataclass(frozen=True)
class Conclusions:
    """What the engines concluded for one pattern."""

    #: admissible interventions: affordance names, sorted
    candidates: tuple[str, ...]
    #: profile name → passable under that profile
    passable: Mapping[str, bool]


# -- locality ------------------------------------------------------------------------------


def check_object_local(program: RuleProgram, source: str) -> None:
    """A TBoxError unless every rule concludes about one object from that object's type, its
    affordances and their states alone (plus its membership of the scene).

    Allowed body atoms: class atoms; ``hasAffordance``/``affordanceOf``/``hasObject`` between
    variables; ``fulfilled`` data atoms. Every variable must be joined to one object variable
    through them, and no head atom may be about the scene individual.
    """
    from affordnav.knowledge import vocab
    from affordnav.knowledge.swrl import ClassAtom, DataPropertyAtom, ObjectPropertyAtom, Var

    local_links = frozenset({vocab.hasAffordance, vocab.affordanceOf, vocab.hasObject})
    local_data = frozenset({vocab.fulfilled})
    for rule in program.rules:
        _check_no_named_individual(rule, source)
        objects: set[Var] = set()
        scenes: set[Var] = set()
        edges: dict[Var, set[Var]] = {}
        variables = rule.body_variables()
        for atom in rule.body:
            if isinstance(atom, ClassAtom):
                continue
            if isinstance(atom, DataPropertyAtom) and atom.prop in local_data:
                continue
            if isinstance(atom, ObjectPropertyAtom) and atom.prop in local_links and all(
                isinstance(t, Var) for t in (atom.subject, atom.object)
            ):
                s, o = atom.subject, atom.object
                assert isinstance(s, Var) and isinstance(o, Var)
                edges.setdefault(s, set()).add(o)
                edges.setdefault(o, set()).add(s)
                if atom.prop == vocab.hasAffordance:
                    objects.add(s)
                elif atom.prop == vocab.affordanceOf:
                    objects.add(o)
                else:
                    objects.add(o)
                    scenes.add(s)
                continue
            raise TBoxError(
                source, f"SWRL rule {rule.name}",
                f"uses {_describe(atom)}: affordnav costs a hypothetical change from the "
                "object's type and affordance states alone, so a rule may only read those "
                "(class atoms, hasAffordance/affordanceOf/hasObject, fulfilled); docs/rules.md",
            )
        if len(objects) > 1:
            raise TBoxError(source, f"SWRL rule {rule.name}",
                            "joins two objects; a rule may conclude about one object from "
                            "that object alone (docs/rules.md)")
        if variables and objects:
            seen, frontier = set(objects), list(objects)
            while frontier:
                for nxt in edges.get(frontier.pop(), ()):
                    if nxt not in seen:
                        seen.add(nxt)
                        frontier.append(nxt)
            if variables - seen:
                names = ", ".join(sorted(map(str, variables - seen)))
                raise TBoxError(source, f"SWRL rule {rule.name}",
                                f"variable(s) {names} are not tied to the object")
        elif len(variables) > 1:
            raise TBoxError(source, f"SWRL rule {rule.name}",
                            "relates several individuals that are not one object and its "
                            "affordances")
        if scenes & rule.head_variables():
            raise TBoxError(source, f"SWRL rule {rule.name}",
                            "concludes about the scene individual, not an object")


def _check_no_named_individual(rule: Rule, source: str) -> None:
    """A TBoxError if an atom of ``rule`` names an individual: ``Flagged(an:front)`` is one
    fact shared by every object, so a rule concluding it from one object and another reading
    it would pass a conclusion from object to object (the table, computed over all patterns
    at once, made a closed door passable that the engine left closed)."""
    from rdflib import URIRef

    from affordnav.knowledge.swrl import atom_terms

    for atom in rule.body + rule.head:
        named = [t for t in atom_terms(atom) if isinstance(t, URIRef)]
        if named:
            raise TBoxError(
                source, f"SWRL rule {rule.name}",
                f"names the individual <{named[0]}> in {_describe(atom)}: a fact about a named "
                "individual is shared by every object, so a rule may only use variables for "
                "the object, its affordances and the scene (docs/rules.md)",
            )


def _describe(atom: object) -> str:
    from affordnav.knowledge.swrl import format_atom

    return format_atom(atom)  # type: ignore[arg-type]


# -- computing conclusions -----------------------------------------------------------------


def _all_patterns(kb: KnowledgeBase) -> list[Pattern]:
    """Every pattern of every type: each non-empty subset of its admitted affordances (an
    incomplete description drops some) in every combination of states."""
    out: list[Pattern] = []
    for info in kb.vocabulary.types.values():
        affs = info.affordances
        if 3 ** len(affs) > MAX_EAGER_PATTERNS:
            continue
        for k in range(1, len(affs) + 1):
            for subset in itertools.combinations(affs, k):
                for states in itertools.product((False, True), repeat=k):
                    out.append(Pattern(info.name, tuple(zip(subset, states, strict=True))))
    return out


def pattern_scene(patterns: Sequence[Pattern]) -> Scene:
    """A one-row scene with one object per pattern (ids ``pattern_<i>``): what the engines
    are asked about when patterns are tabulated."""
    import numpy as np

    from affordnav.scene.model import GridMap, Robot, Scene, SceneObject, Task

    objects = tuple(
        SceneObject(f"pattern_{i}", p.type_name, ((i + 1, 0),), dict(p.states))
        for i, p in enumerate(patterns)
    )
    return Scene(GridMap(np.zeros((1, len(patterns) + 1), dtype=bool)), Robot((0, 0)),
                 Task((0, 0), (0, 0), "patterns"), objects, 0, "object-patterns")


def conclude(
    kb: KnowledgeBase, patterns: Iterable[Pattern], reasoner: Reasoner = "native"
) -> dict[Pattern, Conclusions]:
    """Run the rules, the candidate query and every profile's passability criterion on one
    ABox holding one object per pattern, and read each pattern's conclusions back."""
    from affordnav.reasoning.candidates import admissible_candidates
    from affordnav.reasoning.passability import passable_objects
    from affordnav.reasoning.rules import infer
    from affordnav.scene.owl_io import object_local_name, scene_iri, scene_to_graph

    todo = sorted(set(patterns))
    if not todo:
        return {}
    check_object_local(kb.rules, kb.source)
    scene = pattern_scene(todo)
    objects = scene.objects
    abox = scene_to_graph(scene, kb)
    inferred = infer(abox, kb, reasoner, source="object patterns")  # type: ignore[arg-type]
    by_id: dict[str, list[str]] = {}
    for pair in admissible_candidates(abox, inferred, kb):
        by_id.setdefault(pair.object_id, []).append(pair.affordance)
    ns = scene_iri(scene) + "#"
    passable = {
        profile.name: passable_objects(abox, inferred, kb, profile)
        for profile in kb.vocabulary.profiles.values()
    }
    out: dict[Pattern, Conclusions] = {}
    for obj, pattern in zip(objects, todo, strict=True):
        iri = ns + object_local_name(obj.id)
        out[pattern] = Conclusions(
            candidates=tuple(sorted(by_id.get(obj.id, ()))),
            passable=FrozenDict({name: iri in found for name, found in passable.items()}),
        )
    return out


def _table(kb: KnowledgeBase) -> dict[Pattern, Conclusions]:
    return conclude(kb, _all_patterns(kb))


class ObjectSemantics:
    """The conclusions for object patterns, tabulated once per knowledge base and reasoner."""

    def __init__(self, kb: KnowledgeBase, reasoner: Reasoner = "native") -> None:
        self.kb = kb
        self.reasoner = reasoner
        if reasoner == "native":
            self._table = dict(kb.derived("object-semantics/1", _table))
        else:
            self._table = {}

    def conclusions(self, pattern: Pattern) -> Conclusions:
        hit = self._table.get(pattern)
        if hit is None:
            self.prepare([pattern])
            hit = self._table[pattern]
        return hit

    def prepare(self, patterns: Iterable[Pattern]) -> None:
        """Compute the patterns not known yet, in one engine run."""
        missing = [p for p in set(patterns) if p not in self._table]
        if missing:
            self._table.update(conclude(self.kb, missing, self.reasoner))

    def passable(self, profile: CostProfile, type_name: str, states: Mapping[str, bool]) -> bool:
        return self.conclusions(Pattern.of(type_name, states)).passable[profile.name]

    def cell_cost(self, profile: CostProfile, type_name: str, states: Mapping[str, bool]) -> float:
        """What a cell of an object of this type in these states costs under ``profile``."""
        return profile.cell_cost(type_name, self.passable(profile, type_name, states))

    def candidates(self, type_name: str, states: Mapping[str, bool]) -> tuple[str, ...]:
        return self.conclusions(Pattern.of(type_name, states)).candidates


_semantics: dict[tuple[str, str], ObjectSemantics] = {}


def object_semantics(kb: KnowledgeBase, reasoner: Reasoner = "native") -> ObjectSemantics:
    """The shared :class:`ObjectSemantics` of ``kb`` for ``reasoner``."""
    key = (kb.digest, reasoner)
    hit = _semantics.get(key)
    if hit is None or hit.kb is not kb:
        hit = _semantics[key] = ObjectSemantics(kb, reasoner)
    return hit


# -- the rules' conclusions as fact templates ------------------------------------------------

#: where a template puts the object, one of its affordances (with its name), the scene
OBJECT, SCENE = "object", "scene"
Slot = object  # OBJECT | SCENE | ("affordance", name) | an RDF term


def _templates(kb: KnowledgeBase) -> dict[Pattern, tuple[tuple[Slot, object, Slot], ...]] | None:
    """Per object pattern, the facts the native engine infers about the object, its
    affordances (and the scene), with those individuals as slots; None when the pattern ABox
    yields a conclusion about anything else (then the engine must run on each scene)."""
    return fact_templates(kb, _all_patterns(kb))


def fact_templates(
    kb: KnowledgeBase, patterns: Iterable[Pattern]
) -> dict[Pattern, tuple[tuple[Slot, object, Slot], ...]] | None:
    from rdflib import URIRef

    from affordnav.reasoning.rules import infer
    from affordnav.scene.owl_io import object_local_name, scene_iri, scene_to_graph

    todo = sorted(set(patterns))
    check_object_local(kb.rules, kb.source)
    scene = pattern_scene(todo)
    objects = scene.objects
    ns = scene_iri(scene) + "#"
    slots: dict[object, tuple[int, Slot]] = {URIRef(ns + "scene"): (-1, SCENE)}
    for i, obj in enumerate(objects):
        local = object_local_name(obj.id)
        slots[URIRef(ns + local)] = (i, OBJECT)
        for name in obj.affordances:
            slots[URIRef(f"{ns}{local}__{name}")] = (i, ("affordance", name))
    out: dict[int, list[tuple[Slot, object, Slot]]] = {i: [] for i in range(len(todo))}
    for s, p, o in infer(scene_to_graph(scene, kb), kb, source="object patterns"):
        owners = {slots[t][0] for t in (s, o) if t in slots and slots[t][0] >= 0}
        if len(owners) != 1 or (s not in slots and o not in slots):
            return None  # a conclusion about the context or about two objects
        (i,) = owners
        out[i].append((slots[s][1] if s in slots else s, p, slots[o][1] if o in slots else o))
    return {p: tuple(sorted(out[i], key=repr)) for i, p in enumerate(todo)}


def object_facts(kb: KnowledgeBase) -> dict[Pattern, tuple[tuple[Slot, object, Slot], ...]] | None:
    """The fact templates of every pattern of every type, computed once per knowledge base
    and cached with it (None: the rules conclude about more than one object at a time)."""
    return kb.derived("object-facts/1", _templates)


def infer_scene(scene: Scene, abox: Graph, kb: KnowledgeBase | None = None) -> Graph:
    """:func:`infer` with the native engine for an ABox that ``scene_to_graph(scene, kb)``
    built, from the rules' conclusions compiled per object pattern
    (``reasoning/semantics.object_facts``): the same triples, without running the engine on
    every scene. Falls back to the engine when the program concludes about more than one
    object at a time, or a pattern is not tabulated."""
    from affordnav.graph_index import graph_of, subject_index
    from affordnav.knowledge.base import bundled
    from affordnav.reasoning.rules import infer
    from affordnav.scene.owl_io import scene_iri

    kb = kb or bundled()
    templates = object_facts(kb)
    if templates is None:
        return infer(abox, kb)
    ns = scene_iri(scene) + "#"
    spo = subject_index(abox)  # a statement looked up in it directly, not through triples()
    inferred: list[tuple[Node, Node, Node]] = []
    for obj in scene.objects:
        facts = placed_facts(templates, obj, ns)
        if facts is None:
            return infer(abox, kb)
        if spo is None:
            inferred.extend(t for t in facts if t not in abox)
        else:
            inferred.extend(t for t in facts if t[2] not in spo.get(t[0], _NONE).get(t[1], ()))
    return graph_of(inferred)


_NONE: Mapping[Node, Iterable[Node]] = {}


def placed_facts(
    templates: Mapping[Pattern, tuple[tuple[Slot, object, Slot], ...]], obj: SceneObject,
    ns: str,
) -> list[tuple[Node, Node, Node]] | None:
    """The facts the rules conclude about ``obj`` (its templates with the object, its
    affordances and the scene put in, IRIs in the namespace ``ns``), asserted ones included;
    None if its pattern is not tabulated."""
    from affordnav.rdf_terms import iri
    from affordnav.scene.owl_io import object_local_name

    facts = templates.get(Pattern.of(obj.type, obj.affordances))
    if facts is None:
        return None
    local = object_local_name(obj.id)
    node = iri(ns + local)
    scene_node = iri(ns + "scene")
    affordances: dict[str, Node] = {}

    def place(slot: object) -> Node:
        kind = type(slot)  # an RDF term is a str subclass: compared by type, not with __eq__
        if kind is str:
            if slot == OBJECT:
                return node
            if slot == SCENE:
                return scene_node
        elif kind is tuple:
            name = slot[1]  # type: ignore[index]
            found = affordances.get(name)
            if found is None:
                found = affordances[name] = iri(f"{ns}{local}__{name}")
            return found
        return slot  # type: ignore[return-value]

    return [(place(s), p, place(o)) for s, p, o in facts]  # type: ignore[misc]

"""The native SWRL engine: rules evaluated to a fixpoint in Python, no JVM.

Why a hand-written join: the rules are few and small, the scene ABox is an rdflib graph, and
the only facts a rule can ever use are the ones over its vocabulary. The engine therefore
loads just those triples through rdflib's predicate index (a few hundred to a few thousand
lookups even for a large scene), keeps them in hash indexes, saturates them under the TBox
axioms of :mod:`affordnav.knowledge.schema`, and runs each rule as a nested-loop join that
picks the cheapest next atom for the current bindings. Derived facts are fed back until no rule
adds anything (naive iteration; the rule chains are short).

Result: every entailed fact over the *rule-head vocabulary* — the classes of head class
atoms, the properties of head property atoms and their ``owl:inverseOf`` partners,
``owl:sameAs`` / ``owl:differentFrom`` if a head uses them — about named individuals that
is not already stated in the ABox or TBox. docs/rules.md states the semantics exactly.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterable, Iterator, Sequence
from math import inf

from rdflib import OWL, RDF, Graph, Literal, URIRef
from rdflib.collection import Collection
from rdflib.term import Node

from affordnav.errors import ReasonerError
from affordnav.gc_pause import paused_gc
from affordnav.graph_index import graph_of
from affordnav.knowledge.rules import RuleVocabulary as Vocabulary
from affordnav.knowledge.rules import rule_vocabulary as vocabulary
from affordnav.knowledge.schema import Schema
from affordnav.knowledge.swrl import (
    Atom,
    ClassAtom,
    DataPropertyAtom,
    DifferentFromAtom,
    ObjectPropertyAtom,
    Rule,
    RuleError,
    SameAsAtom,
    Term,
    Var,
)
from affordnav.reasoning.rules.values import canonical

TYPE = RDF.type
SAME = OWL.sameAs
DIFFERENT = OWL.differentFrom
# a fact's predicate is always an IRI, so comparing it as a string is rdflib's equality done
# in C (``URIRef.__eq__`` is Python: ≈ 1.2 million calls for a 10 000-object scene)
_is = str.__eq__
_TYPE, _SAME, _DIFFERENT = str(TYPE), str(SAME), str(DIFFERENT)

Fact = tuple[Node, URIRef, Node]
Binding = dict[Var, Node]


class FactStore:
    """Facts over the engine's vocabulary, indexed both ways, saturated under the schema."""

    def __init__(self, schema: Schema, vocab: Vocabulary) -> None:
        self.schema = schema
        self.vocab = vocab
        self.instances: dict[URIRef, set[Node]] = defaultdict(set)
        self.types_of: dict[Node, set[URIRef]] = defaultdict(set)
        self.objects: dict[URIRef, dict[Node, set[Node]]] = defaultdict(lambda: defaultdict(set))
        self.subjects: dict[URIRef, dict[Node, set[Node]]] = defaultdict(lambda: defaultdict(set))
        self.log: list[Fact] | None = None
        self.stated: set[Fact] = set()
        #: each class's superclasses in the vocabulary, itself left out (``saturate``)
        self._supers_of: dict[Node, tuple[URIRef, ...]] = {}
        #: one object per IRI read (the vocabulary's own terms first): see ``_facts``
        self._names: dict[str, URIRef] = {str(t): t for t in (*vocab.classes, *vocab.properties)}
        self._by_conjunct: dict[URIRef, list[tuple[URIRef, frozenset[URIRef]]]] = defaultdict(list)
        for c, conj in schema.intersections:
            if c in vocab.classes:
                for d in conj:
                    self._by_conjunct[d].append((c, conj))
        pairs = list[tuple[URIRef, URIRef]]
        self._some_by_prop: dict[URIRef, pairs] = defaultdict(list)
        self._some_by_filler: dict[URIRef, pairs] = defaultdict(list)
        for k, p, d in schema.some:
            if k in vocab.classes:
                self._some_by_prop[p].append((k, d))
                self._some_by_filler[d].append((k, p))
        self._only_by_prop: dict[URIRef, pairs] = defaultdict(list)
        self._only_by_key: dict[URIRef, pairs] = defaultdict(list)
        for k, p, d in schema.only:
            # ∀p.D feeds D (cls-avf) and, along a transitive p, ∀p.D itself
            if d in vocab.classes or (k in vocab.classes and p in schema.transitive):
                self._only_by_prop[p].append((k, d))
                self._only_by_key[k].append((p, d))

    # -- loading ---------------------------------------------------------------------------

    def load(self, graphs: Iterable[Graph], fixed: Sequence[Graph] = ()) -> None:
        """Read every stated fact over the vocabulary from ``graphs`` and ``fixed`` and
        saturate. The facts of a ``fixed`` graph (the TBox: shared, never modified) are read
        once per graph and vocabulary and reused."""
        pending: list[Fact] = []
        for g in graphs:
            pending.extend(self._facts(g))
        for g in fixed:
            pending.extend(_fixed_facts(self, g))
        self.stated = set(pending)
        for cls, members in self.schema.enumerations:
            if cls in self.vocab.classes:
                pending.extend((m, TYPE, cls) for m in members)
        self.saturate(pending)

    def _facts(self, g: Graph) -> list[Fact]:
        """The stated facts of ``g`` over the vocabulary.

        Each IRI comes out as one Python object (interned by its string): rdflib's own
        parser makes a new object per occurrence, and every later set or dictionary hit on
        an equal but distinct rdflib term runs its Python-level ``__eq__``, where identical
        objects compare in C."""
        out: list[Fact] = []
        names = self._names
        plain = str.__str__

        def intern(t: URIRef) -> URIRef:
            key = plain(t)
            hit = names.get(key)
            if hit is None:
                hit = names[key] = t
            return hit

        for cls in self.vocab.classes:
            out.extend((intern(s), TYPE, cls) for s in g.subjects(TYPE, cls)
                       if isinstance(s, URIRef))
        for prop in self.vocab.properties:
            out.extend((intern(s), prop, intern(o) if isinstance(o, URIRef) else canonical(o))
                       for s, o in g.subject_objects(prop)
                       if isinstance(s, URIRef) and isinstance(o, (URIRef, Literal)))
        if DIFFERENT in self.vocab.properties:
            out.extend(self._all_different(g))
        return out

    @staticmethod
    def _all_different(g: Graph) -> Iterator[Fact]:
        for node in g.subjects(TYPE, OWL.AllDifferent):
            for key in (OWL.members, OWL.distinctMembers):
                for lst in g.objects(node, key):
                    members = [m for m in Collection(g, lst) if isinstance(m, URIRef)]
                    for a in members:
                        for b in members:
                            if a != b:
                                yield (a, DIFFERENT, b)

    # -- facts -----------------------------------------------------------------------------

    def has(self, fact: Fact) -> bool:
        s, p, o = fact
        if _is(p, _TYPE):
            inst = self.instances.get(o)  # type: ignore[call-overload]
            return inst is not None and s in inst
        by_s = self.objects.get(p)
        return by_s is not None and o in by_s.get(s, ())

    def same(self, node: Node) -> set[Node]:
        """Individuals known equal to ``node``, ``node`` included."""
        by_s = self.objects.get(SAME)
        others = by_s.get(node) if by_s is not None else None
        return {node} | others if others else {node}

    def others(self, node: Node) -> set[Node] | tuple[()]:
        """Individuals known equal to ``node``, ``node`` excluded (usually none)."""
        by_s = self.objects.get(SAME)
        if not by_s:
            return ()
        return by_s.get(node) or ()

    def _insert(self, fact: Fact) -> bool:
        s, p, o = fact
        if _is(p, _TYPE):
            inst = self.instances[o]  # type: ignore[index]
            if s in inst:
                return False
            inst.add(s)
            self.types_of[s].add(o)  # type: ignore[arg-type]
            return True
        if _is(p, _SAME) and s == o:
            return False  # reflexive equality is not a fact worth storing
        objs = self.objects[p][s]
        if o in objs:
            return False
        objs.add(o)
        self.subjects[p][o].add(s)
        return True

    def saturate(self, pending: list[Fact]) -> None:
        """Add ``pending`` and everything the schema entails from it (within the vocabulary)."""
        schema, classes, props = self.schema, self.vocab.classes, self.vocab.properties
        push = pending.append
        supers_of, instances = self._supers_of, self.instances
        while pending:
            fact = pending.pop()
            if not self._insert(fact):
                continue
            if self.log is not None:
                self.log.append(fact)
            s, p, o = fact
            if _is(p, _TYPE):
                uppers = supers_of.get(o)
                if uppers is None:
                    uppers = supers_of[o] = tuple(
                        d for d in schema.supers(o) if d in classes and d != o)  # type: ignore[arg-type]
                for d in uppers:
                    # a type already held needs no push: two thirds of the pushes were
                    # (s, TYPE, D) again, from the closures of D's own subclasses
                    if s not in instances[d]:
                        push((s, TYPE, d))
                for c, conj in self._by_conjunct.get(o, ()):  # type: ignore[call-overload]
                    if all(s in self.instances.get(d, ()) for d in conj):
                        push((s, TYPE, c))
                for k, p in self._some_by_filler.get(o, ()):  # type: ignore[call-overload]
                    for x in list(self.subjects[p].get(s, ())):
                        push((x, TYPE, k))
                for p, d in self._only_by_key.get(o, ()):  # type: ignore[call-overload]
                    along = p in schema.transitive and o in classes
                    for y in list(self.objects[p].get(s, ())):
                        if d in classes:
                            push((y, TYPE, d))
                        if along:  # ∀p.D ⊑ ∀p.∀p.D for a transitive p
                            push((y, TYPE, o))
                for s2 in self.others(s):
                    push((s2, TYPE, o))
                continue
            objects = self.objects
            for q in schema.superprops(p):
                if q in props and q != p and o not in objects[q].get(s, ()):
                    push((s, q, o))
            if not isinstance(o, Literal):
                for q in schema.inverses.get(p, ()):
                    if q in props and s not in objects[q].get(o, ()):  # often stated too
                        push((o, q, s))
                if p in schema.symmetric or _is(p, _SAME) or _is(p, _DIFFERENT):
                    push((o, p, s))
                for r in schema.ranges.get(p, ()):
                    if r in classes and o not in instances[r]:
                        push((o, TYPE, r))
                for k, d in self._some_by_prop.get(p, ()):
                    if o in self.instances.get(d, ()):
                        push((s, TYPE, k))
                for k, d in self._only_by_prop.get(p, ()):
                    if s in self.instances.get(k, ()):
                        if d in classes:
                            push((o, TYPE, d))
                        if k in classes and p in schema.transitive:
                            push((o, TYPE, k))
            for d in schema.domains.get(p, ()):
                if d in classes and s not in instances[d]:
                    push((s, TYPE, d))
            if p in schema.transitive or _is(p, _SAME):
                for z in list(self.objects[p].get(o, ())):
                    push((s, p, z))
                for w in list(self.subjects[p].get(s, ())):
                    push((w, p, o))
            if _is(p, _SAME):
                self._replicate(s, o, push)
            else:
                for s2 in self.others(s):
                    push((s2, p, o))
                if not isinstance(o, Literal):
                    for o2 in self.others(o):
                        push((s, p, o2))

    def _replicate(self, a: Node, b: Node, push: object) -> None:
        """Equality: copy every fact about ``a`` to ``b`` (eq-rep-s, eq-rep-o)."""
        assert callable(push)
        for t in list(self.types_of.get(a, ())):
            push((b, TYPE, t))
        for p in list(self.objects):
            if _is(p, _SAME):
                continue
            for o in list(self.objects[p].get(a, ())):
                push((b, p, o))
            for s in list(self.subjects[p].get(a, ())):
                push((s, p, b))

    def different(self, x: Node, y: Node) -> bool:
        """Whether ``x ≠ y`` follows: stated (or AllDifferent), or disjoint types."""
        if x == y:
            return False
        by_s = self.objects.get(DIFFERENT)
        if by_s is not None and y in by_s.get(x, ()):
            return True
        disjoint = self.schema.disjoint
        ty = self.types_of.get(y, set())
        return any((cx, cy) in disjoint for cx in self.types_of.get(x, ()) for cy in ty)

    def check_equality(self) -> None:
        """Raise if an individual is both equal and different to another (inconsistent)."""
        by_s = self.objects.get(DIFFERENT)
        if not by_s:
            return
        for x, ys in by_s.items():
            clash = ys & self.same(x)
            if clash:
                raise ReasonerError(f"inconsistent ontology: {x} is both owl:sameAs and "
                                    f"owl:differentFrom {sorted(map(str, clash))[0]}")


# -- rule evaluation --------------------------------------------------------------------------


def _value(term: Term, binding: Binding) -> Node | None:
    if isinstance(term, Var):
        return binding.get(term)
    return canonical(term)


class _Evaluator:
    def __init__(self, store: FactStore) -> None:
        self.store = store

    def cost(self, atom: Atom, b: Binding) -> float:
        st = self.store
        if isinstance(atom, ClassAtom):
            return 0 if _value(atom.arg, b) is not None else len(st.instances.get(atom.cls, ()))
        if isinstance(atom, (ObjectPropertyAtom, DataPropertyAtom)):
            s = _value(atom.subject, b)
            o = _value(atom.object if isinstance(atom, ObjectPropertyAtom) else atom.value, b)
            if s is not None and o is not None:
                return 0
            if s is not None or o is not None:
                return 1
            return len(st.objects.get(atom.prop, ())) + 1
        left, right = _value(atom.left, b), _value(atom.right, b)
        if left is not None and right is not None:
            return 0
        if isinstance(atom, SameAsAtom) and (left is not None or right is not None):
            return 1
        return inf

    def match(self, atom: Atom, b: Binding) -> Iterator[Binding]:
        st = self.store
        if isinstance(atom, ClassAtom):
            x = _value(atom.arg, b)
            if x is not None:
                if x in st.instances.get(atom.cls, ()):
                    yield b
                return
            assert isinstance(atom.arg, Var)
            for x in list(st.instances.get(atom.cls, ())):
                yield {**b, atom.arg: x}
            return
        if isinstance(atom, (ObjectPropertyAtom, DataPropertyAtom)):
            sterm = atom.subject
            oterm = atom.object if isinstance(atom, ObjectPropertyAtom) else atom.value
            yield from self._pairs(atom.prop, sterm, oterm, b)
            return
        left, right = _value(atom.left, b), _value(atom.right, b)
        if isinstance(atom, DifferentFromAtom):
            if left is not None and right is not None and st.different(left, right):
                yield b
            return
        if left is not None and right is not None:
            if right in st.same(left):
                yield b
        elif left is not None:
            assert isinstance(atom.right, Var)
            for y in st.same(left):
                yield {**b, atom.right: y}
        elif right is not None:
            assert isinstance(atom.left, Var)
            for y in st.same(right):
                yield {**b, atom.left: y}

    def _pairs(self, prop: URIRef, sterm: Term, oterm: Term, b: Binding) -> Iterator[Binding]:
        st = self.store
        s, o = _value(sterm, b), _value(oterm, b)
        by_s = st.objects.get(prop)
        if not by_s:
            return
        if s is not None:
            objs = by_s.get(s, ())
            if o is not None:
                if o in objs:
                    yield b
                return
            assert isinstance(oterm, Var)
            for y in list(objs):
                yield {**b, oterm: y}
            return
        assert isinstance(sterm, Var)
        if o is not None:
            for x in list(st.subjects[prop].get(o, ())):
                yield {**b, sterm: x}
            return
        assert isinstance(oterm, Var)
        same_var = sterm == oterm
        for x, objs in list(by_s.items()):
            for y in list(objs):
                if same_var:
                    if x == y:
                        yield {**b, sterm: x}
                else:
                    yield {**b, sterm: x, oterm: y}

    def solutions(self, atoms: tuple[Atom, ...], b: Binding) -> Iterator[Binding]:
        if not atoms:
            yield b
            return
        best, best_cost = 0, inf
        for i, atom in enumerate(atoms):
            c = self.cost(atom, b)
            if c < best_cost:
                best, best_cost = i, c
                if c == 0:
                    break
        if best_cost == inf:  # excluded by _check_bindable
            raise RuleError("internal: no evaluable atom left in rule body")
        rest = atoms[:best] + atoms[best + 1:]
        for b2 in self.match(atoms[best], b):
            yield from self.solutions(rest, b2)


def _head_facts(rule: Rule, b: Binding) -> Iterator[Fact]:
    for atom in rule.head:
        if isinstance(atom, ClassAtom):
            x = _value(atom.arg, b)
            assert x is not None
            yield (x, TYPE, atom.cls)
        elif isinstance(atom, ObjectPropertyAtom):
            s, o = _value(atom.subject, b), _value(atom.object, b)
            assert s is not None and o is not None
            yield (s, atom.prop, o)
        elif isinstance(atom, DataPropertyAtom):
            s, v = _value(atom.subject, b), _value(atom.value, b)
            assert s is not None and v is not None
            yield (s, atom.prop, v)
        else:
            x, y = _value(atom.left, b), _value(atom.right, b)
            assert x is not None and y is not None
            if isinstance(atom, SameAsAtom):
                if x != y:
                    yield (x, SAME, y)
            elif x == y:
                raise ReasonerError(f"inconsistent ontology: rule {rule.name} derives "
                                    f"differentFrom({x}, {x})")
            else:
                yield (x, DIFFERENT, y)


def _key(fact: Fact) -> Node:
    """The class (type facts) or property a fact is about."""
    return fact[2] if _is(fact[1], _TYPE) else fact[1]


def _body_inputs(rule: Rule) -> frozenset[Node] | None:
    """The classes/properties the body reads; ``None`` if it may read any (differentFrom
    is decided from disjoint types too)."""
    keys: set[Node] = set()
    for atom in rule.body:
        if isinstance(atom, ClassAtom):
            keys.add(atom.cls)
        elif isinstance(atom, (ObjectPropertyAtom, DataPropertyAtom)):
            keys.add(atom.prop)
        elif isinstance(atom, SameAsAtom):
            keys.add(SAME)
        else:
            return None
    return frozenset(keys)


def run_rules(store: FactStore, rules: Sequence[Rule]) -> None:
    """Fire ``rules`` over ``store`` until nothing changes (facts go to ``store.log``)."""
    if store.log is None:
        store.log = []
    log = store.log
    inputs = [_body_inputs(rule) for rule in rules]
    seen_at = [-1] * len(rules)  # log length when each rule was last evaluated
    try:
        evaluator = _Evaluator(store)
        while True:
            added = len(log)
            for i, rule in enumerate(rules):
                wants = inputs[i]
                if seen_at[i] >= 0 and wants is not None and not any(
                        _key(f) in wants for f in log[seen_at[i]:]):
                    continue  # no new fact over this rule's body: it cannot derive more
                seen_at[i] = len(log)
                derived = [f for b in evaluator.solutions(rule.body, {})
                           for f in _head_facts(rule, b)]
                store.saturate([f for f in derived if not store.has(f)])
            if len(log) == added:
                break
    finally:
        store.log = None
    store.check_equality()


_FIXED: dict[tuple[int, int, int], tuple[Graph, list[Fact]]] = {}


def _fixed_facts(store: FactStore, g: Graph) -> list[Fact]:
    """``store._facts(g)`` for a graph that does not change (the TBox), computed once."""
    key = (id(g), len(g), id(store.vocab))
    hit = _FIXED.get(key)
    if hit is None or hit[0] is not g:
        if len(_FIXED) > 8:
            _FIXED.clear()
        hit = _FIXED[key] = (g, store._facts(g))
    return hit[1]


def evaluate(graphs: Sequence[Graph], rules: Sequence[Rule], schema: Schema,
             vocab: Vocabulary | None = None, fixed: Sequence[Graph] = ()) -> Graph:
    """The inferred triples (see module docstring) of ``rules`` over ``graphs`` and the
    unchanging graphs ``fixed`` (the TBox)."""
    vocab = vocab or vocabulary(rules, schema)
    store = FactStore(schema, vocab)
    log: list[Fact] = []
    store.log = log
    with paused_gc():  # the fact indexes and the result hold no cycles: gc_pause.py
        store.load(graphs, fixed)
        run_rules(store, rules)
        return graph_of(fact for fact in log
                        if ((fact[2] in vocab.head_classes) if _is(fact[1], _TYPE)
                            else (fact[1] in vocab.head_properties))
                        and fact not in store.stated)

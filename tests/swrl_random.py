"""Seeded random SWRL rule sets, class hierarchies and ABoxes, for comparing the engines.

Each :class:`Block` is one independent problem — a small TBox (class and property axioms
inside the native engine's fragment, docs/rules.md), a few rules and an ABox — over a
vocabulary of its own (``http://example.org/r<i>#``). Blocks share no class, property or
individual, so many of them merged into one ontology have exactly the entailments each has
alone: one Pellet run (one JVM start) answers them all.

What is generated, on purpose: class, object- and data-property atoms, ``sameAs`` and
``differentFrom`` atoms, IRI and literal constants of several datatypes (integers in several
lexical forms and derived types, decimals, doubles, floats, strings with and without
``xsd:string``, language tags, booleans), rules whose heads feed other bodies (chains that need
a fixpoint). What is not: anything the native engine refuses (built-ins, data ranges, class
expressions as predicates) or leaves to Pellet by design (unions, cardinalities, functional
properties, ``hasValue``): those are documented gaps, not divergences.
"""

from __future__ import annotations

import random
from dataclasses import dataclass, field

from rdflib import OWL, RDF, RDFS, XSD, BNode, Graph, Literal, Namespace, URIRef
from rdflib.collection import Collection
from rdflib.term import Node

from affordnav.knowledge.swrl import SWRL

#: data values: equal values in different forms (the engines must compare by value), and
#: values that look alike but are not equal in OWL 2 (double vs decimal, string vs tag)
LITERALS: tuple[Literal, ...] = (
    Literal("1", datatype=XSD.integer),
    Literal("01", datatype=XSD.integer, normalize=False),
    Literal("1", datatype=XSD.int),
    Literal("1", datatype=XSD.nonNegativeInteger),
    Literal("1.0", datatype=XSD.decimal, normalize=False),
    Literal("1", datatype=XSD.decimal, normalize=False),
    Literal("1.0E0", datatype=XSD.double, normalize=False),
    Literal("1", datatype=XSD.double, normalize=False),
    Literal("1", datatype=XSD.float, normalize=False),
    Literal("2", datatype=XSD.integer),
    Literal("2.5", datatype=XSD.decimal),
    Literal("2.50", datatype=XSD.decimal, normalize=False),
    Literal("2.5", datatype=XSD.double),
    Literal("abc"),
    Literal("abc", datatype=XSD.string),
    Literal("abc", lang="en"),
    Literal("true", datatype=XSD.boolean),
    Literal("1", datatype=XSD.boolean, normalize=False),
    Literal("false", datatype=XSD.boolean),
)

#: the values compared with Pellet: without integral decimals (Pellet's SWRL atoms keep them
#: apart from integers, docs/rules.md "Data values") and without doubles and floats (Pellet
#: 2 failed on some rules over them, "InternalReasonerException: Could not remove fact", and
#: in one merged batch missed a conclusion it drew on the problem alone)
PELLET_LITERALS: tuple[Literal, ...] = tuple(
    lit for lit in LITERALS
    if lit.datatype not in (XSD.double, XSD.float)
    and not (lit.datatype == XSD.decimal and "." not in str(lit).rstrip("0").rstrip("."))
)


@dataclass
class Block:
    """One independent problem: TBox and rules in ``tbox``, facts in ``abox``."""

    index: int
    ns: Namespace
    tbox: Graph = field(default_factory=Graph)
    abox: Graph = field(default_factory=Graph)
    rules: list[str] = field(default_factory=list)


class RuleWriter:
    """Writes rules in the OWL API's SWRL serialisation (what ``swrl.py`` parses)."""

    def __init__(self, g: Graph, ns: Namespace) -> None:
        self.g, self.ns = g, ns

    def var(self, name: str) -> URIRef:
        v = self.ns[f"v_{name}"]
        self.g.add((v, RDF.type, SWRL.Variable))
        return v

    def atom(self, kind: str, pred: URIRef | None, *args: Node) -> BNode:
        g, a = self.g, BNode()
        types = {"class": SWRL.ClassAtom, "object": SWRL.IndividualPropertyAtom,
                 "data": SWRL.DatavaluedPropertyAtom, "same": SWRL.SameIndividualAtom,
                 "different": SWRL.DifferentIndividualsAtom}
        g.add((a, RDF.type, types[kind]))
        if kind == "class":
            assert pred is not None
            g.add((a, SWRL.classPredicate, pred))
        elif pred is not None:
            g.add((a, SWRL.propertyPredicate, pred))
        for i, arg in enumerate(args, 1):
            g.add((a, SWRL[f"argument{i}"], arg))
        return a

    def rule(self, label: str, body: list[BNode], head: list[BNode]) -> None:
        g, imp = self.g, self.ns[label]
        g.add((imp, RDF.type, SWRL.Imp))
        g.add((imp, RDFS.label, Literal(label)))
        for pred, atoms in ((SWRL.body, body), (SWRL.head, head)):
            lst = BNode()
            Collection(g, lst, list(atoms))
            node = lst
            while node != RDF.nil:
                g.add((node, RDF.type, SWRL.AtomList))
                node = g.value(node, RDF.rest)
            g.add((imp, pred, lst))


def block(rng: random.Random, index: int, literals: tuple[Literal, ...] = LITERALS,
          equality: bool = True, constants: bool = True) -> Block:
    """A random problem over ``http://example.org/r<index>#``; ``equality=False``: without
    sameAs and differentFrom (stated or in rules); ``constants=False``: no individual named
    in a rule body."""
    ns = Namespace(f"http://example.org/r{index}#")
    b = Block(index, ns)
    t, a = b.tbox, b.abox
    classes = [ns[f"C{i}"] for i in range(rng.randint(3, 6))]
    oprops = [ns[f"p{i}"] for i in range(rng.randint(2, 4))]
    dprops = [ns[f"d{i}"] for i in range(rng.randint(1, 3))]
    people = [ns[f"a{i}"] for i in range(rng.randint(3, 6))]
    lits = rng.sample(literals, rng.randint(2, 5))
    for c in classes:
        t.add((c, RDF.type, OWL.Class))
    for p in oprops:
        t.add((p, RDF.type, OWL.ObjectProperty))
    for p in dprops:
        t.add((p, RDF.type, OWL.DatatypeProperty))
    # the class and property axioms of the fragment
    for _ in range(rng.randint(0, 4)):
        c, d = sorted(rng.sample(classes, 2))  # subclass edges upwards: no cycle
        kind = rng.random()
        if kind < 0.35:
            t.add((c, RDFS.subClassOf, d))
        elif kind < 0.45:
            t.add((c, OWL.equivalentClass, d))
        elif kind < 0.7:
            r = BNode()
            t.add((r, RDF.type, OWL.Restriction))
            t.add((r, OWL.onProperty, rng.choice(oprops)))
            some = rng.random() < 0.6
            t.add((r, OWL.someValuesFrom if some else OWL.allValuesFrom, d))
            # C ≡ ∀p.D only as a superclass: Pellet took minutes on ∀p.D ⊑ C (¬∀p.D ⊔ C on
            # every node); test_rules.py has its one case the native engine carries out
            t.add((c, OWL.equivalentClass if some and rng.random() < 0.5 else RDFS.subClassOf,
                   r))
        else:
            e = rng.choice([x for x in classes if x not in (c, d)])
            inter = BNode()
            Collection(t, lst := BNode(), [d, e])
            t.add((inter, RDF.type, OWL.Class))
            t.add((inter, OWL.intersectionOf, lst))
            t.add((c, OWL.equivalentClass, inter))
    for _ in range(rng.randint(0, 3)):
        p, q = sorted(rng.sample(oprops, 2))
        kind = rng.random()
        if kind < 0.3:
            t.add((p, RDFS.subPropertyOf, q))
        elif kind < 0.5:
            t.add((p, OWL.inverseOf, q))
        elif kind < 0.65:
            t.add((p, RDF.type, OWL.SymmetricProperty))
        elif kind < 0.8:
            t.add((p, RDF.type, OWL.TransitiveProperty))
        else:
            t.add((p, RDFS.domain if rng.random() < 0.5 else RDFS.range, rng.choice(classes)))
    # a range D of p makes every individual ∀p.D: Pellet concludes a C ≡ ∀p.D of all of
    # them, the native engine does not (a documented gap, docs/rules.md)
    for r in list(t.subjects(OWL.allValuesFrom, None)):
        for p in t.objects(r, OWL.onProperty):
            t.remove((p, RDFS.range, None))
    if len(dprops) > 1 and rng.random() < 0.3:
        t.add((dprops[0], RDFS.subPropertyOf, dprops[1]))
    if rng.random() < 0.2:
        t.add((rng.choice(dprops), RDFS.domain, rng.choice(classes)))
    if rng.random() < 0.25:
        c, d = rng.sample(classes, 2)
        t.add((c, OWL.disjointWith, d))
    # the rules
    w = RuleWriter(t, ns)
    for r in range(rng.randint(1, 4)):
        body, head, bound = _rule_atoms(rng, w, classes, oprops, dprops,
                                        people if constants else [], lits, equality)
        if bound:
            w.rule(f"rule{r}", body, head)
            b.rules.append(f"rule{r}")
    # the facts
    for _ in range(rng.randint(4, 14)):
        kind = rng.random()
        x = rng.choice(people)
        if kind < 0.3:
            a.add((x, RDF.type, rng.choice(classes)))
        elif kind < 0.65:
            a.add((x, rng.choice(oprops), rng.choice(people)))
        elif kind < 0.9:
            a.add((x, rng.choice(dprops), rng.choice(lits)))
        elif not equality:
            continue
        elif kind < 0.95:
            a.add((x, OWL.sameAs, rng.choice(people)))
        else:
            y = rng.choice(people)
            if y != x:
                a.add((x, OWL.differentFrom, y))
    for x in people:
        a.add((x, RDF.type, OWL.NamedIndividual))
    return b


def _rule_atoms(rng: random.Random, w: RuleWriter, classes: list[URIRef], oprops: list[URIRef],
                dprops: list[URIRef], people: list[URIRef], lits: list[Literal],
                equality: bool) -> tuple[list[BNode], list[BNode], bool]:
    """A DL-safe body and head; ``False`` when the body binds no variable."""
    xs = [w.var(n) for n in ("x", "y", "z")]
    vs = [w.var(n) for n in ("v", "u")]
    body: list[BNode] = []
    bound: set[URIRef] = set()
    data_bound: set[URIRef] = set()

    def ind() -> Node:
        if bound and rng.random() < 0.5:
            return rng.choice(sorted(bound))
        if people and rng.random() < 0.15:
            return rng.choice(people)
        return rng.choice(xs)

    for _ in range(rng.randint(1, 3)):
        kind = rng.random()
        if kind < 0.35:
            x = ind()
            body.append(w.atom("class", rng.choice(classes), x))
            bound |= {x} & set(xs)
        elif kind < 0.7:
            x, y = ind(), ind()
            body.append(w.atom("object", rng.choice(oprops), x, y))
            bound |= {x, y} & set(xs)
        else:
            x = ind()
            value: Node = rng.choice(vs) if rng.random() < 0.5 else rng.choice(lits)
            body.append(w.atom("data", rng.choice(dprops), x, value))
            bound |= {x} & set(xs)
            data_bound |= {value} & set(vs)
    if equality and bound and rng.random() < 0.3:
        x = rng.choice(sorted(bound))
        other = rng.choice(sorted(bound) + people)
        body.append(w.atom("same" if rng.random() < 0.5 else "different", None, x, other))
    if not bound:
        return body, [], False
    head: list[BNode] = []
    for _ in range(rng.randint(1, 2)):
        kind = rng.random()
        x = rng.choice(sorted(bound) + ([rng.choice(people)] if people and rng.random() < 0.1
                                        else []))
        if kind < 0.45:
            head.append(w.atom("class", rng.choice(classes), x))
        elif kind < 0.75:
            head.append(w.atom("object", rng.choice(oprops), x, rng.choice(sorted(bound))))
        elif kind < 0.95:
            value = rng.choice(sorted(data_bound)) if data_bound and rng.random() < 0.6 \
                else rng.choice(lits)
            head.append(w.atom("data", rng.choice(dprops), x, value))
        elif equality:  # not sameAs(?x, ?x): Pellet 2 fails on it ("Could not remove fact")
            others = sorted(bound - {x})
            if others:
                head.append(w.atom("same", None, x, rng.choice(others)))
    return body, head, bool(head)


def merged(blocks: list[Block]) -> tuple[Graph, Graph]:
    """The blocks' TBoxes and ABoxes merged: (tbox, abox)."""
    tbox, abox = Graph(), Graph()
    tbox.add((URIRef("http://example.org/random-tbox"), RDF.type, OWL.Ontology))
    for b in blocks:
        tbox += b.tbox
        abox += b.abox
    return tbox, abox


def in_block(fact: tuple[Node, Node, Node], b: Block) -> bool:
    return str(fact[0]).startswith(str(b.ns))


def clashes(b: Block) -> bool:
    """Whether the block has an unsatisfiable class, or the native engine, saturating *every*
    class and property of the block (not only the rules' vocabulary), finds a clash: an
    individual in two disjoint classes, or both sameAs and differentFrom another. Such a
    block is (or may be) inconsistent, and one inconsistent block would make Pellet's answer
    for the whole merged batch an error."""
    from affordnav.errors import ReasonerError
    from affordnav.knowledge.rules import RuleVocabulary, compile_rules
    from affordnav.reasoning.rules.native import FactStore, run_rules

    program = compile_rules(b.tbox, b.abox)
    schema = program.schema
    if any((c, d) in schema.disjoint for ups in schema.superclasses.values()
           for c in ups for d in ups):
        return True  # an unsatisfiable class: Pellet may find the ontology inconsistent
    classes = (set(schema.superclasses) | {c for c, _ in schema.intersections}
               | set(program.vocab.classes))  # a class only the rules name, too
    props = {p for p in set(b.tbox.subjects()) | set(b.abox.predicates())
             if isinstance(p, URIRef) and str(p).startswith(str(b.ns))}
    props |= {OWL.sameAs, OWL.differentFrom}
    vocab = RuleVocabulary(frozenset(classes), frozenset(props), frozenset(), frozenset())
    store = FactStore(schema, vocab)
    try:
        store.load([b.abox], [b.tbox])
        run_rules(store, program.rules)
    except ReasonerError:
        return True
    return any((c, d) in schema.disjoint for types in store.types_of.values()
               for c in types for d in types)


# --- rules for the bundled TBox, inside what the object-pattern table accepts ---------------

_AFFORDANCE_CLASSES = ("Openable", "Movable", "CanStepAside")
_OBJECT_CLASSES = ("SemanticObject", "Door", "Chair", "Cabinet", "Person", "Cart",
                   "AffordsMoving", "AffordsOpening")
_HEAD_CLASSES = ("PassableObject", "InterventionCandidate", "AffordsMoving", "AffordsOpening")
_BOOLEANS = ('rdf:datatype="&xsd;boolean">true', 'rdf:datatype="&xsd;boolean">false',
             'rdf:datatype="&xsd;boolean">1', 'rdf:datatype="&xsd;boolean">0')


def _xml_term(term: str) -> str:
    return f'rdf:resource="&var;{term[1:]}"' if term.startswith("?") else \
        f'rdf:resource="&an;{term}"'


def _xml_atom(atom: tuple[str, ...]) -> str:
    kind, pred, *args = atom
    if kind == "class":
        return (f'<swrl:ClassAtom><swrl:classPredicate rdf:resource="&an;{pred}"/>'
                f"<swrl:argument1 {_xml_term(args[0])}/></swrl:ClassAtom>")
    if kind == "object":
        return (f'<swrl:IndividualPropertyAtom><swrl:propertyPredicate rdf:resource="&an;{pred}"/>'
                f"<swrl:argument1 {_xml_term(args[0])}/><swrl:argument2 {_xml_term(args[1])}/>"
                "</swrl:IndividualPropertyAtom>")
    return (f'<swrl:DatavaluedPropertyAtom><swrl:propertyPredicate rdf:resource="&an;{pred}"/>'
            f"<swrl:argument1 {_xml_term(args[0])}/><swrl:argument2 {args[1]}</swrl:argument2>"
            "</swrl:DatavaluedPropertyAtom>")


def _xml_list(atoms: list[tuple[str, ...]]) -> str:
    if not atoms:
        return '<rdf:rest rdf:resource="&rdf;nil"/>'
    rest = (f"<rdf:rest>{_xml_list(atoms[1:])}</rdf:rest>" if len(atoms) > 1
            else '<rdf:rest rdf:resource="&rdf;nil"/>')
    return f"<swrl:AtomList><rdf:first>{_xml_atom(atoms[0])}</rdf:first>{rest}</swrl:AtomList>"


def xml_rule(label: str, body: list[tuple[str, ...]], head: list[tuple[str, ...]]) -> str:
    """A rule in the RDF/XML of ``ontology/affordnav.owl`` (its entities ``&an;``, ``&var;``)."""
    return (f"<swrl:Imp><rdfs:label>{label}</rdfs:label><swrl:body>{_xml_list(body)}</swrl:body>"
            f"<swrl:head>{_xml_list(head)}</swrl:head></swrl:Imp>")


XML_VARIABLES = "".join(f'<swrl:Variable rdf:about="&var;{v}"/>' for v in "xabs")


def local_rules(rng: random.Random, count: int) -> tuple[str, list[str]]:
    """``count`` random object-local rules for the bundled TBox (RDF/XML to insert, labels):
    class atoms on the object ``?x`` and its affordances ``?a``/``?b`` joined by
    ``hasAffordance``/``affordanceOf``, ``fulfilled`` with booleans in several lexical forms,
    ``hasObject`` from the scene ``?s``; heads are classes of the object or an affordance,
    the rule vocabulary's own or new ones (``X0``, ``X1``, … read by later rules)."""
    out, labels = [], []
    fresh: list[str] = []
    for r in range(count):
        body: list[tuple[str, ...]] = []
        affs = ["?a", "?b"][:rng.randint(0, 2)]
        if rng.random() < 0.7 or not affs:
            body.append(("class", rng.choice(_OBJECT_CLASSES + tuple(fresh)), "?x"))
        for a in affs:
            body.append(("object", "hasAffordance", "?x", a) if rng.random() < 0.6
                        else ("object", "affordanceOf", a, "?x"))
            if rng.random() < 0.6:
                body.append(("class", rng.choice(_AFFORDANCE_CLASSES), a))
            if rng.random() < 0.6:
                body.append(("data", "fulfilled", a, rng.choice(_BOOLEANS)))
        if rng.random() < 0.2:
            body.append(("object", "hasObject", "?s", "?x"))
        rng.shuffle(body)
        head: list[tuple[str, ...]] = []
        for _ in range(rng.randint(1, 2)):
            target = rng.choice(["?x", *affs])
            if rng.random() < 0.4:
                fresh.append(f"X{r}")
                head.append(("class", f"X{r}", target))
            else:
                head.append(("class", rng.choice(_HEAD_CLASSES), target))
        labels.append(f"X_random_{r}")
        out.append(xml_rule(labels[-1], body, head))
    return XML_VARIABLES + "".join(out), labels


#: body atoms the table refuses (each with the word its message names)
NON_LOCAL_ATOMS: tuple[tuple[tuple[str, ...], str], ...] = (
    (("object", "hasDirection", "?x", "?a"), "hasDirection"),
    (("object", "occupiesCell", "?x", "?a"), "occupiesCell"),
    (("class", "Door", "front"), "names the individual"),
    (("object", "hasAffordance", "?x", "front"), "hasAffordance(?x, front)"),
    (("data", "stateProbability", "?a", 'rdf:datatype="&xsd;decimal">0.5'), "stateProbability"),
    (("class", "Door", "?b"), "not tied to the object"),
)

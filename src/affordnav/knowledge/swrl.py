"""SWRL rules read from their RDF serialisation (as Protégé / the OWL API write them).

A rule is a ``swrl:Imp`` with ``swrl:body`` and ``swrl:head``, each an ``rdf:List`` of atoms
(``swrl:AtomList`` nodes). We support the five atom kinds affordnav needs — class, object
property, data property, sameAs, differentFrom — over variables, named individuals and
literals. Built-ins, data-range atoms and class expressions as predicates are rejected: HermiT
rejects built-ins, and the native engine must stay a plain join. SWRL has no negation as
failure; a condition of the form "there is no ..." belongs in a SPARQL query, not in a rule.

Each rule is checked for DL-safety in the syntactic sense: every head variable occurs in the
body, and every variable is used consistently either for individuals or for data values.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

from rdflib import RDF, RDFS, XSD, BNode, Graph, Literal, Namespace, URIRef
from rdflib.term import Node

from affordnav.errors import AffordnavError

SWRL = Namespace("http://www.w3.org/2003/11/swrl#")
SWRLA = Namespace("http://swrl.stanford.edu/ontologies/3.3/swrla.owl#")


class RuleError(AffordnavError):
    """A SWRL rule is malformed, not DL-safe or uses an unsupported construct (exit code 2:
    the ontology that holds it is bad input; the compiler reports it as a TBoxError)."""

    exit_code = 2


@dataclass(frozen=True, order=True)
class Var:
    """A rule variable, named by its IRI (``urn:swrl:var#x`` or an ontology IRI)."""

    iri: str

    @property
    def name(self) -> str:
        for sep in ("#", "/", ":"):
            if sep in self.iri:
                return self.iri.rsplit(sep, 1)[1]
        return self.iri

    def __str__(self) -> str:
        return "?" + self.name


#: a term in an individual position
IArg = Var | URIRef
#: a term in a data-value position
DArg = Var | Literal
Term = Var | URIRef | Literal


@dataclass(frozen=True)
class ClassAtom:
    """``C(?x)`` — ``arg`` is an instance of the named class ``cls``."""

    cls: URIRef
    arg: IArg


@dataclass(frozen=True)
class ObjectPropertyAtom:
    """``p(?x, ?y)`` between two individuals."""

    prop: URIRef
    subject: IArg
    object: IArg


@dataclass(frozen=True)
class DataPropertyAtom:
    """``p(?x, v)`` from an individual to a data value."""

    prop: URIRef
    subject: IArg
    value: DArg


@dataclass(frozen=True)
class SameAsAtom:
    """``sameAs(?x, ?y)``."""

    left: IArg
    right: IArg


@dataclass(frozen=True)
class DifferentFromAtom:
    """``differentFrom(?x, ?y)``."""

    left: IArg
    right: IArg


Atom = ClassAtom | ObjectPropertyAtom | DataPropertyAtom | SameAsAtom | DifferentFromAtom


def atom_terms(atom: Atom) -> tuple[Term, ...]:
    """The arguments of an atom, in order."""
    if isinstance(atom, ClassAtom):
        return (atom.arg,)
    if isinstance(atom, ObjectPropertyAtom):
        return (atom.subject, atom.object)
    if isinstance(atom, DataPropertyAtom):
        return (atom.subject, atom.value)
    return (atom.left, atom.right)


def atom_variables(atom: Atom) -> frozenset[Var]:
    return frozenset(t for t in atom_terms(atom) if isinstance(t, Var))


@dataclass(frozen=True)
class Rule:
    """``body → head``; ``node`` is the ``swrl:Imp`` node, ``label`` its rdfs:label if any."""

    body: tuple[Atom, ...]
    head: tuple[Atom, ...]
    node: str
    label: str | None = None

    @property
    def name(self) -> str:
        return self.label or self.node

    def body_variables(self) -> frozenset[Var]:
        return frozenset().union(*(atom_variables(a) for a in self.body))

    def head_variables(self) -> frozenset[Var]:
        return frozenset().union(*(atom_variables(a) for a in self.head))

    def __str__(self) -> str:
        body = " ^ ".join(map(format_atom, self.body))
        return f"{body} -> {' ^ '.join(map(format_atom, self.head))}"


def _fmt_term(t: Term) -> str:
    if isinstance(t, Var):
        return str(t)
    if isinstance(t, Literal):
        return t.n3()
    return _local(t)


def _local(iri: URIRef) -> str:
    s = str(iri)
    return s.rsplit("#", 1)[-1] if "#" in s else s.rsplit("/", 1)[-1]


def format_atom(atom: Atom) -> str:
    """Human-readable SWRL syntax (as in Protégé's SWRLTab) for messages and docs."""
    args = ", ".join(_fmt_term(t) for t in atom_terms(atom))
    if isinstance(atom, ClassAtom):
        return f"{_local(atom.cls)}({args})"
    if isinstance(atom, (ObjectPropertyAtom, DataPropertyAtom)):
        return f"{_local(atom.prop)}({args})"
    if isinstance(atom, SameAsAtom):
        return f"sameAs({args})"
    return f"differentFrom({args})"


# --- parsing -------------------------------------------------------------------------------

_UNSUPPORTED = {
    SWRL.BuiltinAtom: "SWRL built-ins (swrl:BuiltinAtom) are not supported: HermiT rejects them "
    "and the native engine evaluates only DL-safe atoms",
    SWRL.DataRangeAtom: "data-range atoms (swrl:DataRangeAtom) are not supported",
}


def _node_label(node: Node) -> str:
    return f"_:{node}" if isinstance(node, BNode) else str(node)


def _one(graph: Graph, subject: Node, predicate: URIRef, where: str) -> Node:
    values = list(graph.objects(subject, predicate))
    if len(values) != 1:
        raise RuleError(f"{where}: expected exactly one {_local(predicate)}, found {len(values)}")
    return values[0]


def _list_items(graph: Graph, head: Node, where: str) -> list[Node]:
    items: list[Node] = []
    seen: set[Node] = set()
    node = head
    while node != RDF.nil:
        if node in seen:
            raise RuleError(f"{where}: cyclic atom list")
        seen.add(node)
        items.append(_one(graph, node, RDF.first, where))
        node = _one(graph, node, RDF.rest, where)
    return items


#: the namespace Protégé (the OWL API) names rule variables in
VARIABLE_NAMESPACE = "urn:swrl:var#"


def _term(graph: Graph, node: Node, variables: set[Node], where: str) -> Term:
    if isinstance(node, Literal):
        return node
    if node in variables or (node, RDF.type, SWRL.Variable) in graph:
        return Var(_node_label(node))
    if isinstance(node, URIRef) and str(node).startswith(VARIABLE_NAMESPACE):
        # an undeclared ?y was read as the individual <urn:swrl:var#y>: the rule never fired
        raise RuleError(f"{where}: <{node}> is named as a rule variable but not declared a "
                        "swrl:Variable, so it would be read as a named individual")
    if isinstance(node, URIRef):
        return node
    raise RuleError(f"atom argument {_node_label(node)} is neither a variable, an IRI nor a "
                    "literal")


def _iarg(term: Term, where: str) -> IArg:
    if isinstance(term, Literal):
        raise RuleError(f"{where}: literal {term.n3()} used where an individual is expected")
    return term


def _darg(term: Term, where: str) -> DArg:
    if isinstance(term, URIRef):
        raise RuleError(f"{where}: IRI <{term}> used where a data value is expected")
    return term


def _named(node: Node, what: str, where: str) -> URIRef:
    if not isinstance(node, URIRef):
        raise RuleError(f"{where}: the {what} must be a named entity, not a class/property "
                        "expression")
    return node


def _atom(graph: Graph, node: Node, variables: set[Node], where: str) -> Atom:
    kinds = set(graph.objects(node, RDF.type))
    for kind, message in _UNSUPPORTED.items():
        if kind in kinds:
            raise RuleError(f"{where}: {message}")

    def arg(n: int) -> Term:
        return _term(graph, _one(graph, node, SWRL[f"argument{n}"], where), variables, where)

    if SWRL.ClassAtom in kinds:
        cls = _named(_one(graph, node, SWRL.classPredicate, where), "class predicate", where)
        return ClassAtom(cls, _iarg(arg(1), where))
    if SWRL.IndividualPropertyAtom in kinds:
        prop = _named(_one(graph, node, SWRL.propertyPredicate, where), "property", where)
        return ObjectPropertyAtom(prop, _iarg(arg(1), where), _iarg(arg(2), where))
    if SWRL.DatavaluedPropertyAtom in kinds:
        prop = _named(_one(graph, node, SWRL.propertyPredicate, where), "property", where)
        return DataPropertyAtom(prop, _iarg(arg(1), where), _darg(arg(2), where))
    if SWRL.SameIndividualAtom in kinds:
        return SameAsAtom(_iarg(arg(1), where), _iarg(arg(2), where))
    if SWRL.DifferentIndividualsAtom in kinds:
        return DifferentFromAtom(_iarg(arg(1), where), _iarg(arg(2), where))
    raise RuleError(f"{where}: atom {_node_label(node)} has no supported SWRL atom type")


def check_rule(rule: Rule) -> None:
    """Raise :class:`RuleError` unless ``rule`` is syntactically DL-safe and well-sorted."""
    where = f"rule {rule.name}"
    if not rule.head:
        raise RuleError(f"{where}: empty head (a negative constraint) is not supported")
    unsafe = rule.head_variables() - rule.body_variables()
    if unsafe:
        names = ", ".join(sorted(str(v) for v in unsafe))
        raise RuleError(f"{where}: not DL-safe, head variable(s) {names} do not occur in the body")
    individual: set[Var] = set()
    data: set[Var] = set()
    for atom in rule.body + rule.head:
        if isinstance(atom, DataPropertyAtom):
            if isinstance(atom.subject, Var):
                individual.add(atom.subject)
            if isinstance(atom.value, Var):
                data.add(atom.value)
        else:
            individual |= atom_variables(atom)
    mixed = individual & data
    if mixed:
        names = ", ".join(sorted(str(v) for v in mixed))
        raise RuleError(f"{where}: variable(s) {names} used both for individuals and data values")


def iter_rule_nodes(graph: Graph) -> Iterator[Node]:
    """The ``swrl:Imp`` nodes of ``graph``, ordered by label (then node) for stable messages."""
    def key(node: Node) -> tuple[str, str]:
        label = graph.value(node, RDFS.label)
        return (str(label) if label is not None else "", _node_label(node))

    return iter(sorted(set(graph.subjects(RDF.type, SWRL.Imp)), key=key))


def parse_rule(graph: Graph, node: Node) -> Rule:
    """Parse and check the rule at ``node``."""
    label = graph.value(node, RDFS.label)
    name = str(label) if label is not None else _node_label(node)
    where = f"rule {name}"
    variables = set(graph.subjects(RDF.type, SWRL.Variable))
    body_nodes = list(graph.objects(node, SWRL.body))
    body_list = body_nodes[0] if len(body_nodes) == 1 else None
    if len(body_nodes) > 1:
        raise RuleError(f"{where}: more than one swrl:body")
    head_list = _one(graph, node, SWRL.head, where)
    body = tuple(
        _atom(graph, n, variables, where)
        for n in (_list_items(graph, body_list, where) if body_list is not None else [])
    )
    head = tuple(_atom(graph, n, variables, where) for n in _list_items(graph, head_list, where))
    rule = Rule(body=body, head=head, node=_node_label(node),
                label=str(label) if label is not None else None)
    check_rule(rule)
    return rule


def is_enabled(graph: Graph, node: Node) -> bool:
    """False for a rule switched off in Protégé's SWRLTab (``swrla:isRuleEnabled false``).

    A rule without the annotation is enabled. Any value but one valid xsd:boolean is a
    RuleError: a plain ``"false"`` was read as enabled and an ill-typed ``"yes"^^xsd:boolean``
    as disabled, and the OWL API (Protégé) reads such values in its own way again.
    """
    flags = set(graph.objects(node, SWRLA.isRuleEnabled))
    if not flags:
        return True
    flag = next(iter(flags))
    if len(flags) > 1 or not (isinstance(flag, Literal) and flag.datatype == XSD.boolean
                              and not flag.ill_typed):
        label = graph.value(node, RDFS.label)
        name = str(label) if label is not None else _node_label(node)
        found = ", ".join(sorted(_flag_text(f) for f in flags))
        raise RuleError(f"rule {name}: swrla:isRuleEnabled must be one xsd:boolean, true or "
                        f"false (found {found[:120]})")
    return flag.toPython() is True


def _flag_text(flag: Node) -> str:
    if isinstance(flag, Literal) and flag.datatype == XSD.boolean and flag.ill_typed:
        return "an ill-typed xsd:boolean"  # rdflib keeps only its normalised lexical form
    if isinstance(flag, Literal):
        kind = f"^^{_local(flag.datatype)}" if flag.datatype else (
            f"@{flag.language}" if flag.language else " (a plain string)")
        return f"{str(flag)[:40]!r}{kind}"
    return _node_label(flag)


def without_disabled_rules(graph: Graph) -> Graph:
    """``graph`` itself when every rule is enabled, else a copy without the disabled rules
    (their ``swrl:Imp`` node and the blank-node atom lists below it), for reasoners such as
    Pellet that would otherwise apply them."""
    disabled = [n for n in graph.subjects(RDF.type, SWRL.Imp) if not is_enabled(graph, n)]
    if not disabled:
        return graph
    drop: set[Node] = set()
    frontier: list[Node] = list(disabled)
    while frontier:
        node = frontier.pop()
        if node in drop:
            continue
        drop.add(node)
        frontier.extend(o for o in graph.objects(node, None)
                        if isinstance(o, BNode) and o not in drop)
    out = Graph()
    for prefix, namespace in graph.namespace_manager.namespaces():
        out.bind(prefix, namespace)
    out.addN((s, p, o, out) for s, p, o in graph if s not in drop)
    return out


def parse_rules(graph: Graph) -> tuple[Rule, ...]:
    """Every enabled ``swrl:Imp`` rule of ``graph``, parsed and checked."""
    return tuple(parse_rule(graph, node) for node in iter_rule_nodes(graph)
                 if is_enabled(graph, node))

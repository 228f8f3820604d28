"""The TBox's SWRL rules as an executable program: parsed, checked and compiled once.

A :class:`RuleProgram` holds the enabled rules (``knowledge/swrl.py``), the axiom tables the
native engine saturates facts with (``knowledge/schema.py``) and the vocabulary the rules can
read or conclude, so that the engine (``reasoning/rules/native.py``) loads only those facts.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from rdflib import OWL, Graph, URIRef

from affordnav.errors import TBoxError
from affordnav.knowledge.schema import Schema, SchemaTooLarge, build_schema
from affordnav.knowledge.swrl import (
    ClassAtom,
    DataPropertyAtom,
    ObjectPropertyAtom,
    Rule,
    RuleError,
    SameAsAtom,
    Var,
    atom_variables,
    parse_rules,
)

SAME = OWL.sameAs
DIFFERENT = OWL.differentFrom


@dataclass(frozen=True)
class RuleVocabulary:
    """What the engine must load (``classes``/``properties``) and what it reports (``head_*``)."""

    classes: frozenset[URIRef]
    properties: frozenset[URIRef]
    head_classes: frozenset[URIRef]
    head_properties: frozenset[URIRef]


def _check_bindable(rule: Rule) -> None:
    """Every body variable must be bound by a class or property atom (or by sameAs from a
    bound term); the engine never enumerates "all individuals"."""
    bound: set[Var] = set()
    for atom in rule.body:
        if isinstance(atom, (ClassAtom, ObjectPropertyAtom, DataPropertyAtom)):
            bound |= atom_variables(atom)
    changed = True
    while changed:
        changed = False
        for atom in rule.body:
            if isinstance(atom, SameAsAtom):
                vs = atom_variables(atom)
                left_ok = not isinstance(atom.left, Var) or atom.left in bound
                right_ok = not isinstance(atom.right, Var) or atom.right in bound
                if (left_ok or right_ok) and not vs <= bound:
                    bound |= vs
                    changed = True
    free = rule.body_variables() - bound
    if free:
        names = ", ".join(sorted(map(str, free)))
        raise RuleError(f"rule {rule.name}: variable(s) {names} occur only in sameAs/"
                        "differentFrom atoms; the native engine needs a class or property atom "
                        "to bind them")
    for atom in rule.body + rule.head:
        if isinstance(atom, ClassAtom) and atom.cls == OWL.Thing:
            raise RuleError(f"rule {rule.name}: owl:Thing atoms are not supported by the native "
                            "engine")


def rule_vocabulary(rules: Sequence[Rule], schema: Schema) -> RuleVocabulary:
    """The facts the rules can use or produce, closed backwards under the schema."""
    classes: set[URIRef] = set()
    props: set[URIRef] = {SAME}
    head_c: set[URIRef] = set()
    head_p: set[URIRef] = set()
    uses_different = False
    for rule in rules:
        _check_bindable(rule)
        for part, is_head in ((rule.body, False), (rule.head, True)):
            for atom in part:
                if isinstance(atom, ClassAtom):
                    classes.add(atom.cls)
                    if is_head:
                        head_c.add(atom.cls)
                elif isinstance(atom, (ObjectPropertyAtom, DataPropertyAtom)):
                    props.add(atom.prop)
                    if is_head:
                        head_p.add(atom.prop)
                        if isinstance(atom, ObjectPropertyAtom):
                            head_p.update(schema.inverses.get(atom.prop, ()))
                elif isinstance(atom, SameAsAtom):
                    if is_head:
                        head_p.add(SAME)
                else:
                    uses_different = True
                    if is_head:
                        head_p.add(DIFFERENT)
    props |= head_p
    if uses_different or SAME in head_p:
        # a rule that concludes sameAs can contradict a stated or disjointness-given
        # differentFrom: without them the engine answered an inconsistent ontology
        props.add(DIFFERENT)
        for c, d in schema.disjoint:
            classes.update((c, d))
    while True:
        before = (len(classes), len(props))
        for c in list(classes):
            classes |= schema.subs(c)
        for c, conj in schema.intersections:
            if c in classes:
                classes |= conj
        for k, p, d in schema.some:
            if k in classes:
                classes.add(d)
                props.add(p)
        for k, p, d in schema.only:
            if d in classes or (k in classes and p in schema.transitive):
                classes.add(k)
                props.add(p)
        for p in list(props):
            props |= schema.subprops(p)
            props |= schema.inverses.get(p, frozenset())
        for table in (schema.domains, schema.ranges):
            props.update(p for p, cs in table.items() if cs & classes)
        if (len(classes), len(props)) == before:
            break
    return RuleVocabulary(
        frozenset(classes), frozenset(props), frozenset(head_c), frozenset(head_p)
    )


@dataclass(frozen=True)
class RuleProgram:
    """A TBox's enabled rules, its axioms as lookup tables, and the vocabulary the rules touch."""

    rules: tuple[Rule, ...]
    schema: Schema
    vocab: RuleVocabulary


def compile_rules(*graphs: Graph, source: str = "<TBox>") -> RuleProgram:
    """Parse the enabled rules and the axioms of ``graphs``; a bad rule is a TBoxError."""
    try:
        rules: list[Rule] = []
        for g in graphs:
            rules.extend(parse_rules(g))
        schema = build_schema(graphs)
        return RuleProgram(tuple(rules), schema, rule_vocabulary(rules, schema))
    except RuleError as exc:
        raise TBoxError(source, "SWRL", str(exc)) from None
    except SchemaTooLarge as exc:
        raise TBoxError(source, "class hierarchy", str(exc)) from None

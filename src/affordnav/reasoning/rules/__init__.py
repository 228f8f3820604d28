"""SWRL rules of the TBox applied to a scene ABox: one entry point, two engines.

``infer(abox)`` returns the inferred triples (an rdflib Graph) — by default from the native
engine (:mod:`affordnav.reasoning.rules.native`, pure Python, no JVM), with ``reasoner="pellet"``
from Pellet through owlready2 (:mod:`affordnav.reasoning.rules.pellet`). Both report the same thing:
every entailed fact over the rule-head vocabulary about named individuals that the input does not
state (docs/rules.md).
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass
from functools import cache
from typing import Literal

from rdflib import Graph

from affordnav.errors import ReasonerError
from affordnav.reasoning.rules.native import Vocabulary, evaluate, vocabulary
from affordnav.reasoning.rules.schema import Schema, build_schema, has_schema
from affordnav.reasoning.rules.swrl import SWRL, Rule, RuleError, parse_rules

__all__ = ["infer", "load_rules", "compile_tbox", "CompiledRules", "Rule", "RuleError",
           "ReasonerError"]

Reasoner = Literal["native", "pellet"]


@dataclass(frozen=True)
class CompiledRules:
    """A TBox's rules, its axioms as lookup tables, and the vocabulary the rules touch."""

    rules: tuple[Rule, ...]
    schema: Schema
    vocab: Vocabulary


def compile_graphs(*graphs: Graph) -> CompiledRules:
    """Parse the rules and axioms of ``graphs`` (not cached)."""
    rules: list[Rule] = []
    for g in graphs:
        rules.extend(parse_rules(g))
    schema = build_schema(graphs)
    return CompiledRules(tuple(rules), schema, vocabulary(rules, schema))


_cache: weakref.WeakKeyDictionary[Graph, tuple[int, CompiledRules]] = weakref.WeakKeyDictionary()


def compile_tbox(tbox: Graph | None = None) -> CompiledRules:
    """The compiled rules of ``tbox`` (the bundled TBox if ``None``), cached per graph object.

    A cached entry is reused while the graph keeps its size; mutate-and-reuse of a TBox graph
    with the same triple count is not detected (copy the graph instead).
    """
    if tbox is None:
        return _bundled()
    hit = _cache.get(tbox)
    if hit is not None and hit[0] == len(tbox):
        return hit[1]
    compiled = compile_graphs(tbox)
    _cache[tbox] = (len(tbox), compiled)
    return compiled


@cache
def bundled_tbox() -> Graph:
    """The bundled TBox ``ontology/affordnav.owl``, parsed once. Do not modify it."""
    from affordnav.resources import tbox_path

    return Graph().parse(tbox_path(), format="xml")


@cache
def _bundled() -> CompiledRules:
    return compile_graphs(bundled_tbox())


def load_rules(tbox: Graph | None = None) -> tuple[Rule, ...]:
    """The parsed SWRL rules of ``tbox`` (the bundled TBox if ``None``)."""
    return compile_tbox(tbox).rules


def _needs_own_compile(abox: Graph) -> bool:
    return has_schema(abox) or (None, None, SWRL.Imp) in abox


def infer(abox: Graph, tbox: Graph | None = None, reasoner: Reasoner = "native", *,
          in_place: bool = False) -> Graph:
    """The triples the TBox rules (and the axioms they depend on) add to ``abox``.

    ``tbox`` defaults to the bundled TBox. With ``in_place=True`` the result is also added to
    ``abox``. Raises :class:`ReasonerError` (a :class:`RuleError` for a bad rule) if the
    reasoning cannot run or the ontology is inconsistent.
    """
    tbox_graph = tbox if tbox is not None else bundled_tbox()
    if reasoner == "native":
        compiled = (compile_graphs(tbox_graph, abox) if _needs_own_compile(abox)
                    else compile_tbox(tbox))
        result = evaluate([abox, tbox_graph], compiled.rules, compiled.schema, compiled.vocab)
    elif reasoner == "pellet":
        from affordnav.reasoning.rules.pellet import infer_pellet

        compiled = (compile_graphs(tbox_graph, abox) if _needs_own_compile(abox)
                    else compile_tbox(tbox))
        result = infer_pellet(abox, tbox_graph, compiled.vocab)
    else:
        raise ReasonerError(f"unknown reasoner {reasoner!r} (expected 'native' or 'pellet')")
    if in_place:
        for triple in result:
            abox.add(triple)
    return result

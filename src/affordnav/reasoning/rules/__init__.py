"""The knowledge base's SWRL rules applied to a scene ABox: one entry point, two engines.

``infer(abox, kb)`` returns the inferred triples (an rdflib Graph) — by default from the native
engine (:mod:`affordnav.reasoning.rules.native`, pure Python, no JVM), with
``reasoner="pellet"`` from Pellet through owlready2 (:mod:`affordnav.reasoning.rules.pellet`).
Both report the same thing: every entailed fact over the rule-head vocabulary about named
individuals that the input does not state (docs/rules.md). Rules switched off in the TBox
(``swrla:isRuleEnabled false``) are applied by neither.
"""

from __future__ import annotations

import weakref
from typing import Literal

from rdflib import Graph

from affordnav.errors import ReasonerError
from affordnav.knowledge.base import KnowledgeBase, bundled
from affordnav.knowledge.rules import RuleProgram, compile_rules
from affordnav.knowledge.schema import has_schema
from affordnav.knowledge.swrl import SWRL
from affordnav.reasoning.rules.native import evaluate

__all__ = ["infer", "Reasoner"]

Reasoner = Literal["native", "pellet"]


_programs: weakref.WeakKeyDictionary[Graph, tuple[int, RuleProgram]] = (
    weakref.WeakKeyDictionary()
)


def _tbox_program(tbox: Graph) -> RuleProgram:
    """The program of a bare TBox graph (a test fixture, an ontology of one's own), compiled
    once per graph while it keeps its size."""
    hit = _programs.get(tbox)
    if hit is not None and hit[0] == len(tbox):
        return hit[1]
    program = compile_rules(tbox, source="<TBox graph>")
    _programs[tbox] = (len(tbox), program)
    return program


def _program(abox: Graph, tbox: Graph, base: RuleProgram, source: str) -> RuleProgram:
    """``base``, or one compiled with the ABox's own axioms and rules when it has any."""
    if has_schema(abox) or (None, None, SWRL.Imp) in abox:
        return compile_rules(tbox, abox, source=source)
    return base


def infer(abox: Graph, kb: KnowledgeBase | Graph | None = None, reasoner: Reasoner = "native",
          *, in_place: bool = False, source: str = "<scene>") -> Graph:
    """The triples the TBox rules (and the axioms they depend on) add to ``abox``.

    ``kb`` is the knowledge base (default: the bundled one) or a bare TBox graph. With
    ``in_place=True`` the result is also added to ``abox``. Raises :class:`ReasonerError` if
    the reasoning cannot run or the ontology is inconsistent, a TBoxError for a bad rule.
    """
    if isinstance(kb, Graph):
        tbox, base, tbox_source = kb, _tbox_program(kb), "<TBox graph>"
    else:
        kb = kb or bundled()
        tbox, base, tbox_source = kb.tbox, kb.rules, kb.source
    program = _program(abox, tbox, base, source)
    if reasoner == "native":
        result = evaluate([abox], program.rules, program.schema, program.vocab, fixed=[tbox])
    elif reasoner == "pellet":
        from affordnav.reasoning.rules.pellet import infer_pellet

        try:
            result = infer_pellet(abox, tbox, program.vocab)
        except ReasonerError as exc:  # name what was reasoned over: the scene and its TBox
            raise ReasonerError(f"{source} with the TBox {tbox_source}: {exc}") from None
    else:
        raise ReasonerError(f"unknown reasoner {reasoner!r} (expected 'native' or 'pellet')")
    if in_place:
        for triple in result:
            abox.add(triple)
    return result


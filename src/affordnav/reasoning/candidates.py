"""Admissible unfulfilled affordances of a reasoned scene, enumerated by SPARQL.

The candidate set is the answer of the knowledge base's ``admissible-candidates`` query over
the scene ABox, the rules' inferred triples and the TBox (``reasoning/sparql.py``) — not a
Python loop over objects.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from rdflib import Graph

from affordnav.knowledge.base import KnowledgeBase
from affordnav.reasoning.sparql import QueryEngine, Row, select

#: the bundled query (ontology/queries/admissible-candidates.rq) the explainer asks
QUERY_NAME = "admissible-candidates"


@dataclass(frozen=True)
class CandidatePair:
    """An admissible intervention h(x, a): object id and affordance name."""

    object_id: str
    affordance: str
    object_iri: str
    affordance_iri: str


def admissible_candidates(
    abox: Graph,
    inferred: Graph,
    kb: KnowledgeBase,
    engine: QueryEngine = "oxigraph",
) -> list[CandidatePair]:
    """The admissible (object, affordance) pairs, in object-id then affordance order."""
    return pairs_of(select(kb.query(QUERY_NAME), abox, inferred, kb.tbox, engine), kb)


def pairs_of(rows: Sequence[Row], kb: KnowledgeBase) -> list[CandidatePair]:
    """The candidate pairs of the candidate query's rows."""
    by_iri = {info.iri: name for name, info in kb.vocabulary.affordances.items()}
    pairs: set[CandidatePair] = set()
    for object_id, obj, aff, aff_class in rows:
        name = by_iri.get(aff_class)
        if name is None:  # a superclass such as an:Affordance itself matched
            continue
        pairs.add(CandidatePair(object_id, name, obj, aff))
    return sorted(pairs, key=lambda p: (p.object_id, p.affordance))

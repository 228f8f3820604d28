"""Which objects of a reasoned scene no longer block their cells, under one cost profile.

A profile's passability criterion is TBox data (``an:combination``): either a class the SWRL
rules conclude (``an:passableClass``, e.g. the default profile's an:PassableObject from the
rules R2) or a bundled SPARQL query (``an:passabilityQuery``, e.g. the paper profile's
``passable-all-fulfilled``, which needs negation as failure). This module reads the answer off
the rules' conclusions or runs the query; nothing here knows what makes an object passable.
"""

from __future__ import annotations

from rdflib import RDF, Graph, URIRef

from affordnav.graph_index import subjects_with
from affordnav.knowledge import vocab
from affordnav.knowledge.base import KnowledgeBase
from affordnav.knowledge.model import CostProfile
from affordnav.reasoning.candidates import QUERY_NAME as CANDIDATE_QUERY
from affordnav.reasoning.candidates import CandidatePair, pairs_of
from affordnav.reasoning.sparql import QueryEngine, select, select_all


def passable_objects(
    abox: Graph,
    inferred: Graph,
    kb: KnowledgeBase,
    profile: CostProfile,
    engine: QueryEngine = "oxigraph",
) -> frozenset[str]:
    """The IRIs of the scene's objects that are passable under ``profile``."""
    criterion = profile.criterion
    if criterion.passable_class is not None:
        cls = URIRef(criterion.passable_class)
        return frozenset(
            str(s) for g in (abox, inferred) for s in subjects_with(g, RDF.type, cls)
            if isinstance(s, URIRef)
        )
    assert criterion.query is not None  # the TBox reader guarantees one of the two
    rows = select(kb.query(criterion.query), abox, inferred, kb.tbox, engine)
    return frozenset(row[0] for row in rows)


def passable_ids(
    abox: Graph,
    inferred: Graph,
    kb: KnowledgeBase,
    profile: CostProfile,
    engine: QueryEngine = "oxigraph",
) -> frozenset[str]:
    """The ids (``an:objectId``) of the scene's objects passable under ``profile``."""
    return ids_of(abox, passable_objects(abox, inferred, kb, profile, engine))


def ids_of(abox: Graph, iris: frozenset[str]) -> frozenset[str]:
    """The ``an:objectId`` of each object IRI (objects without one are left out)."""
    out: set[str] = set()
    for iri in iris:
        object_id = abox.value(URIRef(iri), vocab.objectId)
        if object_id is not None:
            out.add(str(object_id))
    return frozenset(out)


def scene_conclusions(
    abox: Graph,
    inferred: Graph,
    kb: KnowledgeBase,
    profile: CostProfile,
    engine: QueryEngine = "oxigraph",
) -> tuple[list[CandidatePair], frozenset[str]]:
    """The scene's admissible candidates and the ids of its passable objects, the scene
    loaded into the query store once for both questions."""
    criterion = profile.criterion
    texts = [kb.query(CANDIDATE_QUERY)]
    if criterion.query is not None:
        texts.append(kb.query(criterion.query))
    rows = select_all(texts, abox, inferred, kb.tbox, engine)
    pairs = pairs_of(rows[0], kb)
    if criterion.query is not None:
        passable = frozenset(row[0] for row in rows[1])
    else:
        passable = passable_objects(abox, inferred, kb, profile, engine)
    return pairs, ids_of(abox, passable)

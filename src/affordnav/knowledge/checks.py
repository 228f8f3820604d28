"""The knowledge base checked against its own quality checks (``ontology/checks/*.rq``).

Each check is a SPARQL query that must return no rows (ODK style): a type without a cost rule,
an admitted affordance its OWL axioms do not mirror, a term without a label, ... Run over the
TBox, a row is a defect a knowledge engineer should fix; ``affordnav validate`` with no scene
(and ``--tbox FILE`` for an edited copy) reports them one line each.
"""

from __future__ import annotations

from affordnav import resources
from affordnav.knowledge.base import KnowledgeBase


def tbox_violations(kb: KnowledgeBase) -> list[str]:
    """One line per row of every ``*-violation.rq`` check over the TBox, sorted."""
    from rdflib.plugins.sparql import prepareQuery

    lines: list[str] = []
    for path in resources.check_queries():
        query = prepareQuery(path.read_text(encoding="utf-8"))
        name = path.stem.removesuffix("-violation")
        for row in kb.tbox.query(query):
            values = ", ".join(_show(v) for v in row)  # type: ignore[union-attr]
            lines.append(f"{kb.source}: {name}: {values}")
    return sorted(lines)


def _show(term: object) -> str:
    text = str(term)
    prefix = "https://w3id.org/affordnav/affordnav.owl#"
    return "an:" + text[len(prefix):] if text.startswith(prefix) else text

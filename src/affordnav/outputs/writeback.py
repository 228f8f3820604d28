"""Write an explanation back into OWL: the scene ABox plus one an:ExplanationFactor per factor.

The output is a new ontology (IRI ``<scene IRI>/explained``) that still imports the TBox and
holds the scene's individuals under their own IRIs, so SPARQL can join a factor to its object
and affordance. Factor individuals live in the output's namespace (``…/explained#factor_1``)
and can never collide with an object id. It is written as RDF/XML beside the input
(``<stem>.explained.owl``) and never over it. See docs/queries.md for the model.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from rdflib import OWL, RDF, RDFS, XSD, Graph, Literal, Namespace, URIRef
from rdflib.term import Node

from affordnav.errors import OutputError
from affordnav.explanation.result import Explanation, Factor
from affordnav.knowledge import vocab
from affordnav.knowledge.base import KnowledgeBase, bundled
from affordnav.scene.model import Scene

if TYPE_CHECKING:
    from affordnav.explanation.joint import JointExplanation

PROV = Namespace("http://www.w3.org/ns/prov#")
EXPLAINED_SUFFIX = "/explained"
JOINT_SUFFIX = "/explained-joint"
"""The joint write-back's ontology IRI suffix: both files can be loaded side by side."""


def double(value: float) -> Literal:
    """An ``xsd:double`` literal; infinity is written ``"INF"`` as OWL 2 and XSD spell it."""
    if math.isnan(value):
        raise ValueError("NaN cannot be written as a cost or utility")
    if math.isinf(value):
        # normalize=False: rdflib would otherwise rewrite the lexical form to "inf"
        return Literal("INF" if value > 0 else "-INF", datatype=XSD.double, normalize=False)
    return Literal(repr(float(value)), datatype=XSD.double)


def scene_ontology_iri(graph: Graph) -> URIRef:
    """The IRI of the one ``owl:Ontology`` a scene ABox declares."""
    found = [s for s in graph.subjects(RDF.type, OWL.Ontology) if isinstance(s, URIRef)]
    if len(found) != 1:
        raise ValueError(f"a scene ABox declares exactly one ontology, found {len(found)}")
    return found[0]


def explanation_graph(
    scene: Scene, explanation: Explanation, kb: KnowledgeBase | None = None
) -> Graph:
    """The scene ABox (``owl_io.scene_to_graph``) with the explanation's factors added."""
    kb = kb or bundled()
    graph, ns = _explained_scene(
        scene, explanation.scene_name, explanation.timestep, explanation.sentence,
        EXPLAINED_SUFFIX, kb,
    )
    for factor in explanation.factors:
        _add_factor(graph, ns, factor, kb)
    return graph


def _explained_scene(
    scene: Scene, scene_name: str, timestep: int, sentence: str, suffix: str,
    kb: KnowledgeBase,
) -> tuple[Graph, Namespace]:
    """The scene ABox re-headed as ``<scene IRI><suffix>``, and the namespace for factors."""
    from affordnav.scene.owl_io import scene_to_graph

    if (scene_name, timestep) != (scene.name, scene.timestep):
        raise ValueError(
            f"explanation of {scene_name!r} t={timestep} does not "
            f"belong to scene {scene.name!r} t={scene.timestep}"
        )
    graph = scene_to_graph(scene, kb)
    source = scene_ontology_iri(graph)
    target = URIRef(str(source) + suffix)
    for p, o in list(graph.predicate_objects(source)):
        graph.remove((source, p, o))
        if p != OWL.versionIRI:
            graph.add((target, p, o))
    graph.add((target, RDF.type, OWL.Ontology))
    graph.add((target, OWL.imports, URIRef(vocab.ONTOLOGY_IRI)))
    graph.add((target, PROV.wasDerivedFrom, source))
    graph.add((PROV.wasDerivedFrom, RDF.type, OWL.AnnotationProperty))
    graph.add((target, RDFS.comment, Literal(sentence, datatype=XSD.string)))
    ns = Namespace(str(target) + "#")
    graph.bind("explained", ns)
    graph.bind("an", vocab.AN)
    return graph, ns


def joint_explanation_graph(
    scene: Scene, joint: JointExplanation, kb: KnowledgeBase | None = None
) -> Graph:
    """The scene ABox with the joint set as one ``an:ExplanationFactor`` (rank 1).

    The factor has an ``an:aboutObject`` per distinct member object and an
    ``an:aboutAffordance`` per member (the scene's ``#<id>__<affordance>`` individuals), the
    set's C0 and C as ``an:baselineCost``/``an:hypotheticalCost`` and U(C0, C) as
    ``an:utility``. An empty set writes the scene with no factor. See docs/joint.md.
    """
    from affordnav.explanation.ranking import utility

    kb = kb or bundled()
    graph, ns = _explained_scene(
        scene, joint.scene_name, joint.timestep, joint.sentence, JOINT_SUFFIX, kb
    )
    if not joint.members:
        return graph
    node = ns["factor_1"]
    changes = " + ".join(f"{m.affordance} {m.object_id}" for m in joint.members)
    graph.add((node, RDF.type, OWL.NamedIndividual))
    graph.add((node, RDF.type, vocab.ExplanationFactor))
    graph.add((node, RDFS.label, Literal(f"joint factor 1: {changes}", datatype=XSD.string)))
    objects: dict[str, URIRef] = {}
    for m in joint.members:
        if m.object_id not in objects:
            objects[m.object_id] = _object_individual(graph, m.object_id)
            graph.add((node, vocab.aboutObject, objects[m.object_id]))
    for m in joint.members:
        aff = _affordance_individual(graph, objects[m.object_id], m.object_id, m.affordance, kb)
        graph.add((node, vocab.aboutAffordance, aff))
    c0, c = joint.baseline_cost, joint.resulting_cost
    graph.add((node, vocab.rank, Literal(1, datatype=XSD.integer)))
    graph.add((node, vocab.utility, double(utility(c0, c))))
    graph.add((node, vocab.baselineCost, double(c0)))
    graph.add((node, vocab.hypotheticalCost, double(c)))
    graph.add((node, vocab.restoresFeasibility, Literal(
        joint.restores_feasibility, datatype=XSD.boolean
    )))
    graph.add((node, vocab.sentence, Literal(joint.sentence, datatype=XSD.string)))
    return graph


def _add_factor(graph: Graph, ns: Namespace, factor: Factor, kb: KnowledgeBase) -> None:
    cand = factor.candidate
    obj = _object_individual(graph, cand.object_id)
    aff = _affordance_individual(graph, obj, cand.object_id, cand.affordance, kb)
    node = ns[f"factor_{factor.rank}"]
    if (node, RDF.type, vocab.ExplanationFactor) in graph:
        raise ValueError(f"two explanation factors share rank {factor.rank}")
    graph.add((node, RDF.type, OWL.NamedIndividual))
    graph.add((node, RDF.type, vocab.ExplanationFactor))
    graph.add((node, RDFS.label, Literal(
        f"factor {factor.rank}: {cand.affordance} {cand.object_id}", datatype=XSD.string
    )))
    graph.add((node, vocab.aboutObject, obj))
    graph.add((node, vocab.aboutAffordance, aff))
    graph.add((node, vocab.rank, Literal(factor.rank, datatype=XSD.integer)))
    graph.add((node, vocab.utility, double(cand.utility)))
    graph.add((node, vocab.baselineCost, double(cand.baseline_cost)))
    graph.add((node, vocab.hypotheticalCost, double(cand.hypothetical_cost)))
    graph.add((node, vocab.restoresFeasibility, Literal(
        cand.restores_feasibility, datatype=XSD.boolean
    )))
    graph.add((node, vocab.sentence, Literal(factor.sentence, datatype=XSD.string)))


def _object_individual(graph: Graph, object_id: str) -> URIRef:
    """The individual whose ``an:objectId`` is ``object_id`` (compared as text)."""
    found = {
        s for s, o in graph.subject_objects(vocab.objectId)
        if isinstance(s, URIRef) and str(o) == object_id
    }
    if len(found) != 1:
        raise ValueError(f"the scene ABox has {len(found)} individuals with id {object_id!r}")
    return found.pop()


def _affordance_individual(
    graph: Graph, obj: URIRef, object_id: str, name: str, kb: KnowledgeBase
) -> URIRef:
    info = kb.vocabulary.affordances.get(name)
    if info is None:
        raise ValueError(f"affordance {name!r} is not in the TBox")
    cls = URIRef(info.iri)
    found = {
        a for a in graph.objects(obj, vocab.hasAffordance)
        if isinstance(a, URIRef) and (a, RDF.type, cls) in graph
    }
    if len(found) != 1:
        raise ValueError(f"{object_id!r} has {len(found)} affordance individuals of {name!r}")
    return found.pop()


def explained_path(input_path: Path) -> Path:
    """Where the explained scene goes by default: ``<stem>.explained.owl`` beside the input."""
    return input_path.with_name(f"{input_path.stem}.explained.owl")


def write_explained(
    scene: Scene,
    explanation: Explanation,
    out_path: str | Path | None = None,
    input_path: str | Path | None = None,
    kb: KnowledgeBase | None = None,
) -> Path:
    """Write the explained scene as RDF/XML, atomically; return the path written.

    ``out_path`` defaults to :func:`explained_path` of ``input_path``. Refuses (OutputError)
    to write over the input file.
    """
    return _write(
        lambda: explained_rdfxml(scene, explanation, kb), out_path, input_path, explained_path
    )


def explained_joint_path(input_path: Path) -> Path:
    """The joint write-back's default: ``<stem>.joint.explained.owl`` beside the input."""
    return input_path.with_name(f"{input_path.stem}.joint.explained.owl")


def write_explained_joint(
    scene: Scene,
    joint: JointExplanation,
    out_path: str | Path | None = None,
    input_path: str | Path | None = None,
    kb: KnowledgeBase | None = None,
) -> Path:
    """Write the joint write-back as RDF/XML, atomically; return the path written.

    Like :func:`write_explained`; ``out_path`` defaults to :func:`explained_joint_path`.
    """
    return _write(
        lambda: joint_rdfxml(scene, joint, kb), out_path, input_path, explained_joint_path
    )


def joint_rdfxml(scene: Scene, joint: JointExplanation, kb: KnowledgeBase | None = None) -> bytes:
    """The joint write-back's file content, laid out like :func:`explained_rdfxml`'s."""
    from affordnav.scene.owl_io import graph_to_rdfxml, scene_iri

    graph = joint_explanation_graph(scene, joint, kb)
    header = URIRef(scene_iri(scene) + JOINT_SUFFIX)
    factors = sorted(graph.subjects(RDF.type, vocab.ExplanationFactor), key=_rank_of(graph))
    return graph_to_rdfxml(graph, base=scene_iri(scene), order=[header, *factors])


def _write(
    content: Callable[[], bytes],
    out_path: str | Path | None,
    input_path: str | Path | None,
    default: Callable[[Path], Path],
) -> Path:
    """Write ``content()`` to ``out_path`` (default: ``default(input_path)``), atomically."""
    from affordnav.outputs.atomic import atomic_write_bytes, refuse_inputs

    source = Path(input_path) if input_path is not None else None
    if out_path is None:
        if source is None:
            raise OutputError("(no path)", "give an output path or the input scene's path")
        target = default(source)
    else:
        target = Path(out_path)
    inputs = [source] if source is not None else []
    refuse_inputs(target, inputs)  # before any work: the input must survive a failed run
    return atomic_write_bytes(target, content(), inputs=inputs)


def explained_rdfxml(
    scene: Scene, explanation: Explanation, kb: KnowledgeBase | None = None
) -> bytes:
    """The file content: deterministic RDF/XML in the scene files' (Protégé's) layout.

    The ontology header comes first, then the factors by rank, then the scene's individuals.
    """
    from affordnav.scene.owl_io import graph_to_rdfxml, scene_iri

    graph = explanation_graph(scene, explanation, kb)
    header = URIRef(scene_iri(scene) + EXPLAINED_SUFFIX)
    factors = sorted(graph.subjects(RDF.type, vocab.ExplanationFactor), key=_rank_of(graph))
    return graph_to_rdfxml(graph, base=scene_iri(scene), order=[header, *factors])


def _rank_of(graph: Graph) -> Callable[[Node], int]:
    def key(node: Node) -> int:
        value = graph.value(node, vocab.rank)
        return int(value.toPython()) if isinstance(value, Literal) else 0

    return key

"""Write an explanation back into OWL: the scene ABox, one an:Explanation and one
an:ExplanationFactor per factor.

The output is a new ontology (IRI ``<scene IRI>/explained``; ``/explained-joint`` and
``/explained-uncertain`` for the joint and uncertain write-backs) that still imports the TBox
and holds the scene's individuals under their own IRIs, so SPARQL can join a factor to its
object and affordance. The explanation (``…/explained#explanation``) and its factors
(``…/explained#factor_1``) live in the output's namespace and can never collide with an object
id. It is written as RDF/XML beside the input (``<stem>.explained.owl``) and never over it,
with a ``catalog-v001.xml`` beside it for Protégé (writing/catalog.py).

No literal is infinite: "no route" is ``an:baselineFeasible false`` (no ``an:baselineCost``)
and "still no route" is ``an:hypotheticalFeasible false`` (no ``an:hypotheticalCost``).

By default the file is *materialised*: it also holds what the bundled queries read beyond
the ABox (:func:`materialize`), so each of them gives the same rows on the file alone, in
any triple store, as ``affordnav query`` gives with the TBox. See docs/queries.md.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from rdflib import OWL, RDF, RDFS, XSD, Graph, Literal, Namespace, URIRef
from rdflib.term import Node

from affordnav import arguments
from affordnav.errors import OutputError
from affordnav.explanation.result import Explanation, Factor, check_belongs
from affordnav.knowledge import vocab
from affordnav.knowledge.base import KnowledgeBase, bundled
from affordnav.scene.model import Scene

if TYPE_CHECKING:
    from affordnav.explanation.joint import JointExplanation
    from affordnav.explanation.uncertainty import UncertainExplanation

PROV = Namespace("http://www.w3.org/ns/prov#")
EXPLAINED_SUFFIX = "/explained"
JOINT_SUFFIX = "/explained-joint"
"""The joint write-back's ontology IRI suffix: both files can be loaded side by side."""
UNCERTAIN_SUFFIX = "/explained-uncertain"
"""The uncertain write-back's ontology IRI suffix."""
EXPLANATION_SUFFIXES = (EXPLAINED_SUFFIX, JOINT_SUFFIX, UNCERTAIN_SUFFIX)

AN = vocab.AN
MATERIALIZED_TBOX_PREDICATES = (RDFS.subClassOf, vocab.admitsAffordance)
"""What :func:`materialize` copies from the TBox about the classes a file uses: the named
superclasses (transitively) and the admitted affordances, which the bundled queries read."""


def double(value: float) -> Literal:
    """An ``xsd:double`` literal of a finite number (no file affordnav writes holds ∞ or NaN)."""
    if not math.isfinite(value):
        raise ValueError(f"{value!r} cannot be written: affordnav writes only finite numbers")
    return Literal(repr(float(value)), datatype=XSD.double)


def _boolean(value: bool) -> Literal:
    return Literal(bool(value), datatype=XSD.boolean)


def scene_ontology_iri(graph: Graph) -> URIRef:
    """The IRI of the one ``owl:Ontology`` a scene ABox declares."""
    found = [s for s in graph.subjects(RDF.type, OWL.Ontology) if isinstance(s, URIRef)]
    if len(found) != 1:
        raise ValueError(f"a scene ABox declares exactly one ontology, found {len(found)}")
    return found[0]


def explanation_graph(
    scene: Scene, explanation: Explanation, kb: KnowledgeBase | None = None, *,
    materialized: bool = True,
) -> Graph:
    """The scene ABox (``owl_io.scene_to_graph``) with the explanation and its factors added.

    ``materialized`` adds :func:`materialize`'s triples (the default).
    """
    _check_pair(scene, "explanation", explanation, Explanation)
    kb = kb or bundled()
    graph, ns = _explained_scene(
        scene, "explanation", explanation.scene_name, explanation.timestep,
        explanation.sentence, EXPLAINED_SUFFIX, kb,
    )
    node = _add_explanation(graph, ns, explanation.status.value, explanation.baseline_cost,
                            explanation.sentence)
    for factor in explanation.factors:
        _add_factor(graph, ns, node, factor, kb)
    if materialized:
        materialize(graph, kb)
    return graph


def uncertain_explanation_graph(
    scene: Scene, result: UncertainExplanation, kb: KnowledgeBase | None = None, *,
    materialized: bool = True,
) -> Graph:
    """Like :func:`explanation_graph` for ``explain --uncertain``: each factor's
    ``an:utility`` is its expected utility, with ``an:probabilityUnfulfilled`` and
    ``an:probabilityRestores``; the explanation has ``an:probabilityNoRoute``."""
    from affordnav.explanation.uncertainty import UncertainExplanation

    _check_pair(scene, "result", result, UncertainExplanation)
    kb = kb or bundled()
    explanation = result.explanation
    graph, ns = _explained_scene(
        scene, "result", explanation.scene_name, explanation.timestep, explanation.sentence,
        UNCERTAIN_SUFFIX, kb,
    )
    node = _add_explanation(graph, ns, explanation.status.value, explanation.baseline_cost,
                            explanation.sentence)
    graph.add((node, AN.probabilityNoRoute, double(result.p_blocked)))
    by_pair = {(u.candidate.object_id, u.candidate.affordance): u for u in result.candidates}
    for factor in explanation.factors:
        factor_node = _add_factor(graph, ns, node, factor, kb)
        uncertain = by_pair.get((factor.object_id, factor.affordance))
        if uncertain is not None:
            graph.add((factor_node, AN.probabilityUnfulfilled, double(uncertain.p_unfulfilled)))
            graph.add((factor_node, AN.probabilityRestores, double(uncertain.p_restores)))
    if materialized:
        materialize(graph, kb)
    return graph


def _check_pair(scene: object, argument: str, result: object, kind: type) -> None:
    """``scene`` is a Scene and ``result`` (the parameter ``argument``) a ``kind``: an
    ArgumentError naming the one that is not (two swapped arguments, a path for the scene)."""
    arguments.instance("scene", scene, Scene, "a Scene (affordnav.load_scene reads one)")
    arguments.instance(argument, result, kind, arguments.a_or_an(kind.__name__))


def _explained_scene(
    scene: Scene, argument: str, scene_name: str, timestep: int, sentence: str, suffix: str,
    kb: KnowledgeBase,
) -> tuple[Graph, Namespace]:
    """The scene ABox re-headed as ``<scene IRI><suffix>``, and the namespace for factors;
    an ArgumentError naming ``argument`` if the explanation is of another scene or timestep."""
    from affordnav.scene.owl_io import scene_to_graph

    check_belongs(argument, scene_name, timestep, scene)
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
    graph.bind("prov", PROV)
    return graph, ns


def _add_explanation(
    graph: Graph, ns: Namespace, status: str, baseline_cost: float, sentence: str
) -> URIRef:
    """The ``an:Explanation`` individual of the timestep: scene, status, C0, sentence."""
    node = ns["explanation"]
    scene_node = next(iter(graph.subjects(RDF.type, vocab.Scene)))
    graph.add((node, RDF.type, OWL.NamedIndividual))
    graph.add((node, RDF.type, AN.Explanation))
    graph.add((node, RDFS.label, Literal(f"explanation: {status}", datatype=XSD.string)))
    graph.add((node, AN.explainsScene, scene_node))
    graph.add((node, AN.explanationStatus, Literal(status, datatype=XSD.string)))
    _add_baseline(graph, node, baseline_cost)
    graph.add((node, vocab.sentence, Literal(sentence, datatype=XSD.string)))
    return node


def _add_baseline(graph: Graph, node: URIRef, c0: float) -> None:
    feasible = not math.isinf(c0)
    graph.add((node, AN.baselineFeasible, _boolean(feasible)))
    if feasible:
        graph.add((node, vocab.baselineCost, double(c0)))


def _add_costs(graph: Graph, node: URIRef, c0: float, c: float) -> None:
    """C0 and C of a factor: feasibility booleans always, costs only where they are finite."""
    _add_baseline(graph, node, c0)
    feasible = not math.isinf(c)
    graph.add((node, AN.hypotheticalFeasible, _boolean(feasible)))
    if feasible:
        graph.add((node, vocab.hypotheticalCost, double(c)))
    graph.add((node, vocab.restoresFeasibility, _boolean(math.isinf(c0) and feasible)))


def joint_explanation_graph(
    scene: Scene, joint: JointExplanation, kb: KnowledgeBase | None = None, *,
    materialized: bool = True,
) -> Graph:
    """The scene ABox with the joint set as one ``an:ExplanationFactor`` (rank 1).

    The factor has an ``an:aboutObject`` per distinct member object and an
    ``an:aboutAffordance`` per member (the scene's ``#<id>__<affordance>`` individuals), the
    set's C0 and C as for a single factor and U(C0, C) as ``an:utility``. An empty set
    writes the explanation with no factor. See docs/joint.md.
    """
    from affordnav.explanation.joint import JointExplanation
    from affordnav.explanation.ranking import utility

    _check_pair(scene, "joint", joint, JointExplanation)
    kb = kb or bundled()
    graph, ns = _explained_scene(
        scene, "joint", joint.scene_name, joint.timestep, joint.sentence, JOINT_SUFFIX, kb
    )
    explanation = _add_explanation(graph, ns, joint.status.value, joint.baseline_cost,
                                   joint.sentence)
    if joint.members:
        node = ns["factor_1"]
        changes = " + ".join(f"{m.affordance} {m.object_id}" for m in joint.members)
        graph.add((node, RDF.type, OWL.NamedIndividual))
        graph.add((node, RDF.type, vocab.ExplanationFactor))
        graph.add((node, RDFS.label, Literal(f"joint factor 1: {changes}",
                                             datatype=XSD.string)))
        graph.add((explanation, AN.hasFactor, node))
        objects: dict[str, URIRef] = {}
        for m in joint.members:
            if m.object_id not in objects:
                objects[m.object_id] = _object_individual(graph, m.object_id)
                graph.add((node, vocab.aboutObject, objects[m.object_id]))
        for m in joint.members:
            aff = _affordance_individual(graph, objects[m.object_id], m.object_id,
                                         m.affordance, kb)
            graph.add((node, vocab.aboutAffordance, aff))
        c0, c = joint.baseline_cost, joint.resulting_cost
        graph.add((node, vocab.rank, Literal(1, datatype=XSD.integer)))
        graph.add((node, vocab.utility, double(utility(c0, c))))
        _add_costs(graph, node, c0, c)
        graph.add((node, vocab.sentence, Literal(joint.sentence, datatype=XSD.string)))
    if materialized:
        materialize(graph, kb)
    return graph


def _add_factor(
    graph: Graph, ns: Namespace, explanation: URIRef, factor: Factor, kb: KnowledgeBase
) -> URIRef:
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
    graph.add((explanation, AN.hasFactor, node))
    graph.add((node, vocab.aboutObject, obj))
    graph.add((node, vocab.aboutAffordance, aff))
    graph.add((node, vocab.rank, Literal(factor.rank, datatype=XSD.integer)))
    graph.add((node, vocab.utility, double(cand.utility)))
    _add_costs(graph, node, cand.baseline_cost, cand.hypothetical_cost)
    graph.add((node, vocab.sentence, Literal(factor.sentence, datatype=XSD.string)))
    return node


def materialize(graph: Graph, kb: KnowledgeBase | None = None) -> Graph:
    """Add to ``graph`` (in place) what the bundled queries read beyond a scene's ABox.

    - the candidate rule's conclusions (R1: ``rdf:type an:InterventionCandidate`` of each
      unfulfilled affordance of an object in the scene), which ``admissible-candidates``
      reads;
    - from the TBox, for every class an individual of the file is typed with, its named
      superclasses (transitively, as single ``rdfs:subClassOf`` triples) and the
      ``an:admitsAffordance`` of it and of those superclasses.

    These triples are entailed by (or stated in) the TBox the file imports, so they change
    no answer of a reasoner; they let a store without the TBox and without rules answer
    ``rdfs:subClassOf+ an:SemanticObject`` and the like. Returns ``graph``.
    """
    from affordnav.reasoning.rules import infer

    kb = kb or bundled()
    tbox = kb.tbox
    for affordance in set(infer(graph, kb).subjects(RDF.type, vocab.InterventionCandidate)):
        graph.add((affordance, RDF.type, vocab.InterventionCandidate))
    used = {
        o for o in graph.objects(None, RDF.type)
        if isinstance(o, URIRef) and (o, RDF.type, OWL.Class) in tbox
    }
    for cls in sorted(used):
        ancestors = _named_superclasses(tbox, cls)
        for ancestor in ancestors:
            graph.add((cls, RDFS.subClassOf, ancestor))
        for holder in [cls, *ancestors]:
            for admitted in tbox.objects(holder, vocab.admitsAffordance):
                graph.add((holder, vocab.admitsAffordance, admitted))
    return graph


def _named_superclasses(tbox: Graph, cls: URIRef) -> list[URIRef]:
    seen: list[URIRef] = []
    todo = [cls]
    while todo:
        for parent in tbox.objects(todo.pop(), RDFS.subClassOf):
            if isinstance(parent, URIRef) and parent != cls and parent not in seen:
                seen.append(parent)
                todo.append(parent)
    return seen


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


def explained_joint_path(input_path: Path) -> Path:
    """The joint write-back's default: ``<stem>.joint.explained.owl`` beside the input."""
    return input_path.with_name(f"{input_path.stem}.joint.explained.owl")


def explained_uncertain_path(input_path: Path) -> Path:
    """The uncertain write-back's default: ``<stem>.uncertain.explained.owl`` beside it."""
    return input_path.with_name(f"{input_path.stem}.uncertain.explained.owl")


def write_explained(
    scene: Scene,
    explanation: Explanation,
    out_path: str | Path | None = None,
    input_path: str | Path | None = None,
    kb: KnowledgeBase | None = None,
    *,
    materialized: bool = True,
) -> Path:
    """Write the explained scene as RDF/XML, atomically, with a catalog beside it; return
    the path written.

    ``out_path`` defaults to :func:`explained_path` of ``input_path``. Refuses (OutputError)
    to write over the input file, or beside a ``catalog-v001.xml`` it cannot merge.
    """
    return _write(
        lambda: explained_rdfxml(scene, explanation, kb, materialized=materialized),
        out_path, input_path, explained_path, kb,
    )


def write_explained_joint(
    scene: Scene,
    joint: JointExplanation,
    out_path: str | Path | None = None,
    input_path: str | Path | None = None,
    kb: KnowledgeBase | None = None,
    *,
    materialized: bool = True,
) -> Path:
    """Write the joint write-back as RDF/XML, atomically; return the path written.

    Like :func:`write_explained`; ``out_path`` defaults to :func:`explained_joint_path`.
    """
    return _write(
        lambda: joint_rdfxml(scene, joint, kb, materialized=materialized),
        out_path, input_path, explained_joint_path, kb,
    )


def write_explained_uncertain(
    scene: Scene,
    result: UncertainExplanation,
    out_path: str | Path | None = None,
    input_path: str | Path | None = None,
    kb: KnowledgeBase | None = None,
    *,
    materialized: bool = True,
) -> Path:
    """Write the uncertain write-back; ``out_path`` defaults to
    :func:`explained_uncertain_path`."""
    return _write(
        lambda: _rdfxml(uncertain_explanation_graph(scene, result, kb,
                                                    materialized=materialized),
                        scene, UNCERTAIN_SUFFIX),
        out_path, input_path, explained_uncertain_path, kb,
    )


def explained_rdfxml(
    scene: Scene, explanation: Explanation, kb: KnowledgeBase | None = None, *,
    materialized: bool = True,
) -> bytes:
    """The file content: deterministic RDF/XML in the scene files' (Protégé's) layout.

    The declaration of ``prov:wasDerivedFrom`` comes first (OWL API 3 reads an IRI-valued
    ontology annotation only of a property declared before it), then the ontology header,
    the explanation, the factors by rank, then the scene's individuals.
    """
    graph = explanation_graph(scene, explanation, kb, materialized=materialized)
    return _rdfxml(graph, scene, EXPLAINED_SUFFIX)


def joint_rdfxml(
    scene: Scene, joint: JointExplanation, kb: KnowledgeBase | None = None, *,
    materialized: bool = True,
) -> bytes:
    """The joint write-back's file content, laid out like :func:`explained_rdfxml`'s."""
    return _rdfxml(joint_explanation_graph(scene, joint, kb, materialized=materialized), scene,
                   JOINT_SUFFIX)


def _rdfxml(graph: Graph, scene: Scene, suffix: str) -> bytes:
    from affordnav.scene.owl_io import graph_to_rdfxml, scene_iri

    header = URIRef(scene_iri(scene) + suffix)
    explanation = URIRef(f"{header}#explanation")
    factors = sorted(graph.subjects(RDF.type, vocab.ExplanationFactor), key=_rank_of(graph))
    return graph_to_rdfxml(graph, base=scene_iri(scene),
                           order=[PROV.wasDerivedFrom, header, explanation, *factors])


def _write(
    content: Callable[[], bytes],
    out_path: str | Path | None,
    input_path: str | Path | None,
    default: Callable[[Path], Path],
    kb: KnowledgeBase | None = None,
) -> Path:
    """Write ``content()`` to ``out_path`` (default: ``default(input_path)``), atomically,
    and merge the TBox entry into the ``catalog-v001.xml`` beside it."""
    from affordnav.writing.atomic import atomic_write_bytes, refuse_inputs
    from affordnav.writing.catalog import check_catalog_beside, ensure_catalog_beside

    source = arguments.path("input_path", input_path) if input_path is not None else None
    if out_path is None:
        if source is None:
            raise OutputError("(no path)", "give an output path or the input scene's path")
        target = default(source)
    else:
        target = arguments.path("out_path", out_path, "the path of the file to write")
    inputs = [source] if source is not None else []
    refuse_inputs(target, inputs)  # before any work: the input must survive a failed run
    check_catalog_beside(target, kb)
    written = atomic_write_bytes(target, content(), inputs=inputs)
    ensure_catalog_beside(target, kb)
    return written


def _rank_of(graph: Graph) -> Callable[[Node], int]:
    def key(node: Node) -> int:
        value = graph.value(node, vocab.rank)
        return int(value.toPython()) if isinstance(value, Literal) else 0

    return key

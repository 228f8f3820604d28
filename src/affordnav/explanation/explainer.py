"""The explainer: one timestep O_t in, an :class:`Explanation` out.

Stages (each timed in ``Explanation.timings``): build the ABox graph, validate it against the
SHACL shapes, run the TBox's SWRL rules, enumerate admissible candidates by SPARQL
(:func:`reason`); induce the cost map, plan the baseline and evaluate every hypothetical
intervention (:func:`evaluate_candidates`); rank and verbalise (:func:`assemble`).
The three stage functions are public so that other explainers (joint, uncertain, streaming)
reuse them rather than copy them.
"""

from __future__ import annotations

import math
import numbers
import time
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Literal

import numpy as np
from rdflib import Graph

from affordnav import arguments
from affordnav.errors import ValidationFailed
from affordnav.explanation import ranking, verbalize
from affordnav.explanation.ranking import check_lambda
from affordnav.explanation.ranking import check_mode as _check_mode
from affordnav.explanation.result import Candidate, Explanation, Factor, Status
from affordnav.knowledge.base import KnowledgeBase, bundled, or_bundled
from affordnav.knowledge.model import CostProfile
from affordnav.planning.baseline import Baseline
from affordnav.planning.counterfactual import Change, evaluate, evaluate_on, route_after
from affordnav.planning.grid import PathResult
from affordnav.reasoning.candidates import CandidatePair
from affordnav.reasoning.costs import CostMap, cells_after_change, cost_map, object_costs
from affordnav.reasoning.semantics import ObjectSemantics, object_semantics
from affordnav.scene.model import Cell, Scene
from affordnav.scene.relations import Relation, relation_of
from affordnav.validation.load import SceneInput
from affordnav.validation.load import load_input as load_scene_input

Reasoner = Literal["native", "pellet"]
Method = Literal["fast", "brute"]
REASONERS: tuple[Reasoner, ...] = ("native", "pellet")
METHODS: tuple[Method, ...] = ("fast", "brute")


def check_connectivity(connectivity: int) -> int:
    """4 or 8 (numpy integers taken as ints), else an ArgumentError naming ``connectivity``."""
    if isinstance(connectivity, numbers.Integral) and not isinstance(connectivity, bool):
        connectivity = int(connectivity)
    return arguments.choice("connectivity", connectivity, (4, 8))


def check_reasoner(reasoner: str) -> str:
    """``native`` or ``pellet``, else an ArgumentError naming ``reasoner`` (checked before
    anything runs, and not a ReasonerError: no reasoner failed)."""
    return arguments.choice("reasoner", reasoner, REASONERS)


@dataclass
class Clock:
    """Accumulates wall time per named stage."""

    timings: dict[str, float] = field(default_factory=dict)

    @contextmanager
    def stage(self, name: str) -> Iterator[None]:
        start = time.perf_counter()
        try:
            yield
        finally:
            self.timings[name] = self.timings.get(name, 0.0) + time.perf_counter() - start


@dataclass(frozen=True)
class Reasoned:
    """A scene after the ontology stages: its ABox, the rules' inferences, the candidates and
    the objects the profile's passability criterion clears."""

    scene: Scene
    abox: Graph
    inferred: Graph
    pairs: tuple[CandidatePair, ...]
    passable: frozenset[str]


@dataclass(frozen=True, eq=False)
class Evaluated:
    """The planning stages' result: the cost map, the baseline and every candidate costed,
    with the rule conclusions the hypothetical costs came from.

    ``plan`` holds the baseline's distance fields, planned once and shared by the baseline
    route, every candidate's cost and the factors' routes; ``changes`` holds each candidate's
    cell change by (object id, affordance).
    """

    base: CostMap
    baseline: PathResult
    candidates: tuple[Candidate, ...]
    semantics: ObjectSemantics
    plan: Baseline | None = None
    changes: Mapping[tuple[str, str], Change] = field(default_factory=dict)


def resolve_profile(name: str | None, kb: KnowledgeBase | None = None) -> CostProfile:
    """The named cost profile of the knowledge base (its default when ``name`` is None); an
    UnknownName naming ``profile`` and the known ones for any other name."""
    return (kb or bundled()).vocabulary.profile(name)


def reason(
    scene: Scene,
    profile: CostProfile,
    *,
    kb: KnowledgeBase | None = None,
    reasoner: Reasoner = "native",
    validate: bool = True,
    source: str | None = None,
    clock: Clock | None = None,
    abox: Graph | None = None,
    abox_from_scene: bool = False,
) -> Reasoned:
    """ABox, SHACL validation, SWRL rules, the SPARQL candidate query and the profile's
    passability criterion for one scene. ``abox`` is the scene's graph when the caller has it
    already (an ``.owl`` file as parsed, or built from the scene: ``abox_from_scene``), else
    it is built from the scene here."""
    from affordnav.reasoning.passability import scene_conclusions
    from affordnav.reasoning.rules import infer
    from affordnav.reasoning.semantics import infer_scene
    from affordnav.scene.owl_io import scene_to_graph

    kb = kb or bundled()
    clock = clock or Clock()
    name = source or scene.name
    built = abox is None or abox_from_scene  # our own ABox: the compiled rules apply
    if abox is None:
        with clock.stage("abox"):
            if validate:  # unknown names fail validation, as they do in a file (exit code 1)
                from affordnav.validation.load import unknown_names

                unknown = unknown_names(scene, name, kb)
                if unknown:
                    raise ValidationFailed(name, unknown)
            abox = scene_to_graph(scene, kb)  # InvalidScene (a SceneError): no file holds it
    if validate:
        from affordnav.validation.shacl import validate as shacl_validate

        with clock.stage("validation"):  # the native engine: pyshacl's report, per timestep
            result = shacl_validate(abox, source=name, engine="native", kb=kb)
        if not result.conforms:
            raise ValidationFailed(name, result.messages)
    with clock.stage("rules"):
        inferred = (infer_scene(scene, abox, kb) if built and reasoner == "native"
                    else infer(abox, kb, reasoner=reasoner, source=name))
    with clock.stage("candidates"):
        pairs, passable = scene_conclusions(abox, inferred, kb, profile)
    return Reasoned(scene, abox, inferred, tuple(pairs), passable)


def evaluate_candidates(
    scene: Scene,
    pairs: Sequence[CandidatePair],
    profile: CostProfile,
    *,
    kb: KnowledgeBase | None = None,
    passable: frozenset[str] | None = None,
    semantics: ObjectSemantics | None = None,
    connectivity: int = 4,
    lam: float = ranking.DEFAULT_LAMBDA,
    method: Method = "fast",
    clock: Clock | None = None,
    base: CostMap | None = None,
    changes: Sequence[Change] | None = None,
    previous: Baseline | None = None,
) -> Evaluated:
    """Cost map, baseline C0 and the hypothetical cost and utility of every candidate.

    ``passable`` holds the ids of the objects the rules' conclusions clear under ``profile``
    (``Reasoned.passable``); without it each object is costed by the tabulated conclusions
    for its pattern (``semantics``, default: the native engine's table of ``kb``).
    Hypothetical changes are always costed from ``semantics``. ``base`` (the scene's cost map)
    and ``changes`` (one ``cells_after_change`` per pair) may be passed in when the caller
    already has them (the stream explainer patches both); ``previous`` is the last timestep's
    baseline, whose field to the goal is reused when only the robot moved on the same map.
    """
    connectivity = check_connectivity(connectivity)
    arguments.choice("method", method, METHODS)
    kb = kb or bundled()
    clock = clock or Clock()
    vocab = kb.vocabulary
    semantics = semantics or object_semantics(kb)
    with clock.stage("cost_map"):
        if base is None:
            costs_by_object = (
                object_costs(scene, profile, passable) if passable is not None else
                {o.id: semantics.cell_cost(profile, o.type, o.affordances) for o in scene.objects}
            )
            base = cost_map(scene, profile, costs_by_object)
    start, goal = scene.robot.cell, scene.task.goal
    with clock.stage("baseline"):  # both distance fields, once; the route read off d_s
        if previous is not None and previous.serves(base.costs, goal, connectivity):
            plan = previous.from_start(start)
        else:
            plan = Baseline.plan(base.costs, start, goal, connectivity)
        baseline = plan.route()
    c0 = baseline.cost
    with clock.stage("interventions"):
        if changes is None:
            changes = [
                Change(*cells_after_change(scene, profile, base, p.object_id, p.affordance,
                                           semantics))
                for p in pairs
            ]
        elif len(changes) != len(pairs):
            raise ValueError("changes must hold one change per candidate pair")
        if not changes:
            costs = np.zeros(0)
        elif method == "brute":
            costs = evaluate(base.costs, start, goal, changes, connectivity, method="brute")
        else:
            costs = evaluate_on(plan, changes)[0]
        objects = {o.id: o for o in scene.objects}  # Scene.object() is a linear scan
        relations: dict[str, Relation] = {}
        candidates = []
        for p, c in zip(pairs, costs, strict=True):
            obj = objects[p.object_id]
            if obj.id not in relations:
                relations[obj.id] = relation_of(obj, scene.robot, vocab.relations)
            candidates.append(
                Candidate(
                    object_id=p.object_id,
                    object_type=obj.type,
                    affordance=p.affordance,
                    relation=relations[obj.id],
                    baseline_cost=c0,
                    hypothetical_cost=float(c),
                    utility=ranking.utility(c0, float(c), lam),
                    effort=vocab.effort(obj.type, p.affordance),
                )
            )
    by_key = {(p.object_id, p.affordance): ch for p, ch in zip(pairs, changes, strict=True)}
    return Evaluated(base, baseline, tuple(candidates), semantics, plan, by_key)


def scene_cost_map(
    scene: Scene, profile: CostProfile | None = None, kb: KnowledgeBase | None = None,
    reasoner: Reasoner = "native",
) -> CostMap:
    """M(O_t) of a scene with each object costed as the rules conclude on its own ABox (the
    reference the tabulated conclusions of ``reasoning/semantics.py`` are tested against)."""
    kb = kb or bundled()
    profile = profile or kb.profile()
    reasoned = reason(scene, profile, kb=kb, reasoner=reasoner, validate=False)
    return cost_map(scene, profile, object_costs(scene, profile, reasoned.passable))


def hypothetical_path(
    scene: Scene,
    profile: CostProfile,
    base: CostMap,
    cand: Candidate,
    connectivity: int,
    semantics: ObjectSemantics,
    evaluated: Evaluated | None = None,
) -> tuple[Cell, ...]:
    """The route the robot would take after the candidate's change.

    Read off the baseline's distance fields by one bounded re-search (route_after): those of
    ``evaluated`` (the stage that costed ``cand`` on the same map) when given, else planned
    here. Either way the same route comes out, whatever else was evaluated.
    """
    shared = _shared_change(evaluated, cand, connectivity)
    if shared is not None and evaluated is not None and evaluated.plan is not None:
        return route_after(evaluated.plan, shared).path
    change = Change(*cells_after_change(scene, profile, base, cand.object_id, cand.affordance,
                                        semantics))
    plan = Baseline.plan(base.costs, scene.robot.cell, scene.task.goal, connectivity)
    return route_after(plan, change).path


def _shared_change(
    evaluated: Evaluated | None, cand: Candidate, connectivity: int
) -> Change | None:
    """The change ``evaluated`` costed for ``cand``, if its fields fit (same connectivity)."""
    if evaluated is None or evaluated.plan is None or evaluated.plan.connectivity != connectivity:
        return None
    return evaluated.changes.get((cand.object_id, cand.affordance))


def assemble(
    scene: Scene,
    evaluated: Evaluated,
    profile: CostProfile,
    *,
    top_k: int = 2,
    connectivity: int = 4,
    order: Sequence[Candidate] | None = None,
    clock: Clock | None = None,
    ranking_mode: ranking.Mode = "utility",
    beta: float = ranking.DEFAULT_BETA,
    kb: KnowledgeBase | None = None,
) -> Explanation:
    """Rank the candidates (or take ``order`` as given), pick the top factors, say them.

    ``ranking_mode``/``beta`` choose the order (:func:`affordnav.explanation.ranking.rank_by`).
    """
    top_k = arguments.integer("top_k", top_k, 1)
    clock = clock or Clock()
    vocab = (kb or bundled()).vocabulary
    with clock.stage("ranking"):
        ranked = (
            list(order)
            if order is not None
            else ranking.rank_by(evaluated.candidates, ranking_mode, beta)
        )
        top = ranking.top_factors(ranked, top_k)
    with clock.stage("factors"):
        factors = tuple(
            Factor(
                rank=i + 1,
                candidate=c,
                baseline_path=evaluated.baseline.path,
                hypothetical_path=hypothetical_path(
                    scene, profile, evaluated.base, c, connectivity, evaluated.semantics,
                    evaluated,
                ),
                sentence=verbalize.factor_sentence(c, scene.task.goal_label, vocab=vocab),
            )
            for i, c in enumerate(top)
        )
    c0 = evaluated.baseline.cost
    status = status_of(c0, factors)
    return Explanation(
        scene_name=scene.name,
        timestep=scene.timestep,
        goal_label=scene.task.goal_label,
        status=status,
        baseline_cost=c0,
        baseline_path=evaluated.baseline.path,
        candidates=tuple(ranked),
        factors=factors,
        sentence=(
            verbalize.arrived(scene.task.goal_label)
            if scene.robot.cell == scene.task.goal
            else verbalize.summary_sentence(status, factors, scene.task.goal_label, vocab=vocab)
        ),
        profile=profile.name,
        connectivity=connectivity,
        timings=clock.timings,
    )


#: what the ``scene`` argument of an entry point may be, as its ArgumentError says it
_SCENE_OR_FILE_WHAT = "a Scene, a loaded SceneInput or the path of a scene file"


def load_input(
    scene: Scene | SceneInput | str | Path, clock: Clock, kb: KnowledgeBase | None = None
) -> SceneInput:
    """The scene to explain as a loaded input: a Scene as is (its ABox is built later, so
    ``abox`` is empty), a loaded input as loaded, or a file read once and unvalidated
    (:func:`reason` validates the ABox)."""
    with clock.stage("load"):
        if isinstance(scene, Scene):
            return SceneInput(scene, Graph(), scene.name, validated=False, built=True)
        if isinstance(scene, SceneInput):
            return scene
        path = arguments.path("scene", scene, _SCENE_OR_FILE_WHAT)
        loaded = load_scene_input(path, kb=kb, validate=False)
        return replace(loaded, source=path.name)


def reason_input(
    scene: Scene | SceneInput | str | Path,
    profile: CostProfile,
    *,
    kb: KnowledgeBase,
    reasoner: Reasoner = "native",
    validate: bool = True,
    clock: Clock | None = None,
) -> Reasoned:
    """:func:`load_input` then :func:`reason`: an input read once, validated once (not again
    if it was loaded validated), reasoned over its own ABox."""
    clock = clock or Clock()
    loaded = load_input(scene, clock, kb)
    return reason(loaded.scene, profile, kb=kb, reasoner=reasoner,
                  validate=validate and not loaded.validated, source=loaded.source,
                  clock=clock, abox=None if _empty(loaded.abox) else loaded.abox,
                  abox_from_scene=loaded.built)


def _empty(graph: Graph) -> bool:
    """Whether ``graph`` holds no statement (``len`` of a SimpleMemory graph counts them all:
    0.3 s for a 10 000-object scene)."""
    return next(iter(graph.triples((None, None, None))), None) is None


def status_of(c0: float, factors: Sequence[object]) -> Status:
    """The status that a baseline cost and a list of factors amount to."""
    if math.isinf(c0):
        return Status.BLOCKED_EXPLAINED if factors else Status.BLOCKED_UNEXPLAINED
    return Status.ROUTE_IMPROVABLE if factors else Status.ROUTE_CLEAR


def explain(
    scene: Scene | SceneInput | str | Path,
    *,
    kb: KnowledgeBase | None = None,
    top_k: int = 2,
    profile: str | None = None,
    connectivity: int = 4,
    reasoner: Reasoner = "native",
    lam: float = ranking.DEFAULT_LAMBDA,
    method: Method = "fast",
    validate: bool = True,
    ranking: ranking.Mode = "utility",
    beta: float = ranking.DEFAULT_BETA,
) -> Explanation:
    """Explain why the robot cannot (or only slowly) reach its goal, and which change helps.

    ``scene`` is a :class:`Scene`, a loaded :class:`~affordnav.validation.load.SceneInput`
    (its ABox is used as it is, and not validated again if it was) or the path of a
    ``.owl``/``.json`` scene file. ``kb`` is the knowledge base (default: the bundled TBox and
    shapes). ``profile`` names a cost profile of the TBox (default: the TBox's default
    profile). ``ranking`` orders the candidates: ``"utility"`` (the paper's, default),
    ``"effort"`` (U − β·effort) or ``"lexicographic"`` (kind of effect, then effort); see
    docs/effort.md.
    """
    top_k = arguments.integer("top_k", top_k, 1)
    _check_mode(ranking, beta)
    check_lambda(lam)
    connectivity = check_connectivity(connectivity)
    check_reasoner(reasoner)
    arguments.choice("method", method, METHODS)
    kb = or_bundled(kb)
    cost_profile = resolve_profile(profile, kb)
    clock = Clock()
    reasoned = reason_input(scene, cost_profile, kb=kb, reasoner=reasoner, validate=validate,
                            clock=clock)
    scene = reasoned.scene
    evaluated = evaluate_candidates(
        scene, reasoned.pairs, cost_profile, kb=kb, passable=reasoned.passable,
        semantics=object_semantics(kb, reasoner), connectivity=connectivity, lam=lam,
        method=method, clock=clock,
    )
    return assemble(
        scene, evaluated, cost_profile, top_k=top_k, connectivity=connectivity, clock=clock,
        ranking_mode=ranking, beta=beta, kb=kb,
    )


__all__ = [
    "Clock",
    "Evaluated",
    "Reasoned",
    "METHODS",
    "REASONERS",
    "assemble",
    "check_connectivity",
    "check_reasoner",
    "evaluate_candidates",
    "explain",
    "hypothetical_path",
    "load_input",
    "reason",
    "reason_input",
    "resolve_profile",
    "scene_cost_map",
    "status_of",
]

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
import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np
from rdflib import Graph

from affordnav.errors import AffordnavError, ValidationFailed
from affordnav.explanation import ranking, verbalize
from affordnav.explanation.ranking import check_lambda
from affordnav.explanation.ranking import check_mode as _check_mode
from affordnav.explanation.result import Candidate, Explanation, Factor, Status
from affordnav.knowledge.tbox import CostProfile, Vocabulary, load_vocabulary, tbox_graph
from affordnav.planning.counterfactual import Change, evaluate
from affordnav.planning.grid import PathResult, shortest_path
from affordnav.reasoning.candidates import CandidatePair, admissible_candidates
from affordnav.reasoning.costs import CostMap, cells_after_change, cost_map
from affordnav.scene import io
from affordnav.scene.model import Cell, Scene
from affordnav.scene.relations import Relation, relation_of

Reasoner = Literal["native", "pellet"]
Method = Literal["fast", "brute"]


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
    """A scene after the ontology stages: its ABox, the rules' inferences, the candidates."""

    scene: Scene
    abox: Graph
    inferred: Graph
    pairs: tuple[CandidatePair, ...]


@dataclass(frozen=True, eq=False)
class Evaluated:
    """The planning stages' result: the cost map, the baseline and every candidate costed."""

    base: CostMap
    baseline: PathResult
    candidates: tuple[Candidate, ...]


def resolve_profile(name: str | None, vocab: Vocabulary | None = None) -> CostProfile:
    """The named cost profile of the TBox (its default when ``name`` is None)."""
    vocab = vocab or load_vocabulary()
    profile_name = name or vocab.default_profile
    if profile_name not in vocab.profiles:
        known = ", ".join(sorted(vocab.profiles))
        raise AffordnavError(f"unknown cost profile {profile_name!r} (known: {known})")
    return vocab.profiles[profile_name]


def reason(
    scene: Scene,
    *,
    reasoner: Reasoner = "native",
    validate: bool = True,
    source: str | None = None,
    clock: Clock | None = None,
) -> Reasoned:
    """ABox, SHACL validation, SWRL rules and the SPARQL candidate query for one scene."""
    from affordnav.reasoning.rules import infer
    from affordnav.scene.owl_io import scene_to_graph

    clock = clock or Clock()
    with clock.stage("abox"):
        if validate:  # unknown names fail validation, as they do in a file (exit code 1)
            from affordnav.validation.load import unknown_names

            unknown = unknown_names(scene, source or scene.name)
            if unknown:
                raise ValidationFailed(source or scene.name, unknown)
        abox = scene_to_graph(scene)  # InvalidScene (a SceneError) for content no file holds
    if validate:
        from affordnav.validation.shacl import validate as shacl_validate

        with clock.stage("validation"):  # the native engine: pyshacl's report, per timestep
            result = shacl_validate(abox, source=source or scene.name, engine="native")
        if not result.conforms:
            raise ValidationFailed(source or scene.name, result.messages)
    with clock.stage("rules"):
        inferred = infer(abox, reasoner=reasoner)
    with clock.stage("candidates"):
        pairs = admissible_candidates(abox, inferred, tbox_graph(), load_vocabulary())
    return Reasoned(scene, abox, inferred, tuple(pairs))


def evaluate_candidates(
    scene: Scene,
    pairs: Sequence[CandidatePair],
    profile: CostProfile,
    *,
    connectivity: int = 4,
    lam: float = ranking.DEFAULT_LAMBDA,
    method: Method = "fast",
    clock: Clock | None = None,
    base: CostMap | None = None,
    changes: Sequence[Change] | None = None,
) -> Evaluated:
    """Cost map, baseline C0 and the hypothetical cost and utility of every candidate.

    ``base`` (the scene's cost map) and ``changes`` (one ``cells_after_change`` per pair) may
    be passed in when the caller already has them (the stream explainer patches both).
    """
    if connectivity not in (4, 8):
        raise ValueError("connectivity must be 4 or 8")
    clock = clock or Clock()
    vocab = load_vocabulary()
    with clock.stage("cost_map"):
        if base is None:
            base = cost_map(scene, profile)
    start, goal = scene.robot.cell, scene.task.goal
    with clock.stage("baseline"):
        baseline = shortest_path(base.costs, start, goal, connectivity=connectivity)
    c0 = baseline.cost
    with clock.stage("interventions"):
        if changes is None:
            changes = [
                Change(*cells_after_change(scene, profile, base, p.object_id, p.affordance))
                for p in pairs
            ]
        elif len(changes) != len(pairs):
            raise ValueError("changes must hold one change per candidate pair")
        costs = (
            evaluate(base.costs, start, goal, changes, connectivity=connectivity, method=method)
            if changes
            else np.zeros(0)
        )
        objects = {o.id: o for o in scene.objects}  # Scene.object() is a linear scan
        relations: dict[str, Relation] = {}
        candidates = []
        for p, c in zip(pairs, costs, strict=True):
            obj = objects[p.object_id]
            if obj.id not in relations:
                relations[obj.id] = relation_of(obj, scene.robot)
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
    return Evaluated(base, baseline, tuple(candidates))


def hypothetical_path(
    scene: Scene, profile: CostProfile, base: CostMap, cand: Candidate, connectivity: int
) -> tuple[Cell, ...]:
    """The route the robot would take after the candidate's change."""
    cells, values = cells_after_change(scene, profile, base, cand.object_id, cand.affordance)
    costs = base.costs.copy()
    for (x, y), v in zip(cells, values, strict=True):
        costs[y, x] = v
    return shortest_path(costs, scene.robot.cell, scene.task.goal, connectivity=connectivity).path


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
) -> Explanation:
    """Rank the candidates (or take ``order`` as given), pick the top factors, say them.

    ``ranking_mode``/``beta`` choose the order (:func:`affordnav.explanation.ranking.rank_by`).
    """
    if top_k < 1:
        raise ValueError("top_k must be at least 1")
    clock = clock or Clock()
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
                    scene, profile, evaluated.base, c, connectivity
                ),
                sentence=verbalize.factor_sentence(c, scene.task.goal_label),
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
            else verbalize.summary_sentence(status, factors, scene.task.goal_label)
        ),
        profile=profile.name,
        connectivity=connectivity,
        timings=clock.timings,
    )


def load_input(scene: Scene | str | Path, clock: Clock) -> tuple[Scene, str]:
    """The scene to explain and the name its messages cite: a Scene as is, or a file read
    unvalidated (:func:`reason` validates the ABox it builds)."""
    with clock.stage("load"):
        if isinstance(scene, Scene):
            return scene, scene.name
        return io.read(scene), Path(scene).name


def status_of(c0: float, factors: Sequence[object]) -> Status:
    """The status that a baseline cost and a list of factors amount to."""
    if math.isinf(c0):
        return Status.BLOCKED_EXPLAINED if factors else Status.BLOCKED_UNEXPLAINED
    return Status.ROUTE_IMPROVABLE if factors else Status.ROUTE_CLEAR


def explain(
    scene: Scene | str | Path,
    *,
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

    ``scene`` is a :class:`Scene` or the path of a ``.owl``/``.json`` scene file. ``profile``
    names a cost profile of the TBox (default: the TBox's default profile). ``ranking``
    orders the candidates: ``"utility"`` (the paper's, default), ``"effort"`` (U − β·effort)
    or ``"lexicographic"`` (kind of effect, then effort); see docs/effort.md.
    """
    if top_k < 1:
        raise ValueError("top_k must be at least 1")
    _check_mode(ranking, beta)
    check_lambda(lam)
    if connectivity not in (4, 8):
        raise ValueError("connectivity must be 4 or 8")
    cost_profile = resolve_profile(profile)
    clock = Clock()
    scene, source = load_input(scene, clock)
    reasoned = reason(scene, reasoner=reasoner, validate=validate, source=source, clock=clock)
    evaluated = evaluate_candidates(
        scene, reasoned.pairs, cost_profile, connectivity=connectivity, lam=lam, method=method,
        clock=clock,
    )
    return assemble(
        scene, evaluated, cost_profile, top_k=top_k, connectivity=connectivity, clock=clock,
        ranking_mode=ranking, beta=beta,
    )


__all__ = [
    "Clock",
    "Evaluated",
    "Reasoned",
    "assemble",
    "evaluate_candidates",
    "explain",
    "hypothetical_path",
    "load_input",
    "reason",
    "resolve_profile",
    "status_of",
]

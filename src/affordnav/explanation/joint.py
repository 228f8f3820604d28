"""Joint explanations: the fewest changes that together give the robot its route back.

When no single change helps — a chair and a cart in one corridor — the robot asks for a set:
"Please move the chair and the cart in front of me so I can continue to the bookshelf."
Candidates come from the same SPARQL enumeration as :func:`affordnav.explanation.explainer.explain`;
the cost of every combination of an object's affordances comes from the cost profile through
``affordnav.reasoning.costs``; the set is chosen by :mod:`affordnav.planning.joint` (docs/joint.md).
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

from affordnav import arguments
from affordnav.errors import UnknownName
from affordnav.explanation.explainer import (
    Clock,
    Reasoner,
    check_connectivity,
    check_reasoner,
    reason_input,
    resolve_profile,
    status_of,
)
from affordnav.explanation.result import Status
from affordnav.explanation.verbalize import goal_phrase, mid_sentence, steps, summary_sentence
from affordnav.knowledge.base import KnowledgeBase, bundled, or_bundled
from affordnav.knowledge.model import CostProfile, Vocabulary
from affordnav.planning.grid import shortest_path
from affordnav.planning.joint import (
    DEFAULT_MAX_CHANGES,
    METHODS,
    Intervention,
    JointObject,
    JointProblem,
    JointResult,
    Method,
    solve,
)
from affordnav.reasoning.costs import CostMap, cost_map, object_costs
from affordnav.reasoning.semantics import ObjectSemantics, object_semantics
from affordnav.scene.ids import natural_key
from affordnav.scene.model import Cell, Scene
from affordnav.scene.relations import Relation, relation_in
from affordnav.validation.load import SceneInput


class Pair(Protocol):
    """An admissible h(x, a) (``affordnav.reasoning.candidates.CandidatePair`` fits)."""

    @property
    def object_id(self) -> str: ...
    @property
    def affordance(self) -> str: ...


@dataclass(frozen=True)
class JointMember:
    """One change of the set: object x, its type, affordance a, where x is, the effort."""

    object_id: str
    object_type: str
    affordance: str
    relation: Relation
    effort: float


@dataclass(frozen=True)
class JointExplanation:
    """The set of changes that together restore (or most shorten) the route, and its effect.

    ``members`` are listed nearest object first, the order the sentence names them in.
    """

    scene_name: str
    timestep: int
    goal_label: str
    status: Status
    members: tuple[JointMember, ...]
    baseline_cost: float
    resulting_cost: float
    total_effort: float
    baseline_path: tuple[Cell, ...]
    resulting_path: tuple[Cell, ...]
    sentence: str
    max_changes: int
    profile: str
    connectivity: int
    method: str
    candidates: tuple[tuple[str, str], ...]
    """Every admissible (object id, affordance) the set was chosen from."""
    timings: dict[str, float] = field(default_factory=dict, compare=False)

    @property
    def restores_feasibility(self) -> bool:
        return math.isinf(self.baseline_cost) and not math.isinf(self.resulting_cost)

    @property
    def feasible(self) -> bool:
        return not math.isinf(self.baseline_cost)


# -- the problem from a scene ----------------------------------------------------------------


def build_problem(
    scene: Scene,
    pairs: Iterable[Pair],
    profile: CostProfile,
    kb: KnowledgeBase,
    connectivity: int = 4,
    base: CostMap | None = None,
    semantics: ObjectSemantics | None = None,
) -> JointProblem:
    """The joint problem of a scene: every object's cost for each combination of its candidates.

    Each combination's cost is what the rules conclude for the object with those affordances
    fulfilled (``reasoning/semantics.py``), so a cabinet that the profile clears only when moved
    *and* opened stays blocked when one of the two is done. Wall cells are left out of
    footprints (walls stay walls).
    """
    semantics = semantics or object_semantics(kb)
    vocab = kb.vocabulary
    if base is None:
        base = cost_map(scene, profile, {
            o.id: semantics.cell_cost(profile, o.type, o.affordances) for o in scene.objects})
    wanted: dict[str, set[str]] = {}
    for p in pairs:
        wanted.setdefault(p.object_id, set()).add(p.affordance)
    objects: list[JointObject] = []
    interventions: list[Intervention] = []
    for obj in scene.objects:
        cells = tuple(c for c in obj.cells if not scene.map.walls[c[1], c[0]])
        affs = sorted(wanted.pop(obj.id, set()))
        table: dict[frozenset[str], float] = {}
        for r in range(len(affs) + 1):
            for subset in itertools.combinations(affs, r):
                states = dict(obj.affordances)
                states.update(dict.fromkeys(subset, True))
                table[frozenset(subset)] = semantics.cell_cost(profile, obj.type, states)
        objects.append(JointObject(obj.id, cells, table))
        interventions.extend(Intervention(obj.id, a, vocab.effort(obj.type, a)) for a in affs)
    if wanted:
        raise UnknownName("pairs", f"candidates name objects not in scene {scene.name!r}: "
                                   f"{', '.join(sorted(wanted))}")
    return JointProblem(
        base.costs, scene.robot.cell, scene.task.goal, objects, interventions, connectivity
    )


def apply_members(scene: Scene, members: Iterable[Intervention]) -> Scene:
    """The scene with the members' affordances fulfilled (what the helper would leave behind)."""
    for m in members:
        scene = scene.with_state(m.object_id, m.affordance, True)
    return scene


# -- the sentence --------------------------------------------------------------------------------


_ORDINALS = ("first", "second", "third", "fourth", "fifth")


def _labels(members: Sequence[JointMember], vocab: Vocabulary) -> dict[str, str]:
    """Each member object's name in the sentence; a label said twice gets an ordinal by nearness.

    "the first chair and the second chair" rather than "the chair and the chair".
    """
    label: dict[str, str] = {}
    for m in members:
        info = vocab.types.get(m.object_type)
        text = info.label if info is not None else m.object_type.replace("_", " ")
        label[m.object_id] = mid_sentence(text)
    names: dict[str, str] = {}
    for text in set(label.values()):
        same = [oid for oid in label if label[oid] == text]
        for n, oid in enumerate(same):
            ordinal = _ORDINALS[n] if n < len(_ORDINALS) else f"{n + 1}th"
            names[oid] = f"the {ordinal} {text}" if len(same) > 1 else f"the {text}"
    return names


def _things(objects: Sequence[JointMember], names: dict[str, str]) -> str:
    """Names like "the chair and the cart in front of me": a phrase per run of one relation."""
    runs: list[tuple[str, list[str]]] = []
    for m in objects:
        if runs and runs[-1][0] == m.relation.phrase:
            runs[-1][1].append(names[m.object_id])
        else:
            runs.append((m.relation.phrase, [names[m.object_id]]))
    return _and([f"{_and(group)} {phrase}" for phrase, group in runs])


def _and(words: Sequence[str]) -> str:
    if len(words) <= 2:
        return " and ".join(words)
    return ", ".join(words[:-1]) + " and " + words[-1]


def mention_order(members: Iterable[JointMember]) -> tuple[JointMember, ...]:
    """Nearest object first (ties by id): the order the request names the members in, and the
    order :class:`JointExplanation` lists them in, so the sentence and the list agree."""
    return tuple(sorted(members, key=lambda m: (m.relation.distance_cells,
                                                natural_key(m.object_id))))


def joint_request(
    members: Sequence[JointMember],
    goal_label: str,
    baseline_cost: float,
    resulting_cost: float,
    vocab: Vocabulary,
) -> str:
    """The request naming every member, nearest object first, objects grouped by their verbs.

    "Please move the chair and the cart in front of me so I can continue to the bookshelf."
    "Please move and open the cabinet in front of me …". An affordance the object exercises
    itself (``an:performedByObject true``: "can step aside") is asked of it: "Could the person
    in front of me please step aside …?".
    """
    if not members:
        raise ValueError("a joint request needs at least one member")
    ordered = mention_order(members)
    names = _labels(ordered, vocab)
    verbs: dict[str, list[str]] = {}
    asks: dict[str, list[str]] = {}
    first: dict[str, JointMember] = {}
    for m in ordered:
        aff = vocab.affordances[m.affordance]
        asked_of = asks if aff.performed_by_object else verbs
        asked_of.setdefault(m.object_id, []).append(aff.verb.strip())
        first.setdefault(m.object_id, m)
    done = [f"{_and(vs)} {_things(ms, names)}" for vs, ms in _by_verbs(verbs, first)]
    asked = [f"{_things(ms, names)} please {_and(vs)}" for vs, ms in _by_verbs(asks, first)]
    goal = goal_phrase(goal_label)
    if math.isinf(baseline_cost):
        purpose = f"so I can continue to {goal}"
    else:
        saving = steps(baseline_cost - resulting_cost)
        purpose = f"so my route to {goal} is {saving} shorter"
    if not asked:
        return f"Please {_and(done)} {purpose}."
    could = " and could ".join(asked)
    if not done:
        return f"Could {could} {purpose}?"
    return f"Please {_and(done)}, and could {could}, {purpose}?"


def _by_verbs(
    verbs: dict[str, list[str]], first: dict[str, JointMember]
) -> list[tuple[list[str], list[JointMember]]]:
    """Objects sharing the same verbs, in order of first mention."""
    groups: dict[tuple[str, ...], list[JointMember]] = {}
    for oid, vs in verbs.items():
        groups.setdefault(tuple(vs), []).append(first[oid])
    return [(list(vs), ms) for vs, ms in groups.items()]


def _sentence(
    status: Status,
    members: Sequence[JointMember],
    goal_label: str,
    k: int,
    c0: float,
    c: float,
    vocab: Vocabulary,
) -> str:
    if status is Status.ROUTE_CLEAR:
        return summary_sentence(status, (), goal_label, vocab=vocab)
    if status is Status.BLOCKED_UNEXPLAINED:
        changes = "change" if k == 1 else f"set of up to {k} changes"
        return f"No {changes} I know of would let me reach {goal_phrase(goal_label)}."
    return joint_request(members, goal_label, c0, c, vocab)


def _status(result: JointResult) -> Status:
    return status_of(result.baseline_cost, result.members)


# -- the pipeline ------------------------------------------------------------------------------


def explain_joint(
    scene: Scene | SceneInput | str | Path,
    *,
    max_changes: int = DEFAULT_MAX_CHANGES,
    profile: str | None = None,
    connectivity: int = 4,
    reasoner: Reasoner = "native",
    method: Method = "auto",
    validate: bool = True,
    kb: KnowledgeBase | None = None,
) -> JointExplanation:
    """The smallest set of at most ``max_changes`` changes restoring (or best shortening) the route.

    ``scene`` is a :class:`Scene`, a loaded input or the path of a scene file; ``profile`` names
    a cost profile (default: the TBox's default). ``method`` picks the solver (docs/joint.md);
    ``auto`` is exact.
    """
    max_changes = arguments.integer("max_changes", max_changes, 1)
    connectivity = check_connectivity(connectivity)
    check_reasoner(reasoner)
    arguments.choice("method", method, METHODS)
    kb = or_bundled(kb)
    cost_profile = resolve_profile(profile, kb)
    clock = Clock()
    reasoned = reason_input(scene, cost_profile, kb=kb, reasoner=reasoner, validate=validate,
                            clock=clock)
    scene = reasoned.scene
    semantics = object_semantics(kb, reasoner)
    base = cost_map(scene, cost_profile, object_costs(scene, cost_profile, reasoned.passable))
    return explain_joint_from(
        scene,
        reasoned.pairs,
        cost_profile,
        kb,
        max_changes=max_changes,
        connectivity=connectivity,
        method=method,
        timings=clock.timings,
        base=base,
        semantics=semantics,
    )


def explain_joint_from(
    scene: Scene,
    pairs: Sequence[Pair],
    profile: CostProfile,
    kb: KnowledgeBase | None = None,
    *,
    max_changes: int = DEFAULT_MAX_CHANGES,
    connectivity: int = 4,
    method: Method = "auto",
    timings: dict[str, float] | None = None,
    base: CostMap | None = None,
    semantics: ObjectSemantics | None = None,
) -> JointExplanation:
    """:func:`explain_joint` from already enumerated candidates (no new RDF; the costs come
    from the rules' conclusions as tabulated for each object pattern)."""
    kb = kb or bundled()
    vocab = kb.vocabulary
    timings = {} if timings is None else timings
    clock = time.perf_counter()
    problem = build_problem(scene, pairs, profile, kb, connectivity, base, semantics)
    base = CostMap(problem.costs, {}) if base is None else base
    result = solve(problem, max_changes, method)
    timings["search"] = time.perf_counter() - clock
    start, goal = scene.robot.cell, scene.task.goal
    baseline = shortest_path(base.costs, start, goal, connectivity=connectivity)
    after = shortest_path(
        problem.costs_under(result.members), start, goal, connectivity=connectivity
    )
    members = mention_order(
        JointMember(
            m.object_id,
            scene.object(m.object_id).type,
            m.affordance,
            relation_in(scene, m.object_id, vocab.relations),
            m.effort,
        )
        for m in result.members
    )
    status = _status(result)
    sentence = _sentence(
        status, members, scene.task.goal_label, max_changes, baseline.cost, after.cost, vocab
    )
    return JointExplanation(
        scene_name=scene.name,
        timestep=scene.timestep,
        goal_label=scene.task.goal_label,
        status=status,
        members=members,
        baseline_cost=baseline.cost,
        resulting_cost=after.cost if result.found else baseline.cost,
        total_effort=result.effort,
        baseline_path=baseline.path,
        resulting_path=after.path if result.found else baseline.path,
        sentence=sentence,
        max_changes=max_changes,
        profile=profile.name,
        connectivity=connectivity,
        method=result.method,
        candidates=tuple((p.object_id, p.affordance) for p in pairs),
        timings=timings,
    )


__all__ = [
    "JointExplanation",
    "JointMember",
    "apply_members",
    "build_problem",
    "explain_joint",
    "explain_joint_from",
    "joint_request",
    "mention_order",
]

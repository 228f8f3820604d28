"""The compared methods: ontology-guided counterfactual reasoning, the semantic-only baseline.

The ontology-guided method evaluates every hypothetical intervention h(x, a), "object x's
unmet affordance a becomes fulfilled", by re-costing x's cell and re-planning (through
``affordnav.planning``), scores it with the paper's utility U and ranks by the profile's key.
The baseline never plans: it ranks objects with an unmet affordance by closeness to the
direct corridor's row.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from operator import itemgetter
from typing import TYPE_CHECKING, Literal

import numpy as np
import numpy.typing as npt

from affordnav.bench.paper import BenchEnv, BenchObject, Cell, cost_array
from affordnav.bench.profiles import ROBOT_HEADING, BenchProfile
from affordnav.bench.records import TOP_K, Candidate, Reasoning
from affordnav.explanation.ranking import utility
from affordnav.planning import engine as engines

if TYPE_CHECKING:
    from affordnav.planning.counterfactual import Change

ONTOLOGY = "ontology_guided"
BASELINE = "semantic_only"
GOAL_LABEL = "bookshelf"
#: roles whose helpful interventions form the role-based ground truth
SHORTCUT_ROLES = frozenset({"shortcut", "blocker", "door"})
#: counterfactual evaluator: "fast" plans once and reuses distance fields, "brute" replans
EvalMethod = Literal["fast", "brute"]


def _fulfilled_cost(obj: BenchObject, affordance: str, profile: BenchProfile) -> float:
    return profile.cost_fulfilled(obj, frozenset((affordance,)))


def _change(env: BenchEnv, obj: BenchObject, affordance: str, profile: BenchProfile) -> Change:
    """h(x, a) on x's cells; a cell shared with other objects keeps their highest cost."""
    from affordnav.planning.counterfactual import Change  # multi-cell objects only

    new = _fulfilled_cost(obj, affordance, profile)
    if not obj.cells:  # one cell, never shared (the paper's objects)
        return Change((obj.cell,), (new,))
    others: dict[Cell, float] = {}
    for other in env.objects:
        if other.object_id != obj.object_id:
            c = profile.cost_of(other)
            for cell in other.footprint:
                others[cell] = max(others.get(cell, c), c)
    return Change(obj.footprint, tuple(max(new, others.get(c, new)) for c in obj.footprint))


def interventions(
    env: BenchEnv, profile: BenchProfile
) -> tuple[list[tuple[BenchObject, str]], list[Change]]:
    """Every admissible h(x, a) (as the rules conclude for x), in object then affordance
    order, and its cell change."""
    from affordnav.planning.counterfactual import Change

    pairs, specs = intervention_specs(env, profile)
    return pairs, [Change(cells, costs) for cells, costs in specs]


def intervention_specs(
    env: BenchEnv, profile: BenchProfile
) -> tuple[list[tuple[BenchObject, str]], list[tuple[tuple[Cell, ...], tuple[float, ...]]]]:
    """:func:`interventions` with each change as the planning engine takes it,
    ``(cells, new costs)``."""
    pairs, specs, _efforts = _intervention_parts(env, profile)
    return pairs, specs


def _intervention_parts(
    env: BenchEnv, profile: BenchProfile
) -> tuple[list[tuple[BenchObject, str]], list[tuple[tuple[Cell, ...], tuple[float, ...]]],
           list[float]]:
    """:func:`intervention_specs` and each intervention's effort."""
    pairs: list[tuple[BenchObject, str]] = []
    specs: list[tuple[tuple[Cell, ...], tuple[float, ...]]] = []
    efforts: list[float] = []
    interventions_of = profile.interventions_of
    for obj in env.objects:
        for a, new, effort in interventions_of(obj):
            pairs.append((obj, a))
            efforts.append(effort)
            if obj.cells:
                change = _change(env, obj, a, profile)
                specs.append((change.cells, change.new_costs))
            else:  # one cell, never shared (the paper's objects)
                specs.append(((obj.cell,), (new,)))
    return pairs, specs, efforts


def role_of(env: BenchEnv, obj: BenchObject, profile: BenchProfile) -> str:
    """The object's role; with ``corridor_blockers`` a distractor on the direct corridor blocks."""
    if profile.corridor_blockers and obj.role == "distractor":
        direct = set(env.direct)
        if any(c in direct for c in obj.footprint):
            return "shortcut"
    return obj.role


def affordnav_sentence(
    env: BenchEnv, obj: BenchObject, candidate: Candidate, base: float, profile: BenchProfile
) -> str:
    """affordnav's request for a factor (``verbalize.factor_sentence``), as ``explain`` says it."""
    # the verbaliser and the scene's relations: only for profiles with affordnav's sentences
    from affordnav.explanation import verbalize
    from affordnav.explanation.result import Candidate as ExplainedCandidate
    from affordnav.scene.model import Robot, SceneObject
    from affordnav.scene.relations import relation_of

    states = {profile.ontology_name(obj.type_name, a): bool(v) for a, v in obj.states.items()}
    scene_obj = SceneObject(obj.object_id, obj.type_name, obj.footprint, states)
    explained = ExplainedCandidate(
        object_id=obj.object_id,
        object_type=obj.type_name,
        affordance=profile.ontology_name(obj.type_name, candidate.affordance),
        relation=relation_of(scene_obj, Robot(env.start, ROBOT_HEADING),
                             profile.knowledge.vocabulary.relations),
        baseline_cost=base,
        hypothetical_cost=candidate.hypothetical_cost,
        utility=candidate.utility,
        effort=candidate.effort,
    )
    return verbalize.factor_sentence(explained, GOAL_LABEL)


def top_sentence(
    env: BenchEnv, reasoning: Reasoning, profile: BenchProfile
) -> str:
    """The example sentence of the top factor in the profile's wording ("" without one)."""
    return _sentence(env, reasoning.top(), reasoning.base_cost, profile)


def _sentence(env: BenchEnv, top: Sequence[Candidate], base: float, profile: BenchProfile
              ) -> str:
    """:func:`top_sentence` of a reasoning whose prediction is ``top`` and C0 ``base``."""
    if not top:
        return ""
    if not profile.affordnav_sentences:
        return suggestion(top[0])
    obj = next(o for o in env.objects if o.object_id == top[0].object_id)
    return affordnav_sentence(env, obj, top[0], base, profile)


def reason(env: BenchEnv, profile: BenchProfile, method: EvalMethod = "fast") -> Reasoning:
    """Evaluate every unmet affordance of every object and rank the interventions."""
    return reason_many((env,), profile, method)[0]


def reason_many(
    envs: Sequence[BenchEnv], profile: BenchProfile, method: EvalMethod = "fast",
    cost_maps: list[npt.NDArray[np.float64]] | None = None,
) -> list[Reasoning]:
    """:func:`reason` for many environments; with ``fast``, C0 and every intervention's cost
    of all of them come from one ``evaluate_many`` call of the planning engine (the same
    numbers as ``shortest_path`` + ``evaluate``, docs/planner.md). ``cost_maps`` (a list)
    receives each environment's cost map."""
    prepared = [(cost_array(env, profile), *_intervention_parts(env, profile)) for env in envs]
    if cost_maps is not None:
        cost_maps.extend(costs for costs, _pairs, _specs, _efforts in prepared)
    planned: Sequence[tuple[float, Sequence[float]]]
    if method == "fast":
        planned = planning_engine().evaluate_many(
            [(costs, env.start, env.goal, specs)
             for env, (costs, _pairs, specs, _efforts) in zip(envs, prepared, strict=True)], 4)
    else:
        from affordnav.planning.counterfactual import Change, evaluate
        from affordnav.planning.grid import shortest_path

        planned = [
            (shortest_path(costs, env.start, env.goal).cost,
             [float(c) for c in evaluate(costs, env.start, env.goal,
                                         [Change(*c) for c in specs], method=method)]
             if specs else [])
            for env, (costs, _pairs, specs, _efforts) in zip(envs, prepared, strict=True)
        ]
    return [
        _ranked(env, profile, float(base), pairs, efforts, new_costs)
        for env, (_costs, pairs, _changes, efforts), (base, new_costs) in zip(
            envs, prepared, planned, strict=True)
    ]


_ENGINE: list[engines.Engine] = []


def planning_engine() -> engines.Engine:
    """The planning engine (``planning.engine.default()``), chosen once per process."""
    if not _ENGINE:
        _ENGINE.append(engines.default())
    return _ENGINE[0]


def _ranked(env: BenchEnv, profile: BenchProfile, base: float,
            pairs: Sequence[tuple[BenchObject, str]], efforts: Sequence[float],
            new_costs: Sequence[float]) -> Reasoning:
    lam, relation, start = profile.lam, profile.relation, env.start
    by_corridor = profile.corridor_blockers  # else role_of is the object's own role
    candidates = []
    last: BenchObject | None = None
    role = direction = ""
    for (obj, a), effort, c in zip(pairs, efforts, new_costs, strict=True):
        if obj is not last:  # an object's interventions are consecutive
            role = role_of(env, obj, profile) if by_corridor else obj.role
            last, direction = obj, relation(start, obj.cell)
        c = float(c)
        candidates.append(Candidate(obj.object_id, obj.type_name, obj.cell, a, role,
                                    direction, c, utility(base, c, lam), effort))
    candidates.sort(key=profile.ranking_key)
    ranked = tuple(candidates)
    top = [c for c in ranked[:TOP_K] if c.utility > 0]  # Reasoning.top
    return Reasoning(base, ranked, _sentence(env, top, base, profile))


def semantic_only(env: BenchEnv, profile: BenchProfile, k: int = TOP_K) -> list[tuple[str, str]]:
    """The baseline's top ``k`` (object, first unmet affordance) pairs.

    Score −(distance of the object's nearest cell to the start–goal line), higher first, ties
    by object id under the profile's id key; no utility filter (the baseline knows nothing
    about routes). On the paper's map the line is the start's row: −|row − start row|.
    """
    candidates_of, id_key = profile.candidates_of, profile.id_key
    sy = env.start[1]
    level = sy == env.goal[1]
    scored = []  # (distance, id key, id, first unmet affordance): closest first
    for obj in env.objects:
        affs = candidates_of(obj)
        if affs:
            distance = (float(abs(obj.cell[1] - sy)) if level and not obj.cells  # level line
                        else min(line_distance(env, c) for c in obj.footprint))
            scored.append((distance, id_key(obj.object_id), obj.object_id, affs[0]))
    scored.sort(key=_BY_DISTANCE_THEN_ID)  # stable: equal keys keep the objects' order
    return [(oid, aff) for _d, _key, oid, aff in scored[:k]]


_BY_DISTANCE_THEN_ID = itemgetter(0, 1)


def line_distance(env: BenchEnv, cell: Cell) -> float:
    """Distance of ``cell`` to the straight line through start and goal (|Δrow| if level)."""
    (sx, sy), (gx, gy) = env.start, env.goal
    if sy == gy:
        return float(abs(cell[1] - sy))
    dx, dy = gx - sx, gy - sy
    return abs(dx * (cell[1] - sy) - dy * (cell[0] - sx)) / math.hypot(dx, dy)


def ground_truth(reasoning: Reasoning) -> set[tuple[str, str]]:
    """The role-based ground truth: the shortcut (blocker) objects' interventions with U > 0."""
    return {c.key for c in reasoning.ranked if c.role in SHORTCUT_ROLES and c.utility > 0}


def suggestion(candidate: Candidate) -> str:
    """The reference's "suggestive" sentence for one factor."""
    return (
        f"Please make the {candidate.type_name} {candidate.relation} of me satisfy the "
        f"{candidate.affordance} affordance so that I can continue safely."
    )

"""The ontology pipeline: every environment through the explainer as a real scene.

``--pipeline ontology`` builds a :class:`~affordnav.scene.model.Scene` from the environment
and calls :func:`affordnav.explanation.explainer.explain` with the profile's TBox cost profile: OWL
ABox, SHACL validation, SWRL rules, SPARQL candidates, cost map, planner, ranking. The default
``fast`` pipeline (``bench.methods.reason``) does the same reasoning in memory.

What cannot go through the ontology, and how the bench handles it (``paper`` profile):

- *person "movable"*: the TBox admits only ``CanStepAside`` on a Person (SHACL rejects
  anything else), so the scene asserts ``can_step_aside`` and the bench maps the name back.
- *ids compared as strings*: ``affordnav.explanation.ranking`` orders ids naturally, so for the
  paper profile the bench re-sorts ``explain``'s evaluated candidates with the reference's key. The
  candidate set, C0, every hypothetical cost and U still come from the pipeline.
- *the reference's sentence and (row, col) direction words*: bench-side text, not the
  verbaliser's; the affordnav profile takes ``explain``'s own factor sentence.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from affordnav.bench.methods import EvalMethod, role_of, suggestion
from affordnav.bench.paper import BenchEnv
from affordnav.bench.profiles import ROBOT_HEADING, BenchProfile
from affordnav.bench.records import Candidate, Reasoning
from affordnav.explanation.explainer import explain
from affordnav.explanation.result import Explanation
from affordnav.scene.model import GridMap, Robot, Scene, SceneObject, Task

GOAL_LABEL = "bookshelf"
Key = tuple[str, str]


def env_to_scene(env: BenchEnv, profile: BenchProfile) -> Scene:
    """The environment as a scene at t = 0: walls off the free cells, the robot at the start."""
    walls = np.ones((env.size, env.size), dtype=bool)
    for x, y in env.free_cells:
        walls[y, x] = False
    objects = tuple(
        SceneObject(
            o.object_id,
            o.type_name,
            o.footprint,
            {profile.ontology_name(o.type_name, a): bool(v) for a, v in o.states.items()},
        )
        for o in env.objects
    )
    return Scene(
        map=GridMap(walls),
        robot=Robot(env.start, ROBOT_HEADING),
        task=Task(env.start, env.goal, GOAL_LABEL),
        objects=objects,
        timestep=0,
        name=f"bench_seed_{env.seed}",
    )


def explain_env(
    env: BenchEnv, profile: BenchProfile, method: EvalMethod = "fast", validate: bool = True
) -> Explanation:
    """``explain`` on the environment's scene under the profile's knowledge base and TBox cost
    profile; ``validate`` runs SHACL inside ``explain``."""
    return explain(
        env_to_scene(env, profile),
        kb=profile.knowledge,
        profile=profile.tbox_profile,
        lam=profile.lam,
        method=method,
        validate=validate,
    )


def from_explanation(env: BenchEnv, profile: BenchProfile, e: Explanation) -> Reasoning:
    """The bench's :class:`Reasoning` read off an explanation (ranked per the profile)."""
    objects = {o.object_id: o for o in env.objects}
    candidates = []
    for c in e.candidates:
        obj = objects[c.object_id]
        candidates.append(
            Candidate(
                object_id=c.object_id,
                type_name=c.object_type,
                cell=obj.cell,
                affordance=profile.bench_name(c.object_type, c.affordance),
                role=role_of(env, obj, profile),
                relation=profile.relation(env.start, obj.cell),
                hypothetical_cost=c.hypothetical_cost,
                utility=c.utility,
                effort=c.effort,
            )
        )
    ranked: Sequence[Candidate] = (
        candidates if profile.ontology_ranks else sorted(candidates, key=profile.ranking_key)
    )
    r = Reasoning(float(e.baseline_cost), tuple(ranked))
    top = r.top()
    if not top:
        sentence = ""
    elif profile.affordnav_sentences:
        sentence = e.factors[0].sentence if e.factors else ""
    else:
        sentence = suggestion(top[0])
    return Reasoning(r.base_cost, r.ranked, sentence)


def reason_ontology(
    env: BenchEnv, profile: BenchProfile, method: EvalMethod = "fast", validate: bool = True
) -> Reasoning:
    """The ontology pipeline's reasoning on one environment."""
    return from_explanation(env, profile, explain_env(env, profile, method, validate))


def joint_ontology(
    env: BenchEnv, profile: BenchProfile, reasoning: Reasoning
) -> tuple[Key, ...]:
    """``explanation.joint.explain_joint_from`` on the pipeline's candidates."""
    from affordnav.explanation.joint import explain_joint_from

    kb = profile.knowledge
    scene = env_to_scene(env, profile)
    types = {o.object_id: o.type_name for o in env.objects}
    pairs = [
        _Pair(c.object_id, profile.ontology_name(types[c.object_id], c.affordance))
        for c in reasoning.ranked
    ]
    j = explain_joint_from(scene, pairs, kb.profile(profile.tbox_profile), kb, max_changes=2)
    return tuple(
        (m.object_id, profile.bench_name(types[m.object_id], m.affordance)) for m in j.members
    )


class _Pair:
    """An admissible h(x, a) by name (what ``explain_joint_from`` needs of a candidate)."""

    def __init__(self, object_id: str, affordance: str) -> None:
        self.object_id = object_id
        self.affordance = affordance

"""The method's joint explanation of an environment: ``affordnav.planning.joint`` with k = 2.

Used only where no single change restores a route. The problem is built from the method's
own cost map (``paper.cost_array``) and, per object, the cost the rules conclude for every
subset of its admissible interventions fulfilled (``BenchProfile.object_cost``).
"""

from __future__ import annotations

import itertools

from affordnav.bench.paper import BenchEnv, cost_array
from affordnav.bench.profiles import BenchProfile
from affordnav.planning.joint import Intervention, JointObject, JointProblem, solve

Key = tuple[str, str]
MAX_CHANGES = 2


def joint_proposal(env: BenchEnv, profile: BenchProfile) -> tuple[Key, ...]:
    """The method's preferred set of at most two changes (``()`` if none helps)."""
    costs = cost_array(env, profile)
    objects: list[JointObject] = []
    interventions: list[Intervention] = []
    for obj in env.objects:
        affs = profile.candidates(obj.type_name, obj.states)
        table: dict[frozenset[str], float] = {}
        for r in range(len(affs) + 1):
            for subset in itertools.combinations(affs, r):
                states = {a: 1 if a in subset else v for a, v in obj.states.items()}
                table[frozenset(subset)] = profile.object_cost(obj.type_name, states)
        objects.append(JointObject(obj.object_id, obj.footprint, table))
        interventions += [
            Intervention(obj.object_id, a, profile.effort(obj.type_name, a)) for a in affs
        ]
    problem = JointProblem(costs, env.start, env.goal, objects, interventions)
    result = solve(problem, max_changes=MAX_CHANGES)
    return tuple((m.object_id, m.affordance) for m in result.members)

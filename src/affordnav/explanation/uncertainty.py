"""Uncertain affordance states: rank changes by expected utility, hedge the sentence.

A scene object may carry ``probabilities`` = P(fulfilled) per affordance (OWL
``an:stateProbability``). Each state with 0 < p < 1 is an independent Bernoulli variable; a
state with p ∈ {0, 1} is certain at ``bool(p)`` (the probability overrides the boolean);
a state without a probability is certain at its boolean. A world w fixes every state.

For a candidate h(x, a) (docs/uncertainty.md):

    E[U(h)] = Σ_w P(w) · U_w(h),   U_w(h) = 0 in every world where a is already fulfilled,

so E[U(h)] = P(a unfulfilled) · E[U(h) | a unfulfilled]: a change is only worth asking for
in the worlds where it is still undone, and the other uncertain states are averaged over
their joint distribution. The sum is exact by enumeration for at most ``exact_limit``
relevant uncertain states; beyond, it is a seeded Monte-Carlo mean over N worlds with the
Hoeffding bound P(|Ê − E| ≥ ε·R) ≤ δ for every candidate at once (union bound):
N = ⌈ln(2m/δ) / (2ε²)⌉, m candidates, R an upper bound on U.

The ontology stages run once (on the world where every uncertain state is unfulfilled,
whose candidates are all that any world can have); each world then reuses
:func:`affordnav.explanation.explainer.evaluate_candidates` with the candidates unfulfilled in it.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from affordnav import arguments
from affordnav.explanation import ranking as ranking_
from affordnav.explanation import verbalize
from affordnav.explanation.explainer import (
    Clock,
    Evaluated,
    check_connectivity,
    evaluate_candidates,
    hypothetical_path,
    reason,
    resolve_profile,
    status_of,
)
from affordnav.explanation.result import Candidate, Explanation, Factor, Status
from affordnav.knowledge.base import KnowledgeBase, bundled, or_bundled
from affordnav.knowledge.model import CostProfile, Vocabulary
from affordnav.reasoning.candidates import CandidatePair
from affordnav.reasoning.semantics import ObjectSemantics, object_semantics
from affordnav.scene import io
from affordnav.scene.model import Scene, SceneObject

State = tuple[str, str]  # (object id, affordance)

DEFAULT_EXACT_LIMIT = 10
DEFAULT_EPSILON = 0.05
DEFAULT_DELTA = 0.05
#: at most this many worlds are drawn (each is evaluated; 50× the Hoeffding default at 1000
#: candidates); the draws are made in blocks, so memory does not grow with the count
MAX_SAMPLES = 100_000
#: exact enumeration covers at most 2**MAX_EXACT_LIMIT worlds
MAX_EXACT_LIMIT = 16
_DRAW_BLOCK = 4096
#: sampled worlds drawn again reuse their tally rows; the memo is cleared beyond this many
#: rows (candidates summed over the worlds kept, ≈ 100 bytes each)
_MEMO_ROWS = 1 << 19
#: representative worlds kept evaluated for the top factors' routes (others: evaluated again)
_KEPT_WORLDS = 4


@dataclass(frozen=True)
class UncertainCandidate:
    """A candidate under uncertainty: its expected utility and how likely it is needed.

    ``candidate`` is the change as seen in its representative world (the most probable world
    in which it helps, else the most probable one in which it is undone), with
    ``utility`` set to the expected utility.
    """

    candidate: Candidate
    p_unfulfilled: float
    p_restores: float
    expected_utility: float
    world_probability: float


@dataclass(frozen=True)
class UncertainExplanation:
    """The expected-utility explanation and how it was computed."""

    explanation: Explanation
    candidates: tuple[UncertainCandidate, ...]
    uncertain_states: tuple[State, ...]
    ignored_states: tuple[State, ...]
    method: str
    worlds: int
    p_blocked: float
    error_bound: float
    confidence: float

    @property
    def sentence(self) -> str:
        return self.explanation.sentence


# -- worlds --------------------------------------------------------------------------------


def certain_states(scene: Scene) -> dict[State, bool]:
    """Every state fixed by the scene: p ∈ {0, 1} → bool(p), no probability → the boolean."""
    out: dict[State, bool] = {}
    for obj in scene.objects:
        for a, s in obj.affordances.items():
            p = obj.probabilities.get(a)
            if p is None:
                out[(obj.id, a)] = s
            elif p in (0.0, 1.0):
                out[(obj.id, a)] = p == 1.0
    return out


def uncertain_states(scene: Scene) -> dict[State, float]:
    """Every state with 0 < P(fulfilled) < 1, in scene order."""
    return {
        (obj.id, a): p
        for obj in scene.objects
        for a, p in obj.probabilities.items()
        if 0.0 < p < 1.0
    }


def relevant(
    scene: Scene, profile: CostProfile, states: Mapping[State, float],
    semantics: ObjectSemantics | None = None,
) -> list[State]:
    """The uncertain states that can change some cell's cost (the others change nothing).

    (x, a) is irrelevant when x's cost is the same with a fulfilled and unfulfilled under
    every assignment of x's other uncertain states: then no route, and no other candidate's
    utility, depends on it, and h(x, a) itself is worth 0 in every world.
    """
    semantics = semantics or object_semantics(bundled())
    fixed = certain_states(scene)
    by_id = {obj.id: obj for obj in scene.objects}  # scene.object(id) is a linear scan
    out = []
    for (oid, a) in states:
        obj = by_id[oid]
        others = [b for b in obj.affordances if b != a and (oid, b) in states]
        base = {b: fixed[(oid, b)] for b in obj.affordances if (oid, b) in fixed}
        for values in itertools.product((False, True), repeat=len(others)):
            st = dict(base, **dict(zip(others, values, strict=True)))
            if semantics.cell_cost(profile, obj.type, {**st, a: True}) != semantics.cell_cost(
                profile, obj.type, {**st, a: False}
            ):
                out.append((oid, a))
                break
    return out


def world_scene(scene: Scene, states: Mapping[State, bool]) -> Scene:
    """``scene`` with the given states (probabilities dropped: the world is certain)."""
    objects = []
    for obj in scene.objects:
        new = {a: states.get((obj.id, a), s) for a, s in obj.affordances.items()}
        objects.append(SceneObject(obj.id, obj.type, obj.cells, new))
    return replace(scene, objects=tuple(objects))


def _sampled_worlds(
    rng: np.random.Generator, p_vec: np.ndarray, worlds: int
) -> Iterator[tuple[tuple[bool, ...], float]]:
    """``worlds`` draws of the uncertain states, each of weight 1/worlds, in blocks (the
    same stream as one ``rng.random((worlds, k))`` call, without its memory)."""
    left = worlds
    while left:
        block = min(left, _DRAW_BLOCK)
        for row in rng.random((block, len(p_vec))) < p_vec:
            yield tuple(bool(v) for v in row), 1.0 / worlds
        left -= block


def hoeffding_samples(candidates: int, epsilon: float, delta: float) -> int:
    """N such that P(|Ê − E| ≥ ε·R) ≤ δ for all ``candidates`` means at once (at most
    2**63 − 1, far beyond any sample budget: for ε below about 1e-154, 2ε² underflows to 0
    or N overflows to inf)."""
    if not (0 < epsilon < 1 and 0 < delta < 1):
        raise ValueError("epsilon and delta must lie in (0, 1)")
    most = 2**63 - 1
    denominator = 2 * epsilon**2
    need = math.log(2 * max(candidates, 1) / delta) / denominator if denominator else math.inf
    return math.ceil(need) if need < most else most


def hoeffding_epsilon(candidates: int, samples: int, delta: float) -> float:
    """The relative error ε that ``samples`` worlds guarantee with confidence 1 − δ."""
    return math.sqrt(math.log(2 * max(candidates, 1) / delta) / (2 * samples))


def utility_range(
    scene: Scene, profile: CostProfile, lam: float, connectivity: int,
    pessimistic_c0: float | None = None,
) -> float:
    """R ≥ every utility U_w(h) over all worlds.

    If every cost rule clears to no more than its blocked cost (fulfilling never makes a cell
    dearer) and the world with every uncertain state unfulfilled (``pessimistic_c0``) has a
    route, every world has one and U ≤ C0(w) ≤ that C0. Otherwise R = max(Λ, B), B the sum
    over free cells of the highest finite cost the cell can take (√2 × that when 8-connected):
    a shortest route enters each cell at most once, so no finite route costs more.
    """
    monotone = all(r.cleared_cost <= r.blocked_cost for r in profile.rules.values())
    if monotone and pessimistic_c0 is not None and math.isfinite(pessimistic_c0):
        return pessimistic_c0
    worst = np.ones((scene.map.height, scene.map.width))
    for obj in scene.objects:
        rule = profile.rule(obj.type)
        finite = [c for c in (rule.blocked_cost, rule.cleared_cost) if math.isfinite(c)]
        high = max(finite, default=1.0)
        for x, y in obj.cells:
            if scene.map.contains((x, y)):
                worst[y, x] = max(worst[y, x], high)
    worst[scene.map.walls] = 0.0
    bound = float(worst.sum()) * (math.sqrt(2) if connectivity == 8 else 1.0)
    return max(lam, bound)


# -- explaining ----------------------------------------------------------------------------


@dataclass
class _Tally:
    eu: float = 0.0
    restores: float = 0.0
    rep: tuple[bool, ...] | None = None
    rep_p: float = -1.0
    rep_helps: bool = False


def explain_uncertain(
    scene: Scene | str | Path,
    *,
    top_k: int = 2,
    profile: str | None = None,
    connectivity: int = 4,
    lam: float = ranking_.DEFAULT_LAMBDA,
    ranking: ranking_.Mode = "utility",
    beta: float = ranking_.DEFAULT_BETA,
    validate: bool = True,
    exact_limit: int = DEFAULT_EXACT_LIMIT,
    epsilon: float = DEFAULT_EPSILON,
    delta: float = DEFAULT_DELTA,
    samples: int | None = None,
    seed: int = 0,
    kb: KnowledgeBase | None = None,
) -> UncertainExplanation:
    """Explain a scene with uncertain affordance states by expected utility (module doc).

    Exact for at most ``exact_limit`` relevant uncertain states; else ``samples`` worlds
    (default: :func:`hoeffding_samples` for ``epsilon``, ``delta``) drawn with ``seed``.
    """
    top_k = arguments.integer("top_k", top_k, 1)
    connectivity = check_connectivity(connectivity)
    ranking_.check_mode(ranking, beta)
    ranking_.check_lambda(lam)
    exact_limit = arguments.integer("exact_limit", exact_limit, 0, MAX_EXACT_LIMIT)
    if samples is not None:
        samples = arguments.integer("samples", samples, 1, MAX_SAMPLES)
    seed = arguments.integer("seed", seed, 0)
    for name, value in (("epsilon", epsilon), ("delta", delta)):
        arguments.number(name, value, 0.0, 1.0, low_open=True, high_open=True)
    kb = or_bundled(kb)
    vocab = kb.vocabulary
    semantics = object_semantics(kb)
    cost_profile = resolve_profile(profile, kb)
    if not isinstance(scene, Scene):
        scene = io.read(arguments.path("scene", scene, "a Scene or the path of a scene file"),
                        kb)
    clock = Clock()
    probs = uncertain_states(scene)
    keep = relevant(scene, cost_profile, probs, semantics)
    ignored = tuple(s for s in probs if s not in keep)
    fixed = certain_states(scene)
    # irrelevant states are fixed unfulfilled: they stay candidates, worth 0 in every world
    fixed.update({s: False for s in ignored})
    variables = tuple(keep)
    pessimistic = world_scene(scene, {**fixed, **{s: False for s in variables}})
    reasoned = reason(pessimistic, cost_profile, kb=kb, validate=validate, source=scene.name,
                      clock=clock)
    pairs = reasoned.pairs

    def evaluate_world(values: tuple[bool, ...]) -> tuple[Scene, Evaluated]:
        states = {**fixed, **dict(zip(variables, values, strict=True))}
        world = world_scene(scene, states)
        open_pairs = [p for p in pairs if not states[(p.object_id, p.affordance)]]
        return world, evaluate_candidates(
            world, open_pairs, cost_profile, kb=kb, semantics=semantics,
            connectivity=connectivity, lam=lam, clock=clock,
        )

    def probability(values: tuple[bool, ...]) -> float:
        out = 1.0
        for s, v in zip(variables, values, strict=True):
            out *= probs[s] if v else 1.0 - probs[s]
        return out

    tallies = {(p.object_id, p.affordance): _Tally() for p in pairs}
    p_blocked = 0.0
    if len(variables) <= exact_limit:
        method, error, confidence = "exact", 0.0, 1.0
        draws: Iterator[tuple[tuple[bool, ...], float]] = (
            (values, probability(values))
            for values in itertools.product((False, True), repeat=len(variables))
        )
        worlds = 2 ** len(variables)
    else:
        method = "sampled"
        worlds = samples if samples is not None else hoeffding_samples(len(pairs), epsilon, delta)
        worlds = min(worlds, MAX_SAMPLES)
        p_vec = np.array([probs[s] for s in variables])
        draws = _sampled_worlds(np.random.default_rng(seed), p_vec, worlds)
        confidence = 1.0 - delta
        c0_pessimistic = evaluate_world(tuple(False for _ in variables))[1].baseline.cost
        error = hoeffding_epsilon(len(pairs), worlds, delta) * utility_range(
            scene, cost_profile, lam, connectivity, c0_pessimistic
        )
    # What a world contributes to the tallies, kept for worlds drawn again (sampled worlds
    # repeat when there are few uncertain states): whether it is blocked and each
    # candidate's (tally, utility, restores), not its Evaluated, which holds map-sized
    # distance fields (1 024 of them, the exact default, on a 4 000 000-cell map would not
    # fit in memory). Exact worlds are each enumerated once, so they are not kept at all.
    memo: dict[tuple[bool, ...], tuple[bool, list[tuple[_Tally, float, bool]]]] = {}
    memo_rows = 0
    for values, weight in draws:
        summary = memo.get(values)
        if summary is None:
            evaluated = evaluate_world(values)[1]
            summary = (math.isinf(evaluated.baseline.cost),
                       [(tallies[(c.object_id, c.affordance)], c.utility, c.restores_feasibility)
                        for c in evaluated.candidates])
            del evaluated
            if method == "sampled":
                if memo_rows + len(summary[1]) > _MEMO_ROWS:
                    memo.clear()
                    memo_rows = 0
                memo[values] = summary
                memo_rows += len(summary[1])
        blocked, rows = summary
        if blocked:
            p_blocked += weight
        p_world = probability(values)
        for t, utility, restores in rows:
            t.eu += weight * utility
            if restores:
                t.restores += weight
            helps = utility > 0
            if (helps, p_world) > (t.rep_helps, t.rep_p):
                t.rep, t.rep_p, t.rep_helps = values, p_world, helps
    memo.clear()

    # the representative worlds, evaluated again one at a time: each candidate is taken from
    # its own world (looked up by key, not by a scan of the world's candidates per pair); a
    # few worlds are kept for the top factors' routes, the others evaluated again if needed
    fallback = tuple(False for _ in variables)
    rep_key = {key: (t.rep if t.rep is not None else fallback) for key, t in tallies.items()}
    kept: dict[tuple[bool, ...], tuple[Scene, Evaluated]] = {}
    seen: dict[State, Candidate] = {}
    wanted: dict[tuple[bool, ...], set[State]] = {}
    for key, values in rep_key.items():
        wanted.setdefault(values, set()).add(key)
    for values, keys in wanted.items():
        world, ev = evaluate_world(values)
        for c in ev.candidates:
            if (c.object_id, c.affordance) in keys:
                seen.setdefault((c.object_id, c.affordance), c)
        if len(kept) < _KEPT_WORLDS:
            kept[values] = (world, ev)
        del world, ev
    unc: list[UncertainCandidate] = []
    world_of: dict[int, tuple[bool, ...]] = {}
    for p in pairs:
        key = (p.object_id, p.affordance)
        t = tallies[key]
        cand = replace(seen[key], utility=t.eu)
        world_of[id(cand)] = rep_key[key]
        unc.append(UncertainCandidate(cand, _p_unfulfilled(scene, p, probs, fixed), t.restores,
                                      t.eu, max(t.rep_p, 0.0)))
    del seen
    by_candidate = {id(u.candidate): u for u in unc}
    ranked = ranking_.rank_by([u.candidate for u in unc], ranking, beta)
    top = ranking_.top_factors(ranked, top_k)
    factors = []
    for i, c in enumerate(top):
        values = world_of[id(c)]
        if values not in kept:
            kept[values] = evaluate_world(values)
        world, ev = kept[values]
        u = by_candidate[id(c)]
        factors.append(Factor(
            rank=i + 1,
            candidate=c,
            baseline_path=ev.baseline.path,
            hypothetical_path=hypothetical_path(world, cost_profile, ev.base, c, connectivity,
                                                semantics, ev),
            sentence=hedged(c, scene.task.goal_label, u.p_unfulfilled, vocab),
        ))
    del kept
    by_id = {obj.id: obj for obj in scene.objects}
    modal_world, modal = evaluate_world(tuple(
        probs[s] > 0.5 or (probs[s] == 0.5 and by_id[s[0]].affordances[s[1]])
        for s in variables
    ))
    status = _status(modal.baseline.cost, factors)
    sentence = (
        factors[0].sentence if factors
        else verbalize.summary_sentence(status, (), scene.task.goal_label, vocab=vocab)
    )
    explanation = Explanation(
        scene_name=scene.name,
        timestep=scene.timestep,
        goal_label=scene.task.goal_label,
        status=status,
        baseline_cost=modal.baseline.cost,
        baseline_path=modal.baseline.path,
        candidates=tuple(ranked),
        factors=tuple(factors),
        sentence=sentence,
        profile=cost_profile.name,
        connectivity=connectivity,
        timings=clock.timings,
    )
    order = {id(c): k for k, c in enumerate(ranked)}
    return UncertainExplanation(
        explanation=explanation,
        candidates=tuple(sorted(unc, key=lambda u: order[id(u.candidate)])),
        uncertain_states=variables,
        ignored_states=ignored,
        method=method,
        worlds=worlds,
        p_blocked=p_blocked,
        error_bound=error,
        confidence=confidence,
    )


def _p_unfulfilled(
    scene: Scene, pair: CandidatePair, probs: Mapping[State, float], fixed: Mapping[State, bool]
) -> float:
    key = (pair.object_id, pair.affordance)
    if key in probs:
        return 1.0 - probs[key]
    return 0.0 if fixed.get(key, False) else 1.0


def _status(c0: float, factors: Sequence[Factor]) -> Status:
    """The deterministic status rule, with the top factor's effect in its own world."""
    if not factors:
        return status_of(c0, factors)
    top = factors[0].candidate
    return Status.BLOCKED_EXPLAINED if top.restores_feasibility else Status.ROUTE_IMPROVABLE


# -- hedged sentences ----------------------------------------------------------------------


def likelihood_word(p_unfulfilled: float) -> str | None:
    """How sure the robot is that the state still needs changing (None: certain)."""
    if p_unfulfilled >= 1.0:
        return None
    if p_unfulfilled >= 0.9:
        return "almost certainly"
    if p_unfulfilled >= 0.6:
        return "probably"
    return "possibly"


def hedged(
    candidate: Candidate, goal_label: str, p_unfulfilled: float,
    vocab: Vocabulary | None = None,
) -> str:
    """"The door ahead is probably closed; please open it so …" — plain when certain."""
    word = likelihood_word(p_unfulfilled)
    if word is None:
        return verbalize.factor_sentence(candidate, goal_label, vocab=vocab)
    request = verbalize.suggestive(candidate, goal_label, vocab=vocab)
    purpose = request[request.index(" so ") + 1 : -1]  # "so I can continue to the bookshelf"
    # the words of the request (verbalize keeps them private; see docs/uncertainty.md)
    parts = verbalize._Parts(candidate, vocab)
    thing = parts.thing[0].upper() + parts.thing[1:]
    if parts.agentive:
        return f"{thing} is {word} {parts.state}; could they please {parts.verb} {purpose}?"
    return f"{thing} is {word} {parts.state}; please {parts.verb} it {purpose}."


__all__ = [
    "UncertainCandidate",
    "UncertainExplanation",
    "certain_states",
    "explain_uncertain",
    "hedged",
    "hoeffding_epsilon",
    "hoeffding_samples",
    "likelihood_word",
    "relevant",
    "uncertain_states",
    "utility_range",
    "world_scene",
]

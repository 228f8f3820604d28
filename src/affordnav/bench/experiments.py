"""The experiments, one seed at a time: the paper's main, clutter and noise, and ``varied``.

``run_seed`` does all the work for one seed and returns plain frozen values, so seeds can run
in any process in any order; ``collect`` puts the per-seed results back in seed order.
Every environment is reasoned about by the chosen pipeline (``fast`` in memory, or
``ontology`` through ``explain``) and, with ``use_oracle=True`` (the CLI's default; always
for ``varied``), judged also by the independent oracle (``bench.oracle``).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
import numpy.typing as npt

from affordnav.bench import joint_method, oracle
from affordnav.bench.frozen_init import fast_init
from affordnav.bench.methods import (
    BASELINE,
    ONTOLOGY,
    EvalMethod,
    ground_truth,
    reason_many,
    semantic_only,
)
from affordnav.bench.metrics import OracleOutcome, Outcome, oracle_outcome, outcome
from affordnav.bench.paper import (
    BenchEnv,
    add_clutter,
    clutter_pool,
    corrupt,
    make_environment,
)
from affordnav.bench.profiles import BenchProfile, get_profile
from affordnav.bench.records import Reasoning
from affordnav.bench.varied import MAX_SIZE, make_varied
from affordnav.knowledge.base import KnowledgeBase

#: the paper's experiments, in their order
PAPER_EXPERIMENTS = ("main", "clutter", "noise")
EXPERIMENTS = (*PAPER_EXPERIMENTS, "varied")
Pipeline = Literal["fast", "ontology"]
PIPELINES: tuple[Pipeline, ...] = ("fast", "ontology")
CLUTTER_LEVELS: tuple[int, ...] = (0, 2, 4, 6, 8)
MISS_RATES: tuple[float, ...] = (0.0, 0.1, 0.2, 0.3)
#: per environment, the method rows in the reference's order (baseline first)
METHODS = (BASELINE, ONTOLOGY)


@fast_init
@dataclass(frozen=True)
class Case:
    """One row of ``benchmark_cases.csv`` plus what the top factor was (our extra columns)."""

    seed: int
    base_cost: float
    base_feasible: int
    num_positive_candidates: int
    top_delta: float
    gt_size: int
    example_explanation: str
    top_object: str
    top_affordance: str
    top_hypothetical_cost: float


@fast_init
@dataclass(frozen=True)
class Level:
    """The outcomes of one seed at one clutter level or miss rate, in ``METHODS`` order."""

    level: float
    outcomes: tuple[Outcome, ...]
    #: the same predictions judged by the oracle (empty with ``oracle=False``)
    oracle: tuple[OracleOutcome, ...] = ()


@dataclass(frozen=True)
class VariedCase:
    """One varied map: its size and objects, C0, and what the oracle found."""

    seed: int
    size: int
    num_objects: int
    num_candidates: int
    base_cost: float
    best_single_cost: float
    best_pair_cost: float
    category: str  # feasible | single_restores | pair_restores | no_pair_restores
    top_object: str
    top_affordance: str
    top_hypothetical_cost: float
    example_explanation: str


@fast_init
@dataclass(frozen=True)
class SeedResult:
    """Everything one seed contributes; ``None`` for experiments not run."""

    seed: int
    case: Case | None
    main: tuple[Outcome, ...] | None
    clutter: tuple[Level, ...] | None
    noise: tuple[Level, ...] | None
    main_oracle: tuple[OracleOutcome, ...] | None = None
    varied_case: VariedCase | None = None
    varied: tuple[OracleOutcome, ...] | None = None


class _Seed:
    """One seed's reasoner: pipeline, memo of reasonings, oracle verdicts and joint proposals
    by environment (the environment objects themselves: each is built once per seed).

    :meth:`prepare` reasons about many environments at once (the fast pipeline plans them in
    one call of the planning engine), :meth:`prepare_truths` and :meth:`prepare_joint` batch
    the oracle and the joint proposals likewise; what is not prepared is computed on demand.
    """

    def __init__(self, profile: BenchProfile, method: EvalMethod, pipeline: Pipeline,
                 shacl: bool, use_oracle: bool) -> None:
        self.profile = profile
        self.method = method
        self.pipeline = pipeline
        self.shacl = shacl
        self.use_oracle = use_oracle
        self._reasoning: dict[int, tuple[BenchEnv, Reasoning]] = {}
        self._truth: dict[int, tuple[BenchEnv, oracle.OracleTruth]] = {}
        self._joint: dict[int, tuple[BenchEnv, tuple[tuple[str, str], ...]]] = {}
        #: the fast pipeline's cost map of every environment it reasoned about
        self._costs: dict[int, npt.NDArray[np.float64]] = {}
        self.predicted: dict[int, tuple[BenchEnv, tuple[tuple[tuple[str, str], ...], ...]]] = {}
        #: (prediction env, judged env) → outcomes: main, clutter level 0 and miss rate 0
        #: judge the same predictions on the same environment
        self._scored: dict[tuple[int, int], tuple[BenchEnv, BenchEnv, tuple[Outcome, ...]]] = {}
        self._judged: dict[tuple[int, int], tuple[BenchEnv, BenchEnv,
                                                  tuple[OracleOutcome, ...]]] = {}
        self._role_truth: dict[int, tuple[BenchEnv, set[tuple[str, str]]]] = {}

    def prepare(self, envs: Iterable[BenchEnv]) -> None:
        todo = list({id(e): e for e in envs if id(e) not in self._reasoning}.values())
        if not todo:
            return
        if self.pipeline == "ontology":
            from affordnav.bench.pipeline import reason_ontology

            done = [reason_ontology(e, self.profile, self.method, validate=self.shacl)
                    for e in todo]
        else:
            maps: list[npt.NDArray[np.float64]] = []
            done = reason_many(todo, self.profile, self.method, maps)
            for env, costs in zip(todo, maps, strict=True):
                self._costs[id(env)] = costs
        for env, r in zip(todo, done, strict=True):
            self._reasoning[id(env)] = (env, r)

    def reason(self, env: BenchEnv) -> Reasoning:
        hit = self._reasoning.get(id(env))
        if hit is None:
            self.prepare((env,))
            hit = self._reasoning[id(env)]
        return hit[1]

    def prepare_truths(self, envs: Iterable[BenchEnv]) -> None:
        todo = list({id(e): e for e in envs if id(e) not in self._truth}.values())
        if not todo:
            return
        for env, t in zip(todo, oracle.oracle_many(todo, self.profile), strict=True):
            self._truth[id(env)] = (env, t)

    def truth(self, env: BenchEnv) -> oracle.OracleTruth:
        hit = self._truth.get(id(env))
        if hit is None:
            self.prepare_truths((env,))
            hit = self._truth[id(env)]
        return hit[1]

    def prepare_joint(self, envs: Iterable[BenchEnv]) -> None:
        todo = list({id(e): e for e in envs if id(e) not in self._joint}.values())
        if not todo:
            return
        if self.pipeline == "ontology":
            from affordnav.bench.pipeline import joint_ontology

            done = [joint_ontology(e, self.profile, self.reason(e)) for e in todo]
        else:
            reasonings = [self.reason(e) for e in todo]
            done = joint_method.joint_proposals(todo, self.profile, reasonings,
                                                [self._costs[id(e)] for e in todo])
        for env, j in zip(todo, done, strict=True):
            self._joint[id(env)] = (env, j)

    def joint(self, env: BenchEnv) -> tuple[tuple[str, str], ...] | None:
        hit = self._joint.get(id(env))
        if hit is None:
            self.prepare_joint((env,))
            hit = self._joint[id(env)]
        return hit[1]

    def score(self, seed: int, env: BenchEnv, judge_env: BenchEnv) -> tuple[Outcome, ...]:
        """(baseline, ontology) outcomes of the predictions made on ``env``, scored by the
        role-based ground truth and the route effects of ``judge_env`` (once per pair)."""
        key = (id(env), id(judge_env))
        hit = self._scored.get(key)
        if hit is None or hit[0] is not env or hit[1] is not judge_env:
            pred = _predictions(self, env)
            r = self.reason(judge_env)
            truth = self.role_truth(judge_env)
            outs = tuple(outcome(seed, name, list(p), truth, r)
                         for name, p in zip(METHODS, pred, strict=True))
            hit = self._scored[key] = (env, judge_env, outs)
        return hit[2]

    def role_truth(self, env: BenchEnv) -> set[tuple[str, str]]:
        """``ground_truth`` of ``env``'s reasoning (once per environment; do not modify)."""
        hit = self._role_truth.get(id(env))
        if hit is None or hit[0] is not env:
            hit = self._role_truth[id(env)] = (env, ground_truth(self.reason(env)))
        return hit[1]

    def judge(self, seed: int, predicted: Sequence[tuple[tuple[str, str], ...]],
              env: BenchEnv, judge_env: BenchEnv, force: bool = False
              ) -> tuple[OracleOutcome, ...]:
        """Oracle outcomes of (baseline, ontology) predictions made on ``env`` (once per
        pair of environments)."""
        if not (self.use_oracle or force):
            return ()
        key = (id(env), id(judge_env))
        hit = self._judged.get(key)
        if hit is None or hit[0] is not env or hit[1] is not judge_env:
            hit = self._judged[key] = (env, judge_env,
                                       self._judge(seed, predicted, env, judge_env))
        return hit[2]

    def _judge(self, seed: int, predicted: Sequence[tuple[tuple[str, str], ...]],
               env: BenchEnv, judge_env: BenchEnv) -> tuple[OracleOutcome, ...]:
        truth = self.truth(judge_env)
        outs = []
        for name, pred in zip(METHODS, predicted, strict=True):
            joint: tuple[tuple[str, str], ...] | None = None
            cost = math.inf
            if truth.needs_pair:
                joint = tuple(pred[:2]) if name == BASELINE else self.joint(env)
                if joint:
                    cost = oracle.pair_cost(judge_env, self.profile, joint, truth)
            outs.append(oracle_outcome(seed, name, list(pred), truth, self.profile.lam,
                                       joint, cost))
        return tuple(outs)


def _predictions(run: _Seed, env: BenchEnv) -> tuple[tuple[tuple[str, str], ...], ...]:
    """(baseline, ontology-guided) predictions on ``env`` (once per environment)."""
    hit = run.predicted.get(id(env))
    if hit is None or hit[0] is not env:
        r = run.reason(env)
        hit = run.predicted[id(env)] = (
            env, (tuple(semantic_only(env, run.profile)), tuple(c.key for c in r.top())))
    return hit[1]


def _main(seed: int, run: _Seed, env: BenchEnv
          ) -> tuple[Case, tuple[Outcome, ...], tuple[OracleOutcome, ...]]:
    r = run.reason(env)
    top = r.top()
    truth = run.role_truth(env)
    case = Case(
        seed=seed,
        base_cost=r.base_cost,
        base_feasible=int(not math.isinf(r.base_cost)),
        num_positive_candidates=len(r.positive()),
        top_delta=top[0].utility if top else 0.0,
        gt_size=len(truth),
        example_explanation=r.sentence,
        top_object=top[0].object_id if top else "",
        top_affordance=top[0].affordance if top else "",
        top_hypothetical_cost=top[0].hypothetical_cost if top else math.inf,
    )
    pred = _predictions(run, env)
    return case, run.score(seed, env, env), run.judge(seed, pred, env, env)


def clutter_envs(base: BenchEnv, profile: BenchProfile) -> list[BenchEnv]:
    """The clutter experiment's environments, one per level (level 0 is ``base`` itself:
    ``add_clutter(base, 0) == base``)."""
    pool = clutter_pool(base)
    return [base if extra == 0 else add_clutter(base, extra, profile, pool)
            for extra in CLUTTER_LEVELS]


def noise_envs(clean: BenchEnv) -> list[BenchEnv]:
    """The noise experiment's corrupted copies, one per miss rate (rate 0 is ``clean``
    itself: ``corrupt(clean, 0.0) == clean``). A copy equal to the previous rate's is that
    copy (every rate draws the same numbers, so a low rate often drops what a higher one
    does, or nothing), so that it is reasoned about and judged once."""
    envs: list[BenchEnv] = []
    for rate in MISS_RATES:
        env = clean if rate == 0.0 else corrupt(clean, rate)
        envs.append(envs[-1] if envs and env == envs[-1] else env)
    return envs


def _clutter(seed: int, run: _Seed, envs: Sequence[BenchEnv]) -> tuple[Level, ...]:
    levels = []
    for extra, env in zip(CLUTTER_LEVELS, envs, strict=True):
        pred = _predictions(run, env)
        levels.append(Level(float(extra), run.score(seed, env, env),
                            run.judge(seed, pred, env, env)))
    return tuple(levels)


def _noise(seed: int, run: _Seed, clean: BenchEnv, envs: Sequence[BenchEnv]
           ) -> tuple[Level, ...]:
    """Predict on a corrupted copy; ground truth and route effects come from the clean one."""
    levels = []
    for rate, noisy in zip(MISS_RATES, envs, strict=True):
        pred = _predictions(run, noisy)
        levels.append(Level(rate, run.score(seed, noisy, clean),
                            run.judge(seed, pred, noisy, clean)))
    return tuple(levels)


def _category(truth: oracle.OracleTruth) -> str:
    if truth.feasible:
        return "feasible"
    if not truth.needs_pair:
        return "single_restores"
    return "pair_restores" if truth.pairs else "no_pair_restores"


def _varied(seed: int, run: _Seed, max_size: int
            ) -> tuple[VariedCase, tuple[OracleOutcome, ...]]:
    env = make_varied(seed, run.profile, max_size)
    r = run.reason(env)
    top = r.top()
    truth = run.truth(env)
    case = VariedCase(
        seed=seed,
        size=env.size,
        num_objects=len(env.objects),
        num_candidates=len(r.ranked),
        base_cost=r.base_cost,
        best_single_cost=truth.best_single_cost,
        best_pair_cost=truth.best_pair_cost,
        category=_category(truth),
        top_object=top[0].object_id if top else "",
        top_affordance=top[0].affordance if top else "",
        top_hypothetical_cost=top[0].hypothetical_cost if top else math.inf,
        example_explanation=r.sentence,
    )
    return case, run.judge(seed, _predictions(run, env), env, env, force=True)


def run_seed(
    seed: int,
    experiments: Sequence[str],
    profile_name: str,
    method: EvalMethod = "fast",
    *,
    pipeline: Pipeline = "fast",
    shacl: bool = True,
    use_oracle: bool = False,
    max_size: int = MAX_SIZE,
    kb: KnowledgeBase | None = None,
) -> SeedResult:
    """Run the named experiments on one seed (a picklable unit of work) with the knowledge
    base ``kb`` (default: the bundled one).

    ``shacl`` applies to the ontology pipeline only (SHACL validation inside ``explain``).
    """
    unknown = set(experiments) - set(EXPERIMENTS)
    if unknown:
        raise ValueError(f"unknown experiments: {sorted(unknown)}")
    if pipeline not in PIPELINES:
        raise ValueError(f"unknown pipeline {pipeline!r}; known: {', '.join(PIPELINES)}")
    run = _Seed(bound_profile(profile_name, kb), method, pipeline, shacl, use_oracle)
    paper = [e for e in PAPER_EXPERIMENTS if e in experiments]
    base = make_environment(seed, run.profile) if paper else None
    cluttered = clutter_envs(base, run.profile) if base and "clutter" in experiments else []
    noisy = noise_envs(base) if base and "noise" in experiments else []
    if base is not None:
        run.prepare([base, *cluttered, *noisy])
        if use_oracle:
            judged = [base, *cluttered]
            _prepare_judging(run, judged, [*((e, e) for e in judged), *((n, base) for n in noisy)])
    case, main, main_oracle = (_main(seed, run, base) if base and "main" in experiments
                               else (None, None, None))
    varied_case, varied = _varied(seed, run, max_size) if "varied" in experiments else (None, None)
    return SeedResult(
        seed=seed,
        case=case,
        main=main,
        clutter=_clutter(seed, run, cluttered) if cluttered else None,
        noise=_noise(seed, run, base, noisy) if base and noisy else None,
        main_oracle=main_oracle if use_oracle else None,
        varied_case=varied_case,
        varied=varied,
    )


def _prepare_judging(run: _Seed, judged: Sequence[BenchEnv],
                     predicted_on: Sequence[tuple[BenchEnv, BenchEnv]]) -> None:
    """The oracle's verdicts on ``judged`` in one batch, then the joint proposals of every
    (prediction env, judged env) whose judged env needs a pair, in one batch."""
    run.prepare_truths(judged)
    run.prepare_joint(env for env, judge in predicted_on if run.truth(judge).needs_pair)


_BOUND: dict[tuple[str, str | None], tuple[KnowledgeBase | None, BenchProfile]] = {}


def bound_profile(name: str, kb: KnowledgeBase | None) -> BenchProfile:
    """``get_profile(name, kb)``, bound once per process and knowledge base (so what the
    rules conclude per object pattern is asked once per run, not once per seed)."""
    key = (name, kb.digest if kb is not None else None)
    hit = _BOUND.get(key)
    if hit is None or hit[0] is not kb:
        hit = _BOUND[key] = (kb, get_profile(name, kb))
    return hit[1]


@dataclass(frozen=True)
class BenchResults:
    """All seeds' results in seed order, regrouped by experiment."""

    profile: str
    seeds: tuple[int, ...]
    experiments: tuple[str, ...]
    cases: tuple[Case, ...]
    main: tuple[Outcome, ...]
    #: level → outcomes of every seed (seed order, ``METHODS`` order within a seed)
    clutter: dict[float, tuple[Outcome, ...]]
    noise: dict[float, tuple[Outcome, ...]]
    main_oracle: tuple[OracleOutcome, ...] = ()
    clutter_oracle: dict[float, tuple[OracleOutcome, ...]] | None = None
    noise_oracle: dict[float, tuple[OracleOutcome, ...]] | None = None
    varied_cases: tuple[VariedCase, ...] = ()
    varied: tuple[OracleOutcome, ...] = ()
    pipeline: str = "fast"


def _by_level(levels: Iterable[tuple[Level, ...] | None]) -> dict[float, tuple[Outcome, ...]]:
    grouped: dict[float, list[Outcome]] = {}
    for per_seed in levels:
        for lv in per_seed or ():
            grouped.setdefault(lv.level, []).extend(lv.outcomes)
    return {k: tuple(v) for k, v in grouped.items()}


def _oracle_by_level(
    levels: Iterable[tuple[Level, ...] | None],
) -> dict[float, tuple[OracleOutcome, ...]]:
    grouped: dict[float, list[OracleOutcome]] = {}
    for per_seed in levels:
        for lv in per_seed or ():
            if lv.oracle:
                grouped.setdefault(lv.level, []).extend(lv.oracle)
    return {k: tuple(v) for k, v in grouped.items()}


def collect(
    results: Iterable[SeedResult],
    experiments: Sequence[str],
    profile_name: str,
    pipeline: str = "fast",
) -> BenchResults:
    """Sort per-seed results by seed and regroup them per experiment."""
    ordered = sorted(results, key=lambda r: r.seed)
    return BenchResults(
        profile=profile_name,
        seeds=tuple(r.seed for r in ordered),
        experiments=tuple(e for e in EXPERIMENTS if e in experiments),
        cases=tuple(r.case for r in ordered if r.case is not None),
        main=tuple(o for r in ordered for o in (r.main or ())),
        clutter=_by_level(r.clutter for r in ordered),
        noise=_by_level(r.noise for r in ordered),
        main_oracle=tuple(o for r in ordered for o in (r.main_oracle or ())),
        clutter_oracle=_oracle_by_level(r.clutter for r in ordered),
        noise_oracle=_oracle_by_level(r.noise for r in ordered),
        varied_cases=tuple(r.varied_case for r in ordered if r.varied_case is not None),
        varied=tuple(o for r in ordered for o in (r.varied or ())),
        pipeline=pipeline,
    )

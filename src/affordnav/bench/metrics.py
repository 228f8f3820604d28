"""Retrieval and route metrics of one method on one environment, and their means.

P@2 and R@2 follow the reference: P = |pred ∩ GT| / max(1, |pred|), R = |pred ∩ GT| / |GT|,
defined only where the ground truth is non-empty. Beyond the reference (the paper names
these but does not compute them): whether the top-1 / top-2 factor restores a route in an
infeasible environment, and the utility of the top factor.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence, Set
from dataclasses import dataclass

from affordnav.bench.frozen_init import fast_init
from affordnav.bench.oracle import OracleTruth
from affordnav.bench.records import Reasoning
from affordnav.explanation.ranking import utility


@fast_init
@dataclass(frozen=True)
class Outcome:
    """How one method did on one environment (at one clutter level or miss rate).

    ``precision``/``recall`` are ``None`` without ground truth. ``restores_top1/2`` are
    ``None`` when the base route is feasible (nothing to restore); otherwise True iff one of
    the first 1 / 2 predicted factors, applied alone, makes the goal reachable.
    ``top_utility`` is U of the first predicted factor (0 with no prediction).
    """

    seed: int
    method: str
    gt_size: int
    precision: float | None
    recall: float | None
    base_feasible: bool
    num_predicted: int
    top_utility: float
    restores_top1: bool | None
    restores_top2: bool | None


def precision_recall(
    predicted: Iterable[tuple[str, str]], truth: Set[tuple[str, str]]
) -> tuple[float, float]:
    """The reference's P@k and R@k of a prediction (``truth`` must be non-empty)."""
    pred = set(predicted)
    hits = len(pred & truth)
    return hits / max(1, len(pred)), hits / len(truth)


def outcome(
    seed: int,
    method: str,
    predicted: Sequence[tuple[str, str]],
    truth: set[tuple[str, str]],
    judge: Reasoning,
) -> Outcome:
    """Score ``predicted`` against ``truth``; route effects are read off ``judge``'s candidates.

    ``judge`` is the reasoning on the *true* environment, so a factor predicted from a
    corrupted ontology is judged by what it would really do.
    """
    p, r = precision_recall(predicted, truth) if truth else (None, None)
    feasible = not math.isinf(judge.base_cost)
    found = [judge.by_key().get(k) for k in predicted]  # None: not a candidate there
    top = found[0] if found else None
    restores = None if feasible else [c is not None and math.isfinite(c.hypothetical_cost)
                                      for c in found]
    return Outcome(
        seed, method, len(truth), p, r, feasible, len(predicted),
        top.utility if top is not None else 0.0,
        None if restores is None else any(restores[:1]),
        None if restores is None else any(restores[:2]),
    )


def mean(values: Iterable[float]) -> float:
    """Arithmetic mean, correctly rounded (``math.fsum``); NaN for no values."""
    vals = list(values)
    return math.fsum(vals) / len(vals) if vals else math.nan


@dataclass(frozen=True)
class MethodSummary:
    """Means of one method's outcomes over a set of environments."""

    method: str
    num_envs: int
    num_with_gt: int
    precision_at_2: float
    recall_at_2: float
    num_infeasible: int
    recovery_top1: float
    recovery_top2: float
    mean_top_utility: float
    mean_top_gain_feasible: float


def summarize(method: str, outcomes: Sequence[Outcome]) -> MethodSummary:
    """Aggregate ``outcomes`` (all of one method): P/R over GT envs, recovery over infeasible."""
    scored = [o for o in outcomes if o.precision is not None]
    infeasible = [o for o in outcomes if not o.base_feasible]
    feasible = [o for o in outcomes if o.base_feasible]
    return MethodSummary(
        method=method,
        num_envs=len(outcomes),
        num_with_gt=len(scored),
        precision_at_2=mean(o.precision for o in scored if o.precision is not None),
        recall_at_2=mean(o.recall for o in scored if o.recall is not None),
        num_infeasible=len(infeasible),
        recovery_top1=mean(float(bool(o.restores_top1)) for o in infeasible),
        recovery_top2=mean(float(bool(o.restores_top2)) for o in infeasible),
        mean_top_utility=mean(o.top_utility for o in outcomes),
        mean_top_gain_feasible=mean(o.top_utility for o in feasible),
    )


# -- against the independent oracle (``bench.oracle``) ----------------------------------------


@fast_init
@dataclass(frozen=True)
class OracleOutcome:
    """How one method did on one environment, judged by the oracle's replanning.

    ``precision``/``recall`` against the oracle's single-change GT (``None`` where it is
    empty); ``top_utility`` is U of the first predicted factor *as the oracle replans it*;
    ``best_utility`` the best U any single change reaches. ``joint_*`` are ``None`` unless
    the environment needs a pair (no route, no single change restores one); then
    ``joint_hit`` says whether the method's pair is one of the oracle's best pairs and
    ``joint_restores`` whether it restores a route at all (both ``None`` if the method has
    no joint explainer; an empty proposal counts as a miss).
    """

    seed: int
    method: str
    gt_size: int
    precision: float | None
    recall: float | None
    base_feasible: bool
    num_predicted: int
    top_utility: float
    best_utility: float
    top1_optimal: bool | None
    restores_top1: bool | None
    restores_top2: bool | None
    oracle_positive: int
    needs_pair: bool
    pair_gt_size: int
    joint_size: int | None
    joint_hit: bool | None
    joint_restores: bool | None


def oracle_outcome(
    seed: int,
    method: str,
    predicted: Sequence[tuple[str, str]],
    truth: OracleTruth,
    lam: float,
    joint: Sequence[tuple[str, str]] | None = None,
    joint_cost: float = math.inf,
) -> OracleOutcome:
    """Score ``predicted`` and the pair ``joint`` (route cost ``joint_cost``) by ``truth``."""
    gt = truth.singles
    p, r = precision_recall(predicted, gt) if gt else (None, None)
    base = truth.base_cost
    cost_of = truth.single_costs.get  # OracleTruth.cost_of
    costs = [cost_of(k, base) for k in predicted]
    feasible = math.isfinite(base)  # OracleTruth.feasible
    needs = not feasible and math.isinf(truth.best_single_cost)  # OracleTruth.needs_pair
    has_joint = needs and joint is not None
    return OracleOutcome(
        seed, method, len(gt), p, r, feasible, len(predicted),
        utility(base, costs[0], lam) if costs else 0.0,
        utility(base, truth.best_single_cost, lam),
        (bool(predicted) and predicted[0] in gt) if gt else None,
        None if feasible else any(math.isfinite(c) for c in costs[:1]),
        None if feasible else any(math.isfinite(c) for c in costs[:2]),
        truth.positive_count, needs, len(truth.pairs),
        (len(joint) if joint is not None else None) if needs else None,
        (frozenset(joint or ()) in truth.pairs) if has_joint and truth.pairs else None,
        math.isfinite(joint_cost) if has_joint else None,
    )


@dataclass(frozen=True)
class OracleSummary:
    """Means of one method's oracle outcomes over a set of environments."""

    method: str
    num_envs: int
    num_with_gt: int
    precision_at_2: float
    recall_at_2: float
    top1_optimal: float
    num_infeasible: int
    recovery_top1: float
    recovery_top2: float
    mean_top_utility: float
    mean_best_utility: float
    mean_oracle_positive: float
    num_need_pair: int
    num_pair_restorable: int
    joint_proposed: int
    joint_hit_rate: float
    joint_restore_rate: float


def summarize_oracle(method: str, outcomes: Sequence[OracleOutcome]) -> OracleSummary:
    """Aggregate: P/R over envs with oracle GT, recovery over infeasible, joint over pair envs.

    ``joint_hit_rate`` is over the envs where some pair restores a route; ``joint_restore_rate``
    over the envs that need a pair (a restoring pair may not exist).
    """
    scored = [o for o in outcomes if o.precision is not None]
    infeasible = [o for o in outcomes if not o.base_feasible]
    need = [o for o in outcomes if o.needs_pair]
    restorable = [o for o in need if o.pair_gt_size > 0]
    return OracleSummary(
        method=method,
        num_envs=len(outcomes),
        num_with_gt=len(scored),
        precision_at_2=mean(o.precision for o in scored if o.precision is not None),
        recall_at_2=mean(o.recall for o in scored if o.recall is not None),
        top1_optimal=mean(float(bool(o.top1_optimal)) for o in scored),
        num_infeasible=len(infeasible),
        recovery_top1=mean(float(bool(o.restores_top1)) for o in infeasible),
        recovery_top2=mean(float(bool(o.restores_top2)) for o in infeasible),
        mean_top_utility=mean(o.top_utility for o in outcomes),
        mean_best_utility=mean(o.best_utility for o in outcomes),
        mean_oracle_positive=mean(float(o.oracle_positive) for o in outcomes),
        num_need_pair=len(need),
        num_pair_restorable=len(restorable),
        joint_proposed=sum(1 for o in need if o.joint_restores is not None),
        joint_hit_rate=mean(float(bool(o.joint_hit)) for o in restorable),
        joint_restore_rate=mean(float(bool(o.joint_restores)) for o in need),
    )

"""Utility of a hypothetical intervention and the order in which candidates are reported.

The default order is the paper's (utility U first). ``rank_by`` adds effort-aware orders
(docs/effort.md): ``effort`` ranks by U − β·effort, ``lexicographic`` by the kind of effect,
then effort. Efforts are TBox data (``Vocabulary.effort``).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Literal, Protocol, TypeVar

from affordnav import arguments
from affordnav.scene.ids import natural_key

DEFAULT_LAMBDA = 1000.0


def check_lambda(lam: float) -> float:
    """Λ (the parameter ``lam``) must be a finite number > 0: NaN, ±∞ or Λ ≤ 0 would rank a
    restoring change below one that does nothing (and ∞ is no JSON number)."""
    return arguments.number("lam", lam, 0.0, low_open=True)


def utility(baseline_cost: float, hypothetical_cost: float, lam: float = DEFAULT_LAMBDA) -> float:
    """The paper's U: Λ if the change restores a route, the cost saved if both finite, else 0."""
    if math.isinf(baseline_cost):
        return lam if not math.isinf(hypothetical_cost) else 0.0
    if math.isinf(hypothetical_cost):
        return 0.0
    return max(0.0, baseline_cost - hypothetical_cost)


class Scored(Protocol):
    """What the ranking needs to know of one evaluated candidate h(x, a)."""

    @property
    def object_id(self) -> str: ...
    @property
    def affordance(self) -> str: ...
    @property
    def hypothetical_cost(self) -> float: ...
    @property
    def utility(self) -> float: ...
    @property
    def effort(self) -> float: ...


S = TypeVar("S", bound=Scored)


def ranking_key(c: Scored) -> tuple[object, ...]:
    """U descending, then lower hypothetical cost, lower effort, object id (natural), affordance.

    The raw id follows its natural key so that ids the natural order ties (``chair_2`` and
    ``chair_02``) still get one fixed order: the ranking is total.
    """
    return (
        -c.utility, c.hypothetical_cost, c.effort, natural_key(c.object_id), c.object_id,
        c.affordance,
    )


def rank(candidates: Iterable[S]) -> list[S]:
    """All candidates in report order (a total, deterministic order)."""
    return sorted(candidates, key=ranking_key)


def top_factors(ranked: Sequence[S], k: int) -> list[S]:
    """The first ``k`` candidates with positive utility: a zero-utility change explains nothing."""
    return [c for c in ranked if c.utility > 0][:k]


# -- effort-aware ranking ------------------------------------------------------------------

Mode = Literal["utility", "effort", "lexicographic"]
MODES: tuple[Mode, ...] = ("utility", "effort", "lexicographic")
DEFAULT_BETA = 1.0


def effort_score(c: Scored, beta: float = DEFAULT_BETA) -> float:
    """The effort-aware score U − β·effort: what the change is worth, less what it costs people."""
    return c.utility - beta * c.effort


class Costed(Scored, Protocol):
    """A scored candidate that also knows C0 (to tell a restoring change from a shortening one)."""

    @property
    def baseline_cost(self) -> float: ...


C = TypeVar("C", bound=Costed)


def effect_class(c: Costed) -> int:
    """2 if the change restores a route (C0 = ∞, U > 0), 1 if it shortens it (U > 0), else 0."""
    if c.utility <= 0:
        return 0
    return 2 if math.isinf(c.baseline_cost) else 1


def mode_key(c: Costed, mode: Mode = "utility", beta: float = DEFAULT_BETA) -> tuple[object, ...]:
    """The sort key of ``mode``; every mode ends in the default key, so each order is total.

    - ``utility``: the paper's order (:func:`ranking_key`).
    - ``effort``: score U − β·effort descending, then the default key.
    - ``lexicographic``: the kind of effect first (restores > shortens > nothing), then the
      lower effort, then the default key: the least demanding change that helps as much in kind.
    """
    if mode == "utility":
        return ranking_key(c)
    if mode == "effort":
        return (-effort_score(c, beta), *ranking_key(c))
    if mode == "lexicographic":
        return (-effect_class(c), c.effort, *ranking_key(c))
    raise ValueError(f"ranking mode must be one of {', '.join(MODES)}, not {mode!r}")


def rank_by(candidates: Iterable[C], mode: Mode = "utility", beta: float = DEFAULT_BETA) -> list[C]:
    """All candidates in the report order of ``mode`` (``rank`` is ``mode="utility"``)."""
    check_mode(mode, beta)
    return sorted(candidates, key=lambda c: mode_key(c, mode, beta))


def check_mode(mode: str, beta: float) -> None:
    """Refuse an unknown mode (the parameter ``ranking``) and a negative or non-finite β."""
    arguments.choice("ranking", mode, MODES)
    arguments.number("beta", beta, 0.0)

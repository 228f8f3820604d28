"""What the compared methods return: evaluated candidates and a ranked reasoning per environment."""

from __future__ import annotations

from dataclasses import dataclass

from affordnav.bench.frozen_init import fast_init
from affordnav.scene.model import Cell

#: the reference reports the first two ranked candidates (then keeps those with U > 0)
TOP_K = 2


@fast_init
@dataclass(frozen=True)
class Candidate:
    """One evaluated intervention h(x, a) (or one baseline pick, with ``utility`` unknown = 0)."""

    object_id: str
    type_name: str
    cell: Cell
    affordance: str
    role: str
    relation: str
    hypothetical_cost: float
    utility: float
    effort: float = 0.0

    @property
    def key(self) -> tuple[str, str]:
        """The (object, affordance) pair that metrics compare."""
        return (self.object_id, self.affordance)


@fast_init
@dataclass(frozen=True)
class Reasoning:
    """Baseline cost C0 and every candidate in report order."""

    base_cost: float
    ranked: tuple[Candidate, ...]
    #: the example sentence of the top factor ("" without one)
    sentence: str = ""

    def top(self, k: int = TOP_K) -> list[Candidate]:
        """The reference's prediction: the first ``k`` ranked, then only those with U > 0."""
        return [c for c in self.ranked[:k] if c.utility > 0]

    def positive(self) -> list[Candidate]:
        """Every candidate with U > 0."""
        return [c for c in self.ranked if c.utility > 0]

    def by_key(self) -> dict[tuple[str, str], Candidate]:
        """Candidates indexed by (object, affordance) (built once; do not modify)."""
        table = self.__dict__.get("_by_key")
        if table is None:
            table = {(c.object_id, c.affordance): c for c in self.ranked}
            object.__setattr__(self, "_by_key", table)
        return table

"""Which pairs of single interventions a joint search looks at: index pairs, sparsely.

Both the joint method and the oracle consider, of a seed's single interventions listed object
by object, the pairs on one object and the pairs of two interventions that each do something
(open a cell, change the map). Enumerating every pair and filtering was most of their cost on
the paper's maps; this builds just the wanted ones.
"""

from __future__ import annotations

import itertools
from collections.abc import Hashable, Iterable, Sequence

__all__ = ["own_or_both"]


def own_or_both(owners: Sequence[Hashable], chosen: Iterable[int]) -> list[tuple[int, int]]:
    """The index pairs ``(x, y)``, ``x < y``, in ``itertools.combinations`` order, whose two
    items share an owner or are both ``chosen``. Items of one owner must be consecutive."""
    pairs = set(itertools.combinations(sorted(chosen), 2))
    first, n = 0, len(owners)
    for x in range(1, n + 1):
        if x == n or owners[x] != owners[first]:
            pairs.update(itertools.combinations(range(first, x), 2))
            first = x
    return sorted(pairs)

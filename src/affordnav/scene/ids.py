"""The order in which object ids are listed: ``chair_2`` before ``chair_10``.

Every report, ranking tie and joint set of changes lists objects in this order, so that the
same scene always reads the same way whatever order its file lists the objects in.
"""

from __future__ import annotations

import re

__all__ = ["natural_key"]

_DIGITS = re.compile(r"(\d+)")


def natural_key(text: str) -> tuple[tuple[int, int | str, str], ...]:
    """Sort key putting ``chair_2`` before ``chair_10``.

    A run of digits compares by its value, taken as (number of significant digits, digits)
    rather than by ``int()``: the same order, without Python's int-string limit (an id may
    hold 5 000 digits).
    """
    key: list[tuple[int, int | str, str]] = []
    for part in _DIGITS.split(text):
        if not part:
            continue
        if part.isdigit():
            digits = part.lstrip("0") or "0"
            key.append((0, len(digits), digits))
        else:
            key.append((1, part, ""))
    return tuple(key)

"""Aligned text tables (``affordnav info``, ``affordnav query --format table``).

Each column is padded to its widest value, but to at most :data:`MAX_WIDTH` characters
(the last column pads nothing but the rule under the header). A longer value (a map's
``an:occupancyRows`` literal, an object of 64 000 cells, a very long id) is printed whole
and only its own row loses the alignment. Padding every row to the widest value made the
text grow as rows × widest value: a ``query`` answer of 27 000 rows beside one literal of
38 000 characters was a gigabyte.
"""

from __future__ import annotations

from collections.abc import Sequence

#: columns are padded to at most this many characters
MAX_WIDTH = 200


def widths(header: Sequence[str], rows: Sequence[Sequence[str]]) -> list[int]:
    """Each column's padded width: its widest value, at most :data:`MAX_WIDTH` but for the
    last column (it pads no row, trailing blanks being stripped; only the rule is as wide)."""
    out = [len(h) for h in header]
    for row in rows:
        for i, value in enumerate(row):
            if len(value) > out[i]:
                out[i] = len(value)
    return [min(w, MAX_WIDTH) for w in out[:-1]] + out[-1:]


def aligned(header: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    """The header, a rule of dashes and one line per row, columns two spaces apart, trailing
    blanks stripped from the header and the rows (the rule keeps its full width)."""
    w = widths(header, rows)
    fmt = "  ".join(f"{{:<{n}}}" for n in w)
    lines = [fmt.format(*header).rstrip(), fmt.format(*("-" * n for n in w))]
    lines += [fmt.format(*row).rstrip() for row in rows]
    return lines


__all__ = ["MAX_WIDTH", "aligned", "widths"]

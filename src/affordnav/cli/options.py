"""Range checks of command-line values: a value out of range is a one-line usage error.

argparse converts the text (``type=int``, ``type=float``); the ranges are checked here so that
the message is the house's one line — ``affordnav: --seed: must lie in
0..9223372036854775807, got -1`` — with exit code 2, rather than argparse's usage block.
``explain``'s, ``render``'s and ``bench``'s numeric options go through these; ``query``'s
limits, the ``--rosbag`` options and ``store serve``'s ``--port``/``--timeout`` are checked
where they are used, with the same kind of one-line UsageError. The ranges themselves are
documented in docs/cli.md.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable

from affordnav.errors import UsageError

#: ``--top`` of ``explain`` and ``render``: each reported factor costs one more route search
MAX_TOP = 100


def integer_in(option: str, value: int, low: int, high: int | None = None) -> int:
    """``value`` if ``low <= value <= high`` (no upper end if ``high`` is None)."""
    if value < low or (high is not None and value > high):
        raise UsageError(option, f"must {_range(low, high)}, got {_show(value)}")
    return value


def number_in(
    option: str,
    value: float,
    low: float,
    high: float = math.inf,
    *,
    low_open: bool = False,
) -> float:
    """``value`` if it is a finite number in ``[low, high]`` (``(low, high]`` if
    ``low_open``); NaN and infinities are refused."""
    finite = math.isfinite(value)
    too_low = value <= low if low_open else value < low
    if not finite or too_low or value > high:
        left = "(" if low_open else "["
        right = f"{high:g}]" if math.isfinite(high) else "inf)"
        raise UsageError(option, f"must be a finite number in {left}{low:g}, {right}, got "
                                 f"{value!r}")
    return value


def at_least(option: str, low: int, high: int | None = None) -> Callable[[str], int]:
    """An argparse ``type`` for an integer of at least ``low`` (and at most ``high``) whose
    range error is a one-line UsageError (raised when the value is converted, before
    anything runs)."""

    def convert(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"not an integer: {text[:40]!r}") from None
        return integer_in(option, value, low, high)

    return convert


def _range(low: int, high: int | None) -> str:
    if high is None:
        return f"be at least {low}"
    return f"lie in {low}..{high}"


def _show(value: int) -> str:
    text = str(value)
    return text if len(text) <= 24 else f"an integer of {len(text)} digits"

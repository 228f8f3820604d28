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

from affordnav import arguments
from affordnav.errors import ArgumentError, UsageError

#: ``--top`` of ``explain`` and ``render``: each reported factor costs one more route search
MAX_TOP = 100


def integer_in(option: str, value: int, low: int, high: int | None = None) -> int:
    """``value`` if ``low <= value <= high`` (no upper end if ``high`` is None)."""
    try:
        return arguments.integer(option, value, low, high)
    except ArgumentError as exc:  # the API's words, as a usage error of the option
        raise UsageError(option, exc.reason) from None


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
    try:
        return arguments.number(option, value, low, high, low_open=low_open)
    except ArgumentError as exc:
        raise UsageError(option, exc.reason) from None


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

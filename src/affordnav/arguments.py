"""Checks of the Python API's arguments: a value a call cannot use is one
:class:`~affordnav.errors.ArgumentError` naming the parameter and the reason
(``top_k: must be at least 1, got 0``), raised before any work starts, never a ``TypeError``
from deep inside. The command line's range checks (``cli/options.py``) use the same words.
"""

from __future__ import annotations

import math
import numbers
import os
from collections.abc import Sequence
from pathlib import Path
from typing import TypeVar

from affordnav.errors import ArgumentError

T = TypeVar("T")


def shown(value: object) -> str:
    """``value`` as a message quotes it: its repr (cut at 40 characters) and, unless it is a
    plain number, its type; an object of a longer repr (a Scene) by its type alone."""
    text = repr(value)
    if isinstance(value, int | float) and not isinstance(value, bool) and len(text) <= 40:
        return text
    if len(text) > 40:
        if not isinstance(value, str | bytes):
            return a_or_an(type(value).__name__)
        text = f"{text[:37]}..."
    return f"{text} ({type(value).__name__})"


def a_or_an(noun: str) -> str:
    """``noun`` with its indefinite article: ``a Scene``, ``an Explanation``."""
    return f"{'an' if noun[:1].lower() in 'aeiou' else 'a'} {noun}"


def _digits(value: int) -> str:
    text = str(value)
    return text if len(text) <= 24 else f"an integer of {len(text)} digits"


def integer(name: str, value: object, low: int, high: int | None = None) -> int:
    """``value`` as an int in ``low..high`` (no upper end if ``high`` is None). A bool or a
    float is refused even when integral, as the JSON reader refuses ``3.0``; numpy integers
    are ints."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ArgumentError(name, f"expected an integer, got {shown(value)}")
    number = int(value)
    if number < low or (high is not None and number > high):
        bounds = f"be at least {low}" if high is None else f"lie in {low}..{high}"
        raise ArgumentError(name, f"must {bounds}, got {_digits(number)}")
    return number


def number(
    name: str,
    value: object,
    low: float,
    high: float = math.inf,
    *,
    low_open: bool = False,
    high_open: bool = False,
) -> float:
    """``value`` as a finite float in ``[low, high]`` (an open end where asked); NaN, the
    infinities, bools and non-numbers are refused."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ArgumentError(name, f"expected a number, got {shown(value)}")
    x = float(value)
    too_low = x <= low if low_open else x < low
    too_high = x >= high if high_open else x > high
    if not math.isfinite(x) or too_low or too_high:
        left = "(" if low_open else "["
        right = f"{high:g}{')' if high_open else ']'}" if math.isfinite(high) else "inf)"
        raise ArgumentError(name, f"must be a finite number in {left}{low:g}, {right}, got {x!r}")
    return x


def choice(name: str, value: T, choices: Sequence[T]) -> T:
    """``value`` if it is one of ``choices`` (``connectivity: must be 4 or 8, got 6``)."""
    if isinstance(value, bool) or value not in choices:
        names = [repr(c) if isinstance(c, str) else str(c) for c in choices]
        listed = " or ".join(names) if len(names) <= 2 else ", ".join(names[:-1]) + \
            f" or {names[-1]}"
        raise ArgumentError(name, f"must be {listed}, got {shown(value)}")
    return value


def is_path(value: object) -> bool:
    """Whether ``value`` is a ``str`` or an ``os.PathLike`` of one (not bytes)."""
    return isinstance(value, str) or (isinstance(value, os.PathLike)
                                      and isinstance(os.fspath(value), str))


def path(name: str, value: object, what: str = "the path of a scene file", hint: str = "") -> Path:
    """``value`` (a ``str`` or an ``os.PathLike`` of one) as a Path, else an ArgumentError
    saying it should be ``what`` (and ``hint``); an empty string would name the current
    directory and is refused."""
    if not is_path(value):
        raise ArgumentError(name, f"expected {what} (str or pathlib.Path), got "
                                  f"{shown(value)}{hint}")
    if value == "":
        raise ArgumentError(name, "is an empty path; name a file")
    return Path(value)  # type: ignore[arg-type]  # is_path checked it


def instance(name: str, value: object, kind: type[T], expected: str) -> T:
    """``value`` if it is a ``kind``, else an ArgumentError saying it should be ``expected``."""
    if not isinstance(value, kind):
        raise ArgumentError(name, f"expected {expected}, got {shown(value)}")
    return value


__all__ = ["a_or_an", "choice", "instance", "integer", "is_path", "number", "path", "shown"]

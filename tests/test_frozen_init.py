"""``bench.frozen_init.fast_init``: the same instances as the dataclass's own ``__init__``."""

from __future__ import annotations

import copy
import dataclasses
from dataclasses import InitVar, dataclass, field

import pytest
from hypothesis import given
from hypothesis import strategies as st

from affordnav.bench.frozen_init import fast_init


def _pair() -> tuple[type, type]:
    """Two copies of one frozen dataclass, the second with ``fast_init``."""

    def make() -> type:
        @dataclass(frozen=True)
        class Rec:
            a: int
            b: str
            c: float = 1.5
            d: tuple[int, ...] = ()
            n: int = field(default=0, init=False, compare=False)
            m: int = field(init=False, compare=False, repr=False)

            def __post_init__(self) -> None:
                object.__setattr__(self, "m", self.a * 2)
                object.__setattr__(self, "n", len(self.b))

        return Rec

    return make(), fast_init(make())


PLAIN, FAST = _pair()


@given(a=st.integers(), b=st.text(max_size=5), c=st.floats(allow_nan=False),
       d=st.lists(st.integers(), max_size=3).map(tuple), keywords=st.booleans(),
       defaults=st.booleans())
def test_fast_init_makes_what_the_dataclass_makes(
    a: int, b: str, c: float, d: tuple[int, ...], keywords: bool, defaults: bool
) -> None:
    plain, fast = PLAIN, FAST
    if defaults:
        args: tuple[object, ...] = (a, b)
        kwargs: dict[str, object] = {}
    elif keywords:
        args, kwargs = (), {"d": d, "b": b, "a": a, "c": c}
    else:
        args, kwargs = (a, b, c, d), {}
    want, got = plain(*args, **kwargs), fast(*args, **kwargs)
    assert vars(got) == vars(want)
    assert repr(got).split("(", 1)[1] == repr(want).split("(", 1)[1]
    other = fast(*args, **kwargs)
    assert got == other and hash(got) == hash(other)
    assert copy.deepcopy(got) == got and vars(copy.deepcopy(got)) == vars(got)
    assert dataclasses.replace(got, a=a + 1).m == 2 * (a + 1)
    with pytest.raises(dataclasses.FrozenInstanceError):
        got.a = 1


def test_fast_init_rejects_what_it_cannot_copy() -> None:
    @dataclass(frozen=True)
    class Factory:
        xs: list[int] = field(default_factory=list)

    @dataclass(frozen=True, kw_only=True)
    class KeywordOnly:
        x: int

    @dataclass(frozen=True)
    class WithInitVar:
        x: int
        scale: InitVar[int] = 1

    @dataclass(frozen=True, slots=True)
    class Slotted:
        x: int

    class Plain:
        pass

    for cls in (Factory, KeywordOnly, WithInitVar, Slotted, Plain):
        with pytest.raises(TypeError):
            fast_init(cls)

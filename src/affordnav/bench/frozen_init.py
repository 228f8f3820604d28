"""A faster ``__init__`` for the benchmark's frozen dataclasses (the records made per candidate).

A frozen dataclass's generated ``__init__`` sets each field through ``object.__setattr__``,
≈ 0.4 µs a field: a 9-field ``Candidate`` costs ≈ 4 µs to make, and a 1000-seed paper run
makes ≈ 90 000 of them (plus 30 000 outcomes, 28 000 objects). :func:`fast_init` replaces it
by one that fills the instance's ``__dict__`` in one step (what ``object.__setattr__`` would
have stored; the class stays frozen afterwards). Same signature, same defaults, same
``__post_init__`` call; the instances are indistinguishable (equality, hash, repr, pickling).
"""

from __future__ import annotations

import dataclasses
import inspect
from typing import Any, TypeVar

T = TypeVar("T")


def fast_init(cls: type[T]) -> type[T]:
    """Give the frozen dataclass ``cls`` a faster ``__init__`` (see the module docstring).

    Only plain dataclasses qualify: no ``__slots__``, no ``InitVar``, no ``default_factory``
    on an ``__init__`` argument; anything else is refused (``TypeError``) at import time.
    """
    if not dataclasses.is_dataclass(cls) or "__slots__" in cls.__dict__:
        raise TypeError(f"{cls.__name__}: fast_init takes a dataclass without __slots__")
    params: list[str] = []
    stores: list[str] = []
    namespace: dict[str, Any] = {}
    for f in dataclasses.fields(cls):
        if f.default_factory is not dataclasses.MISSING:
            if f.init:
                raise TypeError(f"{cls.__name__}.{f.name}: default_factory is not supported")
            namespace[f"_factory_{f.name}"] = f.default_factory
            stores.append(f"{f.name!r}: _factory_{f.name}()")
            continue
        if not f.init:
            if f.default is not dataclasses.MISSING:
                namespace[f"_default_{f.name}"] = f.default
                stores.append(f"{f.name!r}: _default_{f.name}")
            continue
        if f.default is dataclasses.MISSING:
            params.append(f.name)
        else:
            namespace[f"_default_{f.name}"] = f.default
            params.append(f"{f.name}=_default_{f.name}")
        stores.append(f"{f.name!r}: {f.name}")
    expected = [(p.name, p.kind) for p in inspect.signature(cls.__init__).parameters.values()]
    names = [p.split("=")[0] for p in params]
    if expected[1:] != [(n, inspect.Parameter.POSITIONAL_OR_KEYWORD) for n in names]:
        raise TypeError(f"{cls.__name__}: fast_init takes plain fields only (no InitVar, "
                        "no keyword-only field)")
    post = "\n    self.__post_init__()" if hasattr(cls, "__post_init__") else ""
    source = (f"def __init__(self, {', '.join(params)}):\n"
              f"    self.__dict__.update({{{', '.join(stores)}}}){post}\n")
    exec(source, namespace)  # the dataclass module makes its __init__ the same way
    init = namespace["__init__"]
    init.__qualname__ = f"{cls.__qualname__}.__init__"
    init.__doc__ = cls.__init__.__doc__
    init.__annotations__ = dict(cls.__init__.__annotations__)
    cls.__init__ = init  # type: ignore[method-assign]
    return cls

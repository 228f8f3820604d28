"""The Python API's entry points refuse a bad argument with one ArgumentError naming the
parameter and the reason, before any work: not a TypeError from deep inside (``top_k="2"``),
not a silently accepted value (``max_changes=2.5``), not a check left to the end of the run
(``method="bad"`` after SHACL, rules and planning, and not at all without candidates)."""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

import affordnav
from affordnav.errors import AffordnavError, ArgumentError, UsageError
from affordnav.explanation.joint import explain_joint
from affordnav.explanation.stream import Explainer
from affordnav.explanation.uncertainty import explain_uncertain

ROOT = Path(__file__).resolve().parent.parent
SCENE = affordnav.load_scene(ROOT / "examples" / "library" / "scene_t000.owl")
CLEAR = SCENE.with_state("cabinet_1", "openable", True).with_state("chair_1", "movable", True) \
    .with_state("cart_1", "movable", True).with_state("cabinet_1", "movable", True)

ENTRY: dict[str, Callable[..., Any]] = {
    "explain": affordnav.explain,
    "explain_joint": explain_joint,
    "explain_uncertain": explain_uncertain,
    "Explainer": Explainer,
}

#: (entry points, keyword, value, message); every entry point shares the first block
CASES: list[tuple[tuple[str, ...], str, object, str]] = [
    *[(tuple(e for e in ENTRY if e != "explain_joint"), kw, value, message)
      for kw, value, message in [
          ("top_k", 0, "top_k: must be at least 1, got 0"),
          ("top_k", -1, "top_k: must be at least 1, got -1"),
          ("top_k", "2", "top_k: expected an integer, got '2' (str)"),
          ("top_k", 1.5, "top_k: expected an integer, got 1.5"),
          ("top_k", None, "top_k: expected an integer, got None (NoneType)"),
          ("lam", math.nan, "lam: must be a finite number in (0, inf), got nan"),
          ("lam", -1, "lam: must be a finite number in (0, inf), got -1.0"),
          ("lam", "1", "lam: expected a number, got '1' (str)"),
          ("beta", math.nan, "beta: must be a finite number in [0, inf), got nan"),
          ("beta", "x", "beta: expected a number, got 'x' (str)"),
          ("ranking", "bad", "ranking: must be 'utility', 'effort' or 'lexicographic', "
                             "got 'bad' (str)"),
      ]],
    *[(tuple(ENTRY), kw, value, message) for kw, value, message in [
        ("connectivity", 6, "connectivity: must be 4 or 8, got 6"),
        ("connectivity", "4", "connectivity: must be 4 or 8, got '4' (str)"),
    ]],
    (("explain",), "method", "bad", "method: must be 'fast' or 'brute', got 'bad' (str)"),
    (("explain", "explain_joint"), "reasoner", "hermit",
     "reasoner: must be 'native' or 'pellet', got 'hermit' (str)"),
    (("explain_joint",), "max_changes", 0, "max_changes: must be at least 1, got 0"),
    (("explain_joint",), "max_changes", "2", "max_changes: expected an integer, got '2' (str)"),
    (("explain_joint",), "max_changes", 2.5, "max_changes: expected an integer, got 2.5"),
    (("explain_joint",), "method", "bad",
     "method: must be 'auto', 'layered' or 'exhaustive', got 'bad' (str)"),
    (("explain_uncertain",), "exact_limit", -1, "exact_limit: must lie in 0..16, got -1"),
    (("explain_uncertain",), "samples", 0, "samples: must lie in 1..100000, got 0"),
    (("explain_uncertain",), "seed", -1, "seed: must be at least 0, got -1"),
    (("explain_uncertain",), "seed", "x", "seed: expected an integer, got 'x' (str)"),
    (("explain_uncertain",), "epsilon", 0.0, "epsilon: must be a finite number in (0, 1), "
                                             "got 0.0"),
    (("explain_uncertain",), "delta", 1.0, "delta: must be a finite number in (0, 1), got 1.0"),
]


@pytest.mark.parametrize(
    ("entry", "keyword", "value", "message"),
    [(e, kw, v, m) for entries, kw, v, m in CASES for e in entries],
    ids=lambda x: x if isinstance(x, str) and len(x) < 20 else repr(x)[:20],
)
def test_a_bad_argument_is_one_line_naming_the_parameter(
    entry: str, keyword: str, value: object, message: str
) -> None:
    with pytest.raises(ArgumentError) as caught:
        ENTRY[entry](SCENE, **{keyword: value})
    assert str(caught.value) == message
    assert isinstance(caught.value, ValueError) and caught.value.exit_code == 2


def test_an_unknown_method_is_refused_even_when_there_is_nothing_to_evaluate() -> None:
    """With no candidate, ``method="bad"`` used to pass unnoticed."""
    assert affordnav.explain(CLEAR).candidates == ()
    with pytest.raises(ArgumentError, match="^method: "):
        affordnav.explain(CLEAR, method="bad")  # type: ignore[arg-type]


def test_good_arguments_of_other_numeric_types_are_taken() -> None:
    """numpy integers and floats are numbers, as the scene model takes them."""
    import numpy as np

    result = affordnav.explain(SCENE, top_k=np.int64(1), lam=np.float64(500.0), beta=np.int32(2))
    assert len(result.factors) == 1 and result.factors[0].utility == 500.0


def test_argument_errors_are_affordnav_errors() -> None:
    assert issubclass(ArgumentError, AffordnavError)
    assert issubclass(ArgumentError, UsageError)

"""Counterfactual evaluation: the fast method must equal replanning on every scene."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from affordnav.planning import engine
from affordnav.planning.counterfactual import Change, evaluate, evaluate_fast
from affordnav.planning.grid import shortest_path

INF = math.inf
Scene = tuple[np.ndarray, tuple[int, int], tuple[int, int], list[Change], int]


def assert_same(fast: np.ndarray, brute: np.ndarray) -> None:
    """Equal up to float rounding of differently associated sums (docs/counterfactual.md)."""
    assert fast.shape == brute.shape
    assert (np.isinf(fast) == np.isinf(brute)).all(), (fast, brute)
    np.testing.assert_allclose(fast[np.isfinite(fast)], brute[np.isfinite(brute)], rtol=1e-9)


@st.composite
def scenes(draw: st.DrawFn, max_side: int = 9) -> Scene:
    """Floors, walls (inf), closed doors (finite, costly) and persons; random interventions."""
    h = draw(st.integers(1, max_side))
    w = draw(st.integers(2, max_side))
    kinds = st.sampled_from([1.0, 1.0, 1.0, 2.0, 0.5, 30.0, INF, INF])
    costs = np.array(draw(st.lists(kinds, min_size=h * w, max_size=h * w))).reshape(h, w)
    cell = st.tuples(st.integers(0, w - 1), st.integers(0, h - 1))
    start, goal = draw(cell), draw(cell)
    changes = []
    for _ in range(draw(st.integers(1, 6))):
        shape = draw(st.sampled_from(["cell", "block", "scatter", "start", "goal"]))
        if shape == "block":  # a connected object, possibly U-shaped once costs are drawn
            x0, y0 = draw(cell)
            bw, bh = draw(st.integers(1, 3)), draw(st.integers(1, 3))
            cells = [(x, y) for x in range(x0, min(w, x0 + bw)) for y in range(y0, min(h, y0 + bh))]
        elif shape == "scatter":  # several objects at once
            cells = draw(st.lists(cell, min_size=2, max_size=6, unique=True))
        else:
            cells = [draw(cell)] + (
                [start] if shape == "start" else [goal] if shape == "goal" else []
            )
            cells = list(dict.fromkeys(cells))
        new = []
        for x, y in cells:
            old = costs[y, x]
            lowered = draw(st.sampled_from([0.5, 1.0, 2.0, old, old]))
            new.append(min(old, lowered))
        changes.append(Change(tuple(cells), tuple(new)))
    return costs, start, goal, changes, draw(st.sampled_from([4, 8]))


def check(scene: Scene) -> None:
    costs, start, goal, changes, conn = scene
    fast = evaluate(costs, start, goal, changes, conn, method="fast")
    brute = evaluate(costs, start, goal, changes, conn, method="brute")
    assert_same(fast, brute)
    c0 = shortest_path(costs, start, goal, conn).cost
    assert (fast <= c0).all()  # fulfilling an affordance never makes the route dearer


@settings(max_examples=1500, deadline=None)
@given(scenes())
def test_fast_equals_brute_force(scene: Scene) -> None:
    check(scene)


@pytest.mark.slow
@pytest.mark.skipif("'slow' not in config.getoption('markexpr')", reason="run with -m slow")
@settings(max_examples=20000, deadline=None)
@given(scenes(max_side=14))
def test_fast_equals_brute_force_large_budget(scene: Scene) -> None:
    check(scene)


def test_integer_costs_are_bit_identical() -> None:
    rng = np.random.default_rng(11)
    for _ in range(200):
        costs = rng.choice([1.0, 2.0, 5.0, INF], size=(10, 12))
        start, goal = (0, 0), (11, 9)
        changes = []
        for _ in range(8):
            cells = {
                (int(rng.integers(12)), int(rng.integers(10))) for _ in range(rng.integers(1, 5))
            }
            changes.append(Change(tuple(cells), tuple(min(costs[y, x], 1.0) for x, y in cells)))
        fast = evaluate(costs, start, goal, changes)
        brute = evaluate(costs, start, goal, changes, method="brute")
        assert np.array_equal(fast, brute)


def test_hand_computed_door() -> None:
    costs = np.array([[1, 1, 1, 1, 1], [INF, INF, 20, INF, INF], [1, 1, 1, 1, 1]], dtype=float)
    opened = Change(((2, 1),), (1.0,))
    elsewhere = Change(((0, 0),), (0.5,))
    result = evaluate(costs, (0, 0), (0, 2), [opened, elsewhere])
    assert list(result) == [6.0, 25.0]  # 2 across, 1 door, 1 down, 2 back; C0 = 25


def test_unreachable_baseline_becomes_reachable() -> None:
    costs = np.array([[1, INF, 1], [1, INF, 1]], dtype=float)
    changes = [Change(((1, 0),), (3.0,)), Change(((1, 0), (1, 1)), (9.0, 2.0)), Change((), ())]
    assert list(evaluate(costs, (0, 0), (2, 0), changes)) == [4.0, 5.0, INF]


def test_u_shaped_footprint_needs_the_re_search() -> None:
    # the route enters the footprint, leaves it across the gap, and re-enters it
    costs = np.full((3, 5), INF)
    costs[1, :] = 1.0
    u_shape = Change(((0, 0), (0, 1), (4, 1), (4, 0)), (1.0, 1.0, 1.0, 1.0))
    costs[1, 0] = costs[1, 4] = INF
    fast, methods = evaluate_fast(costs, (0, 0), (4, 0), [u_shape])
    assert fast[0] == 6.0 == evaluate(costs, (0, 0), (4, 0), [u_shape], method="brute")[0]
    assert methods == ["search"]


def test_methods_are_chosen_per_change() -> None:
    # the fallback engine relaxes small footprints in closed form; the C engine re-searches
    # every change that lowers a cell (exact for any footprint, and cheaper in C)
    costs = np.array([[1, 1, 1], [5, 5, 5], [1, 1, 1]], dtype=float)
    changes = [
        Change(((1, 1),), (1.0,)),
        Change(((0, 0),), (1.0,)),
        Change(((0, 1), (1, 1)), (1, 1)),
    ]
    py = engine.python()
    _, methods = evaluate_fast(costs, (0, 0), (2, 2), changes, engine=py)
    assert methods == ["relax", "noop", "relax"]
    opened = np.where(costs == 5, INF, costs)
    _, methods = evaluate_fast(opened, (0, 0), (2, 2), changes, 8, engine=py)
    assert methods[0] == "search"  # opening a cell may legalise diagonals around it
    c_engine = engine.compiled()
    if c_engine is not None:
        fast, methods = evaluate_fast(costs, (0, 0), (2, 2), changes, engine=c_engine)
        assert methods == ["search", "noop", "search"]
        assert list(fast) == list(evaluate_fast(costs, (0, 0), (2, 2), changes, engine=py)[0])


def test_start_and_goal_inside_footprint() -> None:
    costs = np.array([[INF, 9, 9, INF]], dtype=float)
    change = Change(((0, 0), (1, 0), (2, 0), (3, 0)), (1.0, 1.0, 1.0, 1.0))
    assert evaluate(costs, (0, 0), (3, 0), [change])[0] == 3.0
    assert math.isinf(shortest_path(costs, (0, 0), (3, 0)).cost)


def test_rejects_increases_and_bad_changes() -> None:
    costs = np.ones((2, 2))
    with pytest.raises(ValueError, match="lower"):
        evaluate(costs, (0, 0), (1, 1), [Change(((1, 1),), (2.0,))])
    with pytest.raises(ValueError, match="lower"):
        evaluate(costs, (0, 0), (1, 1), [Change(((1, 1),), (2.0,))], method="brute")
    for method in ("fast", "brute"):  # brute said "cell (np.int64(1), np.int64(1))"
        with pytest.raises(ValueError) as caught:
            evaluate(costs, (0, 0), (1, 1), [Change(((1, 1),), (2.0,))], method=method)
        assert str(caught.value).endswith("raises the cost of cell (1, 1)"), method
    with pytest.raises(ValueError):
        Change(((1, 1), (1, 1)), (1.0, 1.0))
    with pytest.raises(ValueError):
        Change(((1, 1),), (1.0, 2.0))
    with pytest.raises(ValueError):
        Change(((1, 1),), (0.0,))
    with pytest.raises(ValueError):
        evaluate(costs, (0, 0), (1, 1), [Change(((5, 1),), (1.0,))])
    with pytest.raises(ValueError):
        evaluate(costs, (0, 0), (1, 1), [], method="fastest")  # type: ignore[arg-type]

"""The planning engines (C kernel and pure-Python/scipy fallback) against scipy and replanning.

- distance fields equal scipy's ``csgraph.dijkstra`` on the CSR grid graph, 4- and
  8-connected, with impassable cells, unreachable targets and impassable starts/goals;
- routes read off the fields are legal and cost what the field says;
- the re-search gives, for random footprints, the cost scipy finds by replanning the changed
  map, and a legal route of that cost (``route_after``);
- both engines agree; the kernel is built wherever a C compiler exists, a source checkout
  compiles it once into its cache, and without a compiler the fallback gives the same results.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.sparse.csgraph import dijkstra

from affordnav.planning import _build
from affordnav.planning import engine as engines
from affordnav.planning.baseline import Baseline
from affordnav.planning.counterfactual import Change, evaluate_many, evaluate_on, route_after
from affordnav.planning.engine import Engine
from affordnav.planning.grid import SQRT2, csr_graph, route_costs

INF = math.inf
C_ENGINE = engines.compiled()
ENGINES: list[Engine] = [engines.python()] + ([C_ENGINE] if C_ENGINE is not None else [])
ROOT = Path(__file__).resolve().parent.parent
Grid = tuple[np.ndarray, int, int, int]


@st.composite
def grids(draw: st.DrawFn, max_side: int = 10) -> Grid:
    """A random cost map (walls, a few cost levels, arbitrary floats), two cells, 4 or 8."""
    h, w = draw(st.integers(1, max_side)), draw(st.integers(1, max_side))
    values = st.one_of(
        st.just(INF),
        st.sampled_from([0.5, 1.0, 2.0, 3.0, 7.5]),
        st.floats(0.01, 100.0, allow_nan=False),
    )
    costs = np.array(draw(st.lists(values, min_size=h * w, max_size=h * w))).reshape(h, w)
    node = st.integers(0, h * w - 1)
    return costs, draw(node), draw(node), draw(st.sampled_from([4, 8]))


def cell(index: int, width: int) -> tuple[int, int]:
    return (index % width, index // width)


def all_pairs(costs: np.ndarray, conn: int) -> np.ndarray:
    """scipy's cost from every cell to every cell: ``[u, v]``."""
    return np.asarray(dijkstra(csr_graph(costs, conn)))


def route_cost(costs: np.ndarray, cells: list[tuple[int, int]], conn: int) -> float:
    """Re-add a route's cost step by step, checking that every step is a legal move."""
    total = 0.0
    for (xa, ya), (xb, yb) in zip(cells, cells[1:], strict=False):
        dx, dy = xb - xa, yb - ya
        assert max(abs(dx), abs(dy)) == 1 and (conn == 8 or abs(dx) + abs(dy) == 1)
        assert math.isfinite(costs[yb, xb])
        if dx and dy:
            assert math.isfinite(costs[ya, xb]) and math.isfinite(costs[yb, xa])
        total += costs[yb, xb] * (SQRT2 if dx and dy else 1.0)
    return total


@pytest.mark.parametrize("eng", ENGINES, ids=[e.name for e in ENGINES])
@settings(max_examples=300, deadline=None)
@given(grid=grids())
def test_distances_match_scipy(eng: Engine, grid: Grid) -> None:
    costs, s, g, conn = grid
    flat, w = costs.ravel(), costs.shape[1]
    pairs = all_pairs(costs, conn)
    np.testing.assert_array_equal(eng.distances(flat, w, s, conn), pairs[s])
    # early exit at a target: that target's cost is final
    assert eng.distances(flat, w, s, conn, target=g)[g] == pairs[s, g]
    # to the goal: every cell's cost to it, the cell's own cost excluded (start of a route)
    to_goal = eng.distances(flat, w, g, conn, reverse=True)
    expected = pairs[:, g]
    assert (np.isinf(to_goal) == np.isinf(expected)).all()
    np.testing.assert_allclose(to_goal[np.isfinite(to_goal)], expected[np.isfinite(expected)],
                               rtol=1e-12)
    d_s, d_g = eng.fields(flat, w, s, g, conn)
    np.testing.assert_array_equal(d_s, pairs[s])
    np.testing.assert_array_equal(d_g, to_goal)


@pytest.mark.parametrize("eng", ENGINES, ids=[e.name for e in ENGINES])
@settings(max_examples=300, deadline=None)
@given(grid=grids())
def test_walks_are_legal_cheapest_routes(eng: Engine, grid: Grid) -> None:
    costs, s, g, conn = grid
    flat, w = costs.ravel(), costs.shape[1]
    d_s, d_g = eng.fields(flat, w, s, g, conn)
    forward = eng.walk(d_s, flat, w, s, g, conn, False)
    if math.isinf(d_s[g]):
        assert forward == []
    else:
        assert forward is not None and forward[0] == cell(s, w) and forward[-1] == cell(g, w)
        assert route_cost(costs, forward, conn) == pytest.approx(d_s[g], rel=1e-12)
    onward = eng.walk(d_g, flat, w, g, s, conn, True)  # from s along the to-goal field
    if math.isinf(d_g[s]):
        assert onward == []
    else:
        assert onward is not None and onward[0] == cell(s, w) and onward[-1] == cell(g, w)
        assert route_cost(costs, onward, conn) == pytest.approx(d_g[s], rel=1e-12)


@st.composite
def changed_grids(draw: st.DrawFn) -> tuple[np.ndarray, int, int, int, list[Change]]:
    """A grid and footprints: single cells, blocks, scattered cells, the start, the goal."""
    costs, s, g, conn = draw(grids(max_side=9))
    h, w = costs.shape
    cell = st.tuples(st.integers(0, w - 1), st.integers(0, h - 1))
    changes = []
    for _ in range(draw(st.integers(1, 5))):
        shape = draw(st.sampled_from(["cell", "block", "scatter", "start", "goal"]))
        if shape == "block":
            x0, y0 = draw(cell)
            bw, bh = draw(st.integers(1, 4)), draw(st.integers(1, 3))
            cells = [(x, y) for x in range(x0, min(w, x0 + bw)) for y in range(y0, min(h, y0 + bh))]
        elif shape == "scatter":
            cells = draw(st.lists(cell, min_size=2, max_size=6, unique=True))
        else:
            special = s if shape == "start" else g
            cells = list(dict.fromkeys([draw(cell), (special % w, special // w)]))
        new = [min(costs[y, x], draw(st.sampled_from([0.5, 1.0, 2.0, 40.0, costs[y, x]])))
               for x, y in cells]
        changes.append(Change(tuple(cells), tuple(new)))
    return costs, s, g, conn, changes


@pytest.mark.parametrize("eng", ENGINES, ids=[e.name for e in ENGINES])
@settings(max_examples=400, deadline=None)
@given(case=changed_grids())
def test_search_equals_scipy_replanning(
    eng: Engine, case: tuple[np.ndarray, int, int, int, list[Change]]
) -> None:
    costs, s, g, conn, changes = case
    w = costs.shape[1]
    base = Baseline.plan(costs, (s % w, s // w), (g % w, g // w), conn, eng)
    got, _ = evaluate_on(base, changes)
    for change, cost in zip(changes, got, strict=True):
        after = change.apply(costs)
        replanned = float(dijkstra(csr_graph(after, conn), indices=s)[g])
        assert math.isinf(cost) == math.isinf(replanned)
        if math.isfinite(replanned):
            assert cost == pytest.approx(replanned, rel=1e-9)
        route = route_after(base, change)
        assert math.isinf(route.cost) == math.isinf(replanned)
        if math.isfinite(replanned):
            assert route.path[0] == cell(s, w) and route.path[-1] == cell(g, w)
            assert route_cost(after, list(route.path), conn) == pytest.approx(replanned, rel=1e-9)
        else:
            assert route.path == ()


@pytest.mark.skipif(C_ENGINE is None, reason="no C kernel on this machine")
@settings(max_examples=200, deadline=None)
@given(case=changed_grids())
def test_engines_agree(case: tuple[np.ndarray, int, int, int, list[Change]]) -> None:
    costs, s, g, conn, changes = case
    w = costs.shape[1]
    assert C_ENGINE is not None
    c_base = Baseline.plan(costs, (s % w, s // w), (g % w, g // w), conn, C_ENGINE)
    p_base = Baseline.plan(costs, (s % w, s // w), (g % w, g // w), conn, engines.python())
    np.testing.assert_array_equal(c_base.d_s, p_base.d_s)
    np.testing.assert_array_equal(c_base.d_g, p_base.d_g)
    assert c_base.route() == p_base.route()
    c_cost, _ = evaluate_on(c_base, changes)
    p_cost, _ = evaluate_on(p_base, changes)
    assert (np.isinf(c_cost) == np.isinf(p_cost)).all()
    np.testing.assert_allclose(c_cost[np.isfinite(c_cost)], p_cost[np.isfinite(p_cost)],
                               rtol=1e-9)


def test_unreachable_goal_and_impassable_cells() -> None:
    costs = np.array([[INF, 1.0, INF, 1.0], [INF, 2.0, INF, 1.0]])
    for eng in ENGINES:
        d_s, d_g = eng.fields(costs.ravel(), 4, 0, 3, 4)
        assert d_s.tolist() == [0.0, 1.0, INF, INF, INF, 3.0, INF, INF]  # start may step out
        assert math.isinf(d_g[0]) and d_g[3] == 0.0 and d_g[7] == 1.0
        assert eng.walk(d_s, costs.ravel(), 4, 0, 3, 4, False) == []
        opened = Change(((2, 0),), (5.0,))
        base = Baseline.plan(costs, (0, 0), (3, 0), 4, eng)
        assert list(evaluate_on(base, [opened])[0]) == [7.0]  # 1 + 5 + 1
        assert route_after(base, opened).path == ((0, 0), (1, 0), (2, 0), (3, 0))


def _compiler_available() -> bool:
    try:
        _build.compile_command(_build.SOURCE, Path("x.so"), "0")
    except RuntimeError:
        return False
    return True


@pytest.mark.skipif(not _compiler_available(), reason="no C compiler or Python headers here")
def test_the_kernel_is_built_where_a_compiler_exists() -> None:
    assert C_ENGINE is not None, engines.describe()
    assert engines.default().name == "c" or os.environ.get(engines.ENV_ENGINE) == "python"


@pytest.mark.skipif(C_ENGINE is None, reason="no C kernel on this machine")
def test_kernel_rejects_bad_buffers() -> None:
    assert C_ENGINE is not None
    k = C_ENGINE.kernel
    costs = np.ones(6)
    with pytest.raises(TypeError):
        k.dijkstra(costs.astype(np.float32), 3, 0, 4, False, np.empty(6), -1)
    with pytest.raises(ValueError):
        k.dijkstra(costs, 3, 0, 4, False, np.empty(5), -1)
    with pytest.raises(ValueError):
        k.dijkstra(costs, 3, 6, 4, False, np.empty(6), -1)
    with pytest.raises(ValueError):
        k.dijkstra(costs, 4, 0, 4, False, np.empty(6), -1)  # 6 cells are not 4 wide
    with pytest.raises(ValueError):
        k.dijkstra(costs, 3, 0, 6, False, np.empty(6), -1)
    with pytest.raises(ValueError):  # read-only output
        out = np.empty(6)
        out.setflags(write=False)
        k.dijkstra(costs, 3, 0, 4, False, out, -1)


PROBE = """
import json, sys
import numpy as np
from affordnav.planning import engine
from affordnav.planning.counterfactual import Change, evaluate
from affordnav.planning.grid import shortest_path
rng = np.random.default_rng(7)
costs = rng.choice([1.0, 2.0, 0.5, np.inf], size=(12, 14))
costs[0, 0] = costs[11, 13] = 1.0
changes = [Change(((x, y),), (0.5,)) for x in range(14) for y in range(12)]
fast = evaluate(costs, (0, 0), (13, 11), changes, 8)
path = shortest_path(costs, (0, 0), (13, 11), 8)
print(json.dumps({"engine": engine.describe(), "costs": [repr(float(c)) for c in fast],
                  "path": path.path, "cost": path.cost}))
"""


def _probe(tree: Path, cache: Path, **env: str) -> dict[str, object]:
    environ = {k: v for k, v in os.environ.items() if k not in ("CC", engines.ENV_ENGINE)}
    environ.update(PYTHONPATH=str(tree), AFFORDNAV_CACHE_DIR=str(cache), **env)
    done = subprocess.run([sys.executable, "-c", PROBE], env=environ, capture_output=True,
                          text=True, timeout=600, check=True)
    result: dict[str, object] = json.loads(done.stdout.strip().splitlines()[-1])
    return result


@pytest.mark.skipif(not _compiler_available(), reason="no C compiler or Python headers here")
def test_a_source_checkout_compiles_once_and_falls_back_without_a_compiler(
    tmp_path: Path,
) -> None:
    tree = tmp_path / "src"
    shutil.copytree(ROOT / "src" / "affordnav", tree / "affordnav",
                    ignore=shutil.ignore_patterns("*.so", "*.pyd", "__pycache__"))
    cache = tmp_path / "cache"
    without = _probe(tree, cache, CC=str(tmp_path / "no-such-cc"))
    assert str(without["engine"]).startswith("python (no C compiler")
    assert list((cache / "kernel").glob("*/build-failed.txt"))  # remembered, not retried
    compiled = _probe(tree, tmp_path / "cache2")
    assert str(compiled["engine"]).startswith("c (compiled into")
    built = next((tmp_path / "cache2" / "kernel").glob("*/_kernel*"))
    stamp = built.stat().st_mtime_ns
    again = _probe(tree, tmp_path / "cache2")
    assert str(again["engine"]).startswith("c (compiled into")
    assert built.stat().st_mtime_ns == stamp  # loaded, not rebuilt
    forced = _probe(tree, tmp_path / "cache2", **{engines.ENV_ENGINE: "python"})
    assert str(forced["engine"]).startswith("python (forced")
    for other in (without, again, forced):
        assert other["path"] == compiled["path"]
        assert other["cost"] == pytest.approx(compiled["cost"], rel=1e-12)
        a = [float(c) for c in other["costs"]]  # type: ignore[attr-defined]
        b = [float(c) for c in compiled["costs"]]  # type: ignore[attr-defined]
        np.testing.assert_allclose(a, b, rtol=1e-9)
    assert sysconfig.get_config_var("EXT_SUFFIX") in built.name


@pytest.mark.parametrize("eng", ENGINES, ids=[e.name for e in ENGINES])
@settings(max_examples=100, deadline=None)
@given(cases=st.lists(changed_grids(), min_size=1, max_size=4))
def test_evaluate_many_equals_evaluate_per_map(
    eng: Engine, cases: list[tuple[np.ndarray, int, int, int, list[Change]]]
) -> None:
    for conn in (4, 8):
        problems = [(costs, cell(s, costs.shape[1]), cell(g, costs.shape[1]), changes)
                    for costs, s, g, _, changes in cases]
        got = evaluate_many(problems, conn, eng)
        assert len(got) == len(problems)
        for (costs, start, goal, changes), (c0, after) in zip(problems, got, strict=True):
            base = Baseline.plan(costs, start, goal, conn, eng)
            assert c0 == base.c0
            expected, _ = evaluate_on(base, changes)
            if eng.name == "c":  # the same re-search, so the same floats
                assert after == tuple(float(c) for c in expected)
            else:  # the fallback's evaluate_on relaxes small footprints in closed form
                got_a = np.array(after, dtype=float)
                assert (np.isinf(got_a) == np.isinf(expected)).all()
                np.testing.assert_allclose(got_a[np.isfinite(got_a)],
                                           expected[np.isfinite(expected)], rtol=1e-9)


def test_evaluate_many_rejects_what_evaluate_rejects() -> None:
    ok = np.ones((2, 3))
    for eng in ENGINES:
        with pytest.raises(ValueError, match="outside"):
            evaluate_many([(ok, (0, 0), (3, 0), [])], engine=eng)
        with pytest.raises(ValueError, match="> 0"):
            evaluate_many([(np.zeros((2, 2)), (0, 0), (1, 1), [])], engine=eng)
        with pytest.raises(ValueError, match="NaN"):
            evaluate_many([(np.array([[1.0, np.nan]]), (0, 0), (1, 0), [])], engine=eng)
        with pytest.raises(ValueError, match="lower"):
            evaluate_many([(ok, (0, 0), (1, 1), [Change(((1, 1),), (2.0,))])], engine=eng)
        with pytest.raises(ValueError, match="outside"):
            evaluate_many([(ok, (0, 0), (1, 1), [Change(((5, 1),), (1.0,))])], engine=eng)
        with pytest.raises(ValueError, match="connectivity"):
            evaluate_many([(ok, (0, 0), (1, 1), [])], 6, engine=eng)
        assert evaluate_many([], engine=eng) == []


@pytest.mark.parametrize("eng", ENGINES, ids=[e.name for e in ENGINES])
@settings(max_examples=150, deadline=None)
@given(maps=st.lists(grids(), min_size=1, max_size=5))
def test_route_costs_equal_shortest_path(eng: Engine, maps: list[Grid]) -> None:
    for conn in (4, 8):
        problems = [(costs, cell(s, costs.shape[1]), cell(g, costs.shape[1]))
                    for costs, s, g, _ in maps]
        got = route_costs(problems, conn, eng)
        for (costs, s, g, _), cost in zip(maps, got, strict=True):
            assert cost == float(all_pairs(costs, conn)[s, g])


@pytest.mark.parametrize("eng", ENGINES, ids=[e.name for e in ENGINES])
@settings(max_examples=150, deadline=None)
@given(grid=grids(), data=st.data())
def test_replan_many_equals_a_fresh_search_per_rebuilt_map(
    eng: Engine, grid: Grid, data: st.DataObject
) -> None:
    """replan_many: C0 on the map as given, then each change on its own rebuilt map (costs
    raised as well as lowered, cells repeated), each equal to scipy on that map."""
    costs, s, g, conn = grid
    h, w = costs.shape
    new_cost = st.one_of(st.just(INF), st.sampled_from([0.5, 1.0, 4.0]),
                         st.floats(0.01, 100.0, allow_nan=False))
    changes = data.draw(st.lists(st.lists(
        st.tuples(st.integers(0, h * w - 1), new_cost), min_size=0, max_size=3), max_size=4))
    specs = [(tuple(cell(v, w) for v, _c in ch), tuple(c for _v, c in ch)) for ch in changes]
    ((c0, got),) = eng.replan_many([(costs, cell(s, w), cell(g, w), specs)], conn)
    assert c0 == float(all_pairs(costs, conn)[s, g])
    assert len(got) == len(specs)
    for ch, cost in zip(changes, got, strict=True):
        rebuilt = costs.copy().ravel()
        for v, c in ch:
            rebuilt[v] = c
        assert cost == float(all_pairs(rebuilt.reshape(h, w), conn)[s, g])


def test_replan_many_rejects_bad_changes() -> None:
    ok = np.ones((2, 3))
    for eng in ENGINES:
        with pytest.raises(ValueError, match="outside"):
            eng.replan_many([(ok, (0, 0), (2, 1), [(((3, 0),), (1.0,))])], 4)
        with pytest.raises(ValueError, match="NaN"):
            eng.replan_many([(ok, (0, 0), (2, 1), [(((1, 0),), (math.nan,))])], 4)
        with pytest.raises(ValueError, match="> 0"):
            eng.replan_many([(ok, (0, 0), (2, 1), [(((1, 0),), (0.0,))])], 4)
        with pytest.raises(ValueError, match="one new cost per cell"):
            eng.replan_many([(ok, (0, 0), (2, 1), [(((1, 0),), (1.0, 2.0))])], 4)
        assert eng.replan_many([], 4) == []
        assert eng.replan_many([(ok, (0, 0), (2, 1), [])], 4) == [(3.0, ())]


def test_route_costs_reject_bad_maps() -> None:
    for eng in ENGINES:
        with pytest.raises(ValueError, match="outside"):
            route_costs([(np.ones((2, 3)), (0, 0), (0, 2))], engine=eng)
        with pytest.raises(ValueError, match="NaN"):
            route_costs([(np.array([[1.0, np.nan]]), (0, 0), (1, 0))], engine=eng)
        with pytest.raises(ValueError, match="> 0"):
            route_costs([(np.array([[1.0, -1.0]]), (0, 0), (1, 0))], engine=eng)
        assert route_costs([], engine=eng) == []

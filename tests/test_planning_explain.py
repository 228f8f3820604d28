"""One explain, each field once: the explainer's planning shares one baseline.

- an explain runs exactly two full searches (one ``fields`` call), walks the baseline route off
  ``d_s``, costs every candidate in one ``search`` call and reads each factor's route off the
  same fields (``search_path``), whatever the engine;
- every factor's route is a legal route on the map with its change applied, from the robot to
  the goal, costing the candidate's hypothetical cost; the explanation is the same with the C
  engine and with the pure-Python/scipy fallback, and with ``method="brute"``.
"""

from __future__ import annotations

import math
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from affordnav.explanation.explainer import (
    explain,
    hypothetical_path,
    resolve_profile,
    scene_cost_map,
)
from affordnav.knowledge.base import bundled
from affordnav.planning import baseline as baseline_mod
from affordnav.planning import engine as engines
from affordnav.planning.counterfactual import Change
from affordnav.planning.grid import SQRT2
from affordnav.reasoning.costs import cells_after_change
from affordnav.reasoning.semantics import object_semantics
from affordnav.scene import io
from tracked import tracked

ROOT = Path(__file__).resolve().parent.parent
SCENES = sorted(
    [*tracked(ROOT / "examples" / "library", "scene_t*.json"),
     *tracked(ROOT / "examples" / "effort", "*.json"),
     ROOT / "examples" / "joint" / "scene.json"]
)
DEFAULT = engines.default()
C_ENGINE = engines.compiled()
ENGINES = [engines.python()] + ([C_ENGINE] if C_ENGINE is not None else [])


class Counting:
    """An engine that counts the calls it forwards."""

    def __init__(self, inner: engines.Engine) -> None:
        self.inner = inner
        self.name = inner.name
        self.calls: Counter[str] = Counter()

    def __getattr__(self, attr: str) -> Any:
        target = getattr(self.inner, attr)

        def counted(*args: Any, **kwargs: Any) -> Any:
            self.calls[attr] += 1
            return target(*args, **kwargs)

        return counted


def _use(monkeypatch: pytest.MonkeyPatch, engine: object) -> None:
    monkeypatch.setattr(engines, "default", lambda: engine)
    monkeypatch.setattr(baseline_mod, "default", lambda: engine)


@pytest.mark.parametrize("eng", ENGINES, ids=[e.name for e in ENGINES])
def test_one_explain_plans_each_field_once(
    eng: engines.Engine, monkeypatch: pytest.MonkeyPatch
) -> None:
    counting = Counting(eng)
    _use(monkeypatch, counting)
    result = explain(ROOT / "examples" / "library" / "scene_t000.json")
    assert result.factors
    calls = counting.calls
    assert calls["fields"] == 1  # d_s and d_g, the only full searches
    assert calls["distances"] == 0  # no replanning, neither baseline nor factors
    assert calls["walk"] <= 1  # the baseline route off d_s (none when there is no route)
    assert calls["search_path"] == len(result.factors)  # each factor's route off the fields
    if eng.name == "c":
        assert calls["search"] == 1  # every candidate in one call
    else:  # the fallback relaxes small footprints in numpy, the rest in research.Searcher
        assert calls["search"] == 0


def _route_cost(costs: np.ndarray, path: tuple[tuple[int, int], ...], conn: int) -> float:
    total = 0.0
    for (x0, y0), (x1, y1) in zip(path, path[1:], strict=False):
        dx, dy = x1 - x0, y1 - y0
        assert max(abs(dx), abs(dy)) == 1 and (conn == 8 or abs(dx) + abs(dy) == 1)
        assert math.isfinite(costs[y1, x1])
        if dx and dy:
            assert math.isfinite(costs[y0, x1]) and math.isfinite(costs[y1, x0])
        total += costs[y1, x1] * (SQRT2 if dx and dy else 1.0)
    return total


@pytest.mark.parametrize("conn", [4, 8])
@pytest.mark.parametrize("path", SCENES, ids=[f"{p.parent.name}/{p.name}" for p in SCENES])
def test_factor_routes_are_optimal_after_their_change(
    path: Path, conn: int, monkeypatch: pytest.MonkeyPatch
) -> None:
    scene = io.read(path)
    profile = resolve_profile(None)
    semantics = object_semantics(bundled())
    base = scene_cost_map(scene, profile)
    results = []
    for eng in ENGINES:
        _use(monkeypatch, eng)
        fast = explain(scene, connectivity=conn, top_k=3)
        brute = explain(scene, connectivity=conn, top_k=3, method="brute")
        # the routes come from the shared fields whichever method costed the candidates
        assert [f.hypothetical_path for f in brute.factors] == [
            f.hypothetical_path for f in fast.factors]
        results += [fast, brute]
    first = results[0]
    for other in results[1:]:  # engines may break ties between equal routes differently
        assert [(f.candidate.object_id, f.candidate.affordance) for f in other.factors] == [
            (f.candidate.object_id, f.candidate.affordance) for f in first.factors]
        assert other.baseline_cost == pytest.approx(first.baseline_cost, rel=1e-12)
        assert [f.candidate.hypothetical_cost for f in other.factors] == pytest.approx(
            [f.candidate.hypothetical_cost for f in first.factors], rel=1e-9)
    for factor in (f for r in results for f in r.factors):
        cand = factor.candidate
        cells, values = cells_after_change(scene, profile, base, cand.object_id, cand.affordance,
                                           semantics)
        after = Change(cells, values).apply(base.costs)
        route = factor.hypothetical_path
        if math.isinf(cand.hypothetical_cost):
            assert route == ()
            continue
        assert route[0] == scene.robot.cell and route[-1] == scene.task.goal
        assert _route_cost(after, route, conn) == pytest.approx(cand.hypothetical_cost, rel=1e-9)
    _use(monkeypatch, DEFAULT)
    for factor in explain(scene, connectivity=conn, top_k=3).factors:
        # without the shared fields the route is planned afresh, and comes out the same
        alone = hypothetical_path(scene, profile, base, factor.candidate, conn, semantics)
        assert alone == factor.hypothetical_path

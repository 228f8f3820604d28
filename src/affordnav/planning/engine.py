"""The planning engines: the compiled C kernel, or the pure-Python/scipy fallback.

Both engines answer the same eight questions on a flat float64 cost array (index
``y * width + x``; ``inf`` = impassable) and give the same results
(tests/test_planning_kernel.py checks this against scipy's ``csgraph.dijkstra`` and
brute-force replanning):

- ``distances(costs, width, source, connectivity, reverse=False, target=-1)``: the cost
  from ``source`` to every cell, or (``reverse``) from every cell to ``source`` with the
  cell's own cost excluded (planning.grid.GridGraph.distances_to);
- ``fields(costs, width, start, goal, connectivity)``: both fields of a counterfactual
  baseline, ``(d_s, d_g)``, in one call;
- ``walk(dist, costs, width, source, end, connectivity, reverse)``: a cheapest route read
  off a field (``(x, y)`` cells; ``[]`` if unreachable);
- ``search(...)``: the exact cost of each hypothetical change by the bounded re-search of
  docs/counterfactual.md;
- ``search_path(...)``: one change's cost and route from the same search;
- ``evaluate_many(problems, connectivity)``: fields, C0 and every change's cost for many
  small maps in one call;
- ``route_costs(problems, connectivity)``: one plain start–goal search per map, many maps in
  one call;
- ``replan_many(problems, connectivity)``: ``evaluate_many``'s problems by brute force, one
  plain start–goal search on the map as given and one on the map rebuilt with each change
  (any new cost, raised or lowered): an independent oracle's replans in one call.

The C kernel (``_kernel.c``) is built by ``pip install``/``pip install -e`` (hatch_build.py).
Where it is missing or older than its source (a source checkout, an install made before it
changed), it is compiled once into a per-user cache (``$AFFORDNAV_CACHE_DIR``, else
``$XDG_CACHE_HOME/affordnav``, else ``~/.cache/affordnav``) and loaded from there; a failed
compile is remembered there for a day, so it is not retried on every command. Without a C compiler
the pure-Python/scipy engine (:mod:`affordnav.planning.pyengine`) is used.
``AFFORDNAV_PLANNER=python`` forces the fallback, ``AFFORDNAV_PLANNER=c`` makes a missing
kernel an error (CI sets neither). See docs/planner.md for the measurements behind the choice.
"""

from __future__ import annotations

import importlib.util
import os
import sys
import sysconfig
import tempfile
import time
from collections.abc import Sequence
from functools import lru_cache
from pathlib import Path
from types import ModuleType

import numpy as np

from affordnav.planning import _build
from affordnav.planning.protocol import (
    ChangeSpec,
    Engine,
    FloatArray,
    Many,
    Problem,
    Route,
)

ENV_ENGINE = "AFFORDNAV_PLANNER"
RETRY_FAILED_BUILD_S = 24 * 3600.0
"""A failed compile is retried after a day (a compiler may have been installed since)."""


class CEngine:
    """The compiled kernel: thin wrappers that allocate the outputs."""

    name = "c"

    def __init__(self, kernel: ModuleType) -> None:
        self.kernel = kernel
        self.origin = str(getattr(kernel, "__file__", "?"))

    def distances(
        self, costs: FloatArray, width: int, source: int, connectivity: int,
        reverse: bool = False, target: int = -1,
    ) -> FloatArray:
        out = np.empty(costs.size)
        self.kernel.dijkstra(costs, width, source, connectivity, reverse, out, target)
        return out

    def fields(
        self, costs: FloatArray, width: int, start: int, goal: int, connectivity: int
    ) -> tuple[FloatArray, FloatArray]:
        d_s, d_g = np.empty(costs.size), np.empty(costs.size)
        self.kernel.fields(costs, width, start, goal, connectivity, d_s, d_g)
        return d_s, d_g

    def walk(
        self, dist: FloatArray, costs: FloatArray, width: int, source: int, end: int,
        connectivity: int, reverse: bool,
    ) -> Route | None:
        route: Route | None = self.kernel.walk(
            dist, costs, width, source, end, connectivity, reverse
        )
        return route

    def search(
        self, costs: FloatArray, d_s: FloatArray, d_g: FloatArray, width: int, start: int,
        connectivity: int, min_cost: float, changes: Sequence[ChangeSpec], best: float,
    ) -> tuple[FloatArray, str]:
        out = np.empty(len(changes))
        kinds: bytes = self.kernel.search(
            costs, d_s, d_g, width, start, connectivity, min_cost, changes, best, out
        )
        return out, kinds.decode("ascii")

    def search_path(
        self, costs: FloatArray, d_s: FloatArray, d_g: FloatArray, width: int, start: int,
        goal: int, connectivity: int, min_cost: float, change: ChangeSpec, best: float,
    ) -> tuple[float, Route | None]:
        cost, route = self.kernel.search_path(
            costs, d_s, d_g, width, start, goal, connectivity, min_cost, change, best
        )
        return float(cost), route

    def evaluate_many(self, problems: Sequence[Problem], connectivity: int) -> Many:
        result: Many = self.kernel.evaluate_many(problems, connectivity)
        return result

    def route_costs(
        self, problems: Sequence[tuple[FloatArray, tuple[int, int], tuple[int, int]]],
        connectivity: int,
    ) -> list[float]:
        result: list[float] = self.kernel.route_costs(problems, connectivity)
        return result

    def replan_many(self, problems: Sequence[Problem], connectivity: int) -> Many:
        result: Many = self.kernel.replan_many(problems, connectivity)
        return result


def cache_dir() -> Path:
    """Where kernels compiled at first use are kept (one folder per source and Python ABI):
    the per-user cache, or a folder of this process's own when the cache is switched off."""
    from affordnav.resources import cache_dir as user_cache

    folder = user_cache()
    if folder is None:
        global _PRIVATE
        if _PRIVATE is None:
            _PRIVATE = Path(tempfile.mkdtemp(prefix="affordnav-kernel-"))
        folder = _PRIVATE
    return folder


_PRIVATE: Path | None = None


def _import_file(path: Path) -> ModuleType:
    name = "affordnav.planning._kernel"
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        raise ImportError(f"cannot load {path}")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    sys.modules[name] = module
    return module


def _current(module: ModuleType, digest: str | None) -> bool:
    return digest is None or getattr(module, "SOURCE_SHA256", None) == digest


@lru_cache(maxsize=1)
def load_kernel() -> tuple[ModuleType | None, str]:
    """The compiled kernel if one for the current source can be had, and how it was found."""
    try:
        digest = _build.source_digest() if _build.SOURCE.is_file() else None
    except (OSError, RuntimeError):
        digest = None
    try:
        from affordnav.planning import _kernel  # type: ignore[attr-defined]
    except ImportError:
        _kernel = None
    if _kernel is not None and _current(_kernel, digest):
        return _kernel, "installed"
    if digest is None:
        return None, "no compiled kernel and no source to build it from"
    try:
        return _cached_kernel(digest)
    except (OSError, RuntimeError) as exc:  # no home directory, unreadable cache, …
        return None, f"no kernel cache: {exc}"


def _cached_kernel(digest: str) -> tuple[ModuleType | None, str]:
    """The kernel from the per-user cache, compiled there first if need be."""
    folder = cache_dir() / "kernel" / f"{digest[:16]}-{sysconfig.get_config_var('SOABI')}"
    target = folder / _build.module_filename()
    failed = folder / "build-failed.txt"
    if not target.is_file():
        if failed.is_file() and time.time() - failed.stat().st_mtime < RETRY_FAILED_BUILD_S:
            with failed.open("rb") as fh:
                return None, fh.read(300).decode("utf-8", "replace").strip()
        reason = _build.build(target)
        if reason is not None:
            try:
                folder.mkdir(parents=True, exist_ok=True)
                failed.write_text(reason + "\n", encoding="utf-8")
            except OSError:
                pass
            return None, reason
    try:
        module = _import_file(target)
    except ImportError as exc:
        return None, f"cannot load {target}: {exc}"
    if not _current(module, digest):
        return None, f"{target} was built from another source"
    return module, f"compiled into {folder}"


@lru_cache(maxsize=1)
def default() -> Engine:
    """The engine the planner uses: the C kernel when it can be had, else the fallback."""
    wanted = os.environ.get(ENV_ENGINE, "auto")
    if wanted not in ("auto", "c", "python"):
        raise ValueError(f"{ENV_ENGINE} must be 'auto', 'c' or 'python', not {wanted!r}")
    if wanted != "python":
        kernel, how = load_kernel()
        if kernel is not None:
            return CEngine(kernel)
        if wanted == "c":
            raise RuntimeError(f"{ENV_ENGINE}=c but the C kernel is unavailable: {how}")
    return python()


@lru_cache(maxsize=1)
def python() -> Engine:
    """The pure-Python/scipy engine (always available)."""
    from affordnav.planning.pyengine import PyEngine

    return PyEngine()


def compiled() -> Engine | None:
    """The C engine, or None where it cannot be built (tests compare it with the fallback)."""
    kernel, _ = load_kernel()
    return None if kernel is None else CEngine(kernel)


def describe() -> str:
    """One line: which engine plans, and where the kernel came from or why it is missing."""
    if os.environ.get(ENV_ENGINE) == "python":
        return f"python (forced by {ENV_ENGINE}=python)"
    kernel, how = load_kernel()
    return f"c ({how})" if kernel is not None else f"python ({how})"

"""Adversarial layouts grow about linearly: benchmarks/bench_hostile.py on small n in CI.

Each case is timed at n and 4n (interleaved, best of three, CPU seconds, the cyclic garbage
collector paused: see ``bench_hostile.measure``); the total and every stage that takes at
least a quarter of the 4n total (and 0.25 s) may grow at most MAX_RATIO (8 = 4^1.5) times.
Linear work gives ≈ 4, n log n a little more, memory-bound stages up to ≈ 6.3 while another
worker shares the caches, and a quadratic stage (the per-change occupant scan with all
objects on one cell, rdflib's literal joining) gives 16.
Sizes are small so the suite stays quick; docs/performance.md has the curves up to the
limits.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))
import bench_hostile  # noqa: E402

#: n per case: large enough that a quadratic stage would dominate its 4n run
SMALL = {"one-cell": 1000, "many-cells": 4000, "many-affordances": 1000,
         "huge-literal": 50_000, "one-line": 500}


@pytest.mark.timeout(900)
@pytest.mark.parametrize("case", sorted(bench_hostile.CASES))
def test_time_grows_about_linearly(case: str) -> None:
    small, large = bench_hostile.measure(case, SMALL[case], repeats=3)
    ratios = bench_hostile.ratios(small, large)
    assert max(ratios.values()) <= bench_hostile.MAX_RATIO, (
        f"{case}: t(4n)/t(n) {ratios} (n={SMALL[case]}: {small['total']:.2f} s, "
        f"4n: {large['total']:.2f} s)")


def test_every_case_has_a_small_size() -> None:
    assert set(SMALL) == set(bench_hostile.CASES)


def test_the_quadratic_literal_join_would_be_caught() -> None:
    """rdflib's stock RDF/XML parser (``format="xml"``) on a literal of n lines is O(n²);
    the ratio test sees it, so it would catch the parser falling back to it."""
    import time

    from rdflib import Graph

    def parse(n: int) -> float:
        body = "\n".join(["ab"] * n)
        doc = ('<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#" '
               f'xmlns:x="urn:x#"><rdf:Description rdf:about="urn:a"><x:p>{body}</x:p>'
               '</rdf:Description></rdf:RDF>').encode()
        start = time.process_time()
        Graph().parse(data=doc, format="xml")
        return time.process_time() - start

    growth = min(parse(160_000) for _ in range(2)) / min(parse(40_000) for _ in range(2))
    assert growth > bench_hostile.MAX_RATIO

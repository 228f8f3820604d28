"""RDF/XML parse: pyoxigraph's parser into rdflib's graph against rdflib's own, interleaved.

Times ``inputs.rdfxml.parse_rdfxml`` with ``parser="auto"`` (the screen, then pyoxigraph
into the graph rdflib would build: ``inputs/oxigraph_rdfxml.py``) and ``parser="rdflib"``
(the screen, then rdflib's buffered parser, the reference) on the same bytes, in CPU seconds
of this process, best of ``--repeats``, and prints the ratio. Scenes: the library example,
and ``bench_size.py``'s scene of N objects on a 300 × 300 map written as RDF/XML. Both
graphs are checked equal (``rdflib.compare``) before any number is printed.

    python benchmarks/bench_rdfxml.py                 # library, 1 000 and 10 000 objects
    python benchmarks/bench_rdfxml.py --objects 2000 --repeats 3
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

from rdflib.compare import to_isomorphic

from affordnav.inputs.rdfxml import parse_rdfxml

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))


def _scene_file(n: int, directory: Path) -> Path:
    import bench_size  # beside this script

    directory.mkdir(parents=True, exist_ok=True)
    return bench_size._write("objects", n, "owl", directory)  # noqa: SLF001


def _best(data: bytes, base: str, parser: str, repeats: int) -> float:
    best = float("inf")
    for _ in range(repeats):
        start = time.process_time()
        parse_rdfxml(data, "scene.owl", base, parser=parser)  # type: ignore[arg-type]
        best = min(best, time.process_time() - start)
    return best


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--objects", default="1000,10000",
                        help="comma-separated object counts (default 1000,10000)")
    parser.add_argument("--repeats", type=int, default=2)
    args = parser.parse_args(argv)
    print(f"# {platform.machine()} Python {platform.python_version()}, "
          f"{time.strftime('%Y-%m-%d %H:%M')}, load {os.getloadavg()[0]:.1f}")
    print(f"{'scene':<22} {'MB':>6} {'statements':>10} {'rdflib s':>9} {'auto s':>8} "
          f"{'ratio':>6}")
    with tempfile.TemporaryDirectory() as d:
        files = [("library t000", ROOT / "examples" / "library" / "scene_t000.owl")]
        files += [(f"{n} objects", _scene_file(int(n), Path(d) / n))
                  for n in args.objects.split(",") if n]
        for name, path in files:
            data, base = path.read_bytes(), path.resolve().as_uri()
            fast = parse_rdfxml(data, "scene.owl", base)
            reference = parse_rdfxml(data, "scene.owl", base, parser="rdflib")
            if to_isomorphic(fast) != to_isomorphic(reference):
                print(f"{name}: the two parsers gave different graphs", file=sys.stderr)
                return 1
            repeats = max(args.repeats, 20 if len(data) < 100_000 else 1)
            slow_s = fast_s = float("inf")
            for _ in range(2):  # interleaved
                slow_s = min(slow_s, _best(data, base, "rdflib", repeats))
                fast_s = min(fast_s, _best(data, base, "auto", repeats))
            print(f"{name:<22} {len(data) / 1e6:>6.2f} {len(reference):>10} {slow_s:>9.3f} "
                  f"{fast_s:>8.3f} {slow_s / fast_s:>5.1f}×")
    print(f"# load at the end {os.getloadavg()[0]:.1f}; CPU seconds, best of the repeats")
    return 0


if __name__ == "__main__":
    sys.exit(main())

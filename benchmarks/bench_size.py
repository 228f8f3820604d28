"""Size and load: big scenes and maps load, validate and explain; oversized inputs are refused.

Each case runs in its own subprocess (so peak RSS, ``resource.getrusage(RUSAGE_SELF)``, is the
case's own) and reports wall time per stage and the peak RSS. Cases:

- ``objects-N``: N objects (default 10 000) on a 300 × 300 map, one object every third cell
  in each direction (corridors between them), as JSON and as RDF/XML;
- ``map-S``: an S × S map (default 2000) with a wall pattern and 20 objects, as JSON rows,
  as RDF/XML occupancyRows and as a ROS map_server YAML + PGM;
- ``refuse-*``: inputs just over the documented limits (a 2001 × 2000 map in JSON and as a
  PGM, a JSON file over 64 MiB, an RDF/XML scene with more than MAX_STATEMENTS elements).

    python benchmarks/bench_size.py                 # all cases, table on stdout
    python benchmarks/bench_size.py --objects 2000 --map 1000 --json out.json

Stages: ``write`` (build and save the input, not timed as part of the pipeline), ``load``
(parse, no SHACL), ``validate`` (SHACL with pyshacl, as ``affordnav validate``/``explain``
run it), ``validate_native`` (the same shapes by ``validation``'s native engine, which
``explain(validate=True)`` uses), ``explain`` (``explain(scene, validate=False)``: ABox,
rules, candidates, cost map, baseline, counterfactuals, ranking) with the explainer's own
per-stage timings, and ``cli``: the whole ``python -m affordnav explain FILE`` command in a
subprocess of its own (read, validate, explain, write the answer), its wall time and, as
``cli_cpu_s`` and ``cli_peak_rss_mib``, its CPU time and peak RSS (``os.wait4``). A case that
exceeds ``--timeout`` seconds is reported as such.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import random
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from affordnav.validation import load

GIB = 1 << 30


def _scene_with_objects(n: int) -> Any:
    from affordnav.knowledge.base import bundled
    from affordnav.scene.model import GridMap, Heading, Robot, Scene, SceneObject, Task

    vocab = bundled().vocabulary
    types = sorted(vocab.types)
    side = 300
    while (side // 3) ** 2 < n:
        side += 30
    rng = random.Random(0)
    objects = []
    spots = [(x, y) for y in range(1, side - 1, 3) for x in range(1, side - 1, 3)]
    for i, cell in enumerate(spots[:n]):
        kind = types[i % len(types)]
        states = {a: rng.random() < 0.3 for a in vocab.types[kind].affordances}
        objects.append(SceneObject(f"{kind}_{i}", kind, (cell,), states))
    return Scene(GridMap.empty(side, side), Robot((0, 0), Heading.EAST),
                 Task((0, 0), (side - 1, side - 1), "bookshelf"), tuple(objects), 0, "objects")


def _scene_on_map(size: int, ros_map: str | None = None) -> Any:
    import numpy as np

    from affordnav.scene.model import GridMap, Heading, Robot, Scene, SceneObject, Task

    walls = np.zeros((size, size), dtype=bool)
    walls[::50, :] = True  # a wall every 50 rows, each with a door-sized gap
    walls[::50, size // 2] = False
    walls[0, :] = False
    objects = tuple(
        SceneObject(f"door_{i}", "door", ((size // 2, 50 * i),), {"openable": i % 2 == 0})
        for i in range(1, min(21, (size - 1) // 50 + 1))
    )
    return Scene(GridMap(walls, ros_map=ros_map), Robot((0, 0), Heading.SOUTH),
                 Task((0, 0), (size - 1, size - 1), "bookshelf"), objects, 0, "bigmap")


def _write(kind: str, arg: int, fmt: str, directory: Path) -> Path:
    from affordnav.scene import io
    from affordnav.scene.ros_map import write_ros_map

    if kind == "objects":
        scene = _scene_with_objects(arg)
    elif fmt == "ros":
        scene = _scene_on_map(arg, ros_map="map.yaml")
        write_ros_map(scene.map, directory / "map.yaml")
        fmt = "json"
    else:
        scene = _scene_on_map(arg)
    path = directory / f"scene.{fmt}"
    io.save(scene, path)
    return path


def _oversized(case: str, directory: Path) -> Path:
    """Inputs just past the limits, written without building them in memory."""
    from affordnav.scene.json_io import MAX_BYTES
    from affordnav.scene.owl_io import MAX_STATEMENTS
    from affordnav.scene.ros_map import MAX_CELLS

    if case == "refuse-json-map":
        path = directory / "scene.json"
        width = MAX_CELLS // 2000 + 1
        path.write_text(json.dumps({
            "format": "affordnav-scene/1", "map": {"rows": ["." * width] * 2000},
            "robot": {"cell": [0, 0]}, "task": {"start": [0, 0], "goal": [1, 1]},
            "objects": []}))
        return path
    if case == "refuse-pgm":
        (directory / "map.yaml").write_text("image: map.pgm\n")
        with (directory / "map.pgm").open("wb") as fh:
            fh.write(b"P5\n2001 2000\n255\n")
            fh.write(b"\xfe" * (2001 * 2000))
        path = directory / "scene.json"
        path.write_text(json.dumps({
            "format": "affordnav-scene/1", "map": {"ros_map": "map.yaml"},
            "robot": {"cell": [0, 0]}, "task": {"start": [0, 0], "goal": [1, 1]},
            "objects": []}))
        return path
    if case == "refuse-json-bytes":
        path = directory / "scene.json"
        with path.open("wb") as fh:
            fh.write(b'{"format": "affordnav-scene/1", "pad": "')
            fh.write(b"x" * (MAX_BYTES + 1))
            fh.write(b'"}')
        return path
    if case == "refuse-owl-elements":
        path = directory / "scene.owl"
        with path.open("wb") as fh:
            fh.write(b'<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#">')
            fh.write(b'<rdf:Description rdf:about="urn:x"/>' * (MAX_STATEMENTS + 1))
            fh.write(b"</rdf:RDF>")
        return path
    raise ValueError(case)


def run_case(case: str, arg: int, fmt: str) -> dict[str, Any]:
    """One case in this process: the stage timings and the peak RSS."""
    from affordnav.errors import AffordnavError
    from affordnav.explanation.explainer import explain
    from affordnav.scene import io
    from affordnav.scene.owl_io import scene_to_graph
    from affordnav.validation.shacl import validate

    out: dict[str, Any] = {"case": case, "format": fmt, "seconds": {}}
    with tempfile.TemporaryDirectory() as d:
        directory = Path(d)
        t = time.perf_counter()
        if case.startswith("refuse"):
            path = _oversized(case, directory)
        else:
            path = _write(case, arg, fmt, directory)
        out["seconds"]["write"] = time.perf_counter() - t
        out["file_bytes"] = path.stat().st_size
        try:
            t = time.perf_counter()
            scene = io.read(path)
            out["seconds"]["load"] = time.perf_counter() - t
            out["objects"] = len(scene.objects)
            out["cells"] = scene.map.width * scene.map.height
            t = time.perf_counter()
            load.check(scene, path.name, base_dir=path.parent)  # what the CLI runs (pyshacl)
            out["seconds"]["validate"] = time.perf_counter() - t
            t = time.perf_counter()
            native = validate(scene_to_graph(scene), path.name, base_dir=path.parent,
                              engine="native")
            out["seconds"]["validate_native"] = time.perf_counter() - t
            assert native.conforms, native.messages[:3]
            t = time.perf_counter()
            result = explain(scene, validate=False)
            out["seconds"]["explain"] = time.perf_counter() - t
            out["explain_stages"] = {k: round(v, 3) for k, v in result.timings.items()}
            out["candidates"] = len(result.candidates)
            out["status"] = result.status.value
            out.update(_cli(path))
            out["seconds"]["cli"] = out.pop("cli_wall_s")
        except AffordnavError as exc:
            out["seconds"]["refused"] = time.perf_counter() - t
            out["refused"] = str(exc).replace(str(directory) + "/", "")
    out["peak_rss_mib"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return out


def _cli(path: Path) -> dict[str, Any]:
    """``affordnav explain path`` as a user runs it: wall and CPU time, peak RSS."""
    cmd = [sys.executable, "-m", "affordnav", "explain", str(path)]
    t = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t
    code = os.waitstatus_to_exitcode(status)
    err = proc.stderr.read().decode() if proc.stderr else ""
    if code != 0:
        raise RuntimeError(f"affordnav explain exited {code}: {err.strip()[-300:]}")
    return {"cli_wall_s": wall, "cli_cpu_s": usage.ru_utime + usage.ru_stime,
            "cli_peak_rss_mib": usage.ru_maxrss / 1024}


def _child(case: str, arg: int, fmt: str, timeout: float) -> dict[str, Any]:
    cmd = [sys.executable, __file__, "--child", case, str(arg), fmt]
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return {"case": case, "format": fmt, "error": f"exceeded {timeout:.0f} s"}
    if proc.returncode != 0:
        return {"case": case, "format": fmt,
                "error": (proc.stderr.strip().splitlines() or ["?"])[-1]}
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--objects", type=int, default=10_000)
    parser.add_argument("--map", type=int, default=2000)
    parser.add_argument("--timeout", type=float, default=1800.0)
    parser.add_argument("--only", default=None, help="run only cases whose name contains this")
    parser.add_argument("--json", default=None, help="also write the results here")
    parser.add_argument("--child", nargs=3, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.child:
        case, arg, fmt = args.child
        print(json.dumps(run_case(case, int(arg), fmt)))
        return 0
    plan = [
        ("objects", args.objects, "json"), ("objects", args.objects, "owl"),
        ("map", args.map, "json"), ("map", args.map, "owl"), ("map", args.map, "ros"),
        ("refuse-json-map", 0, "json"), ("refuse-pgm", 0, "json"),
        ("refuse-json-bytes", 0, "json"), ("refuse-owl-elements", 0, "owl"),
    ]
    results = []
    print(f"# {platform.node()} {platform.machine()} {platform.python_version()}, "
          f"{time.strftime('%Y-%m-%d')}")
    for case, arg, fmt in plan:
        name = f"{case}-{arg}" if arg else case
        if args.only and args.only not in name:
            continue
        r = _child(case, arg, fmt, args.timeout)
        r["name"] = name
        results.append(r)
        secs = " ".join(f"{k} {v:.2f}s" for k, v in r.get("seconds", {}).items())
        extra = r.get("error") or r.get("refused") or (
            f"{r.get('candidates')} candidates, {r.get('status')}; {r.get('explain_stages')}")
        rss = r.get("peak_rss_mib")
        cli = ("" if "cli_cpu_s" not in r else
               f"  cli cpu {r['cli_cpu_s']:.2f}s rss {r['cli_peak_rss_mib']:.0f} MiB")
        print(f"{name:24} {fmt:5} {secs:60} "
              f"{'' if rss is None else f'{rss:7.0f} MiB'}{cli}  {extra}", flush=True)
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=2))
    over = [r for r in results if r.get("peak_rss_mib", 0) * (1 << 20) > 2 * GIB]
    return 1 if over or any("error" in r for r in results) else 0


if __name__ == "__main__":
    raise SystemExit(main())

"""``affordnav explain --rosbag BAG``: a recorded ROS 2 run in, a timeline of explanations out.

Writes one directory (``-o``, default ``<bag name>.timeline`` in the current directory),
atomically: ``timeline.json``, ``timeline.csv``, ``timeline.png`` and the per-timestep
explanations in ``--format`` (``explanations.txt``, ``explanations.json`` or one
``scenes/t<NNNNNN>.explained.owl`` per timestep). Prints the steps whose explanation changed.
Progress goes to stderr: a line updated in place on a terminal, else a line every few seconds.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any, TextIO

from affordnav.errors import SceneError, UsageError

if TYPE_CHECKING:
    from affordnav.explanation.timeline import TimelineStep

PROGRESS_EVERY = 5.0  # seconds between progress lines when stderr is not a terminal


def add_arguments(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("recorded ROS 2 runs (--rosbag, docs/rosbag.md)")
    g.add_argument("--rosbag", default=None, metavar="BAG",
                   help="explain a rosbag2 (directory, .mcap or .db3) timestep by timestep")
    g.add_argument("--topics", default=None, metavar="YAML",
                   help="topic names: map, pose, goal, objects, base_frame, goal_label")
    g.add_argument("--map-topic", default=None, metavar="TOPIC",
                   help="nav_msgs/OccupancyGrid: the map or a Nav2 costmap (/map)")
    g.add_argument("--pose-topic", default=None, metavar="TOPIC",
                   help="PoseWithCovarianceStamped, or /tf for map -> base frame (/amcl_pose)")
    g.add_argument("--goal-topic", default=None, metavar="TOPIC",
                   help="geometry_msgs/PoseStamped (/goal_pose)")
    g.add_argument("--objects-topic", default=None, metavar="TOPIC",
                   help="affordnav_msgs/SemanticObjectArray (/semantic_objects)")
    g.add_argument("--base-frame", default=None, metavar="FRAME",
                   help="the robot's TF frame with --pose-topic /tf (base_link)")
    g.add_argument("--goal-label", default=None, metavar="NAME",
                   help="what the goal is, for the sentences (goal)")
    g.add_argument("--every", type=float, default=None, metavar="SECONDS",
                   help="one timestep every SECONDS of the bag instead of one per semantic "
                   "update")
    g.add_argument("--lethal", type=int, default=None, metavar="N",
                   help="occupancy >= N is a wall (Nav2's lethal_cost_threshold, 100); "
                   "unknown (-1) is always a wall")
    g.add_argument("--costmap-costs", action="store_true",
                   help="costmap values below --lethal become base cell costs "
                   "1 + scale*v/100 (inflation keeps routes off walls)")
    g.add_argument("--costmap-scale", type=float, default=None, metavar="S",
                   help="--costmap-costs: scale of the base costs (4: ≈ Nav2 NavFn)")


#: the options that only a recorded run reads, as (option, attribute)
_ROSBAG_OPTIONS = (("--topics", "topics"), ("--map-topic", "map_topic"),
                   ("--pose-topic", "pose_topic"), ("--goal-topic", "goal_topic"),
                   ("--objects-topic", "objects_topic"), ("--base-frame", "base_frame"),
                   ("--goal-label", "goal_label"), ("--every", "every"), ("--lethal", "lethal"),
                   ("--costmap-costs", "costmap_costs"), ("--costmap-scale", "costmap_scale"))


def check_options(args: argparse.Namespace) -> None:
    """A recorded run's option without ``--rosbag`` is a usage error (exit 2), as
    ``--max-changes`` without ``--joint`` is: it would be ignored."""
    if args.rosbag is not None:
        return
    for option, name in _ROSBAG_OPTIONS:
        if getattr(args, name) not in (None, False):
            raise UsageError(option, "applies to a recorded run only; add --rosbag BAG")


def run(args: argparse.Namespace) -> int:
    from affordnav.cli import knowledge
    from affordnav.cli.formats import to_json, to_text
    from affordnav.explanation.timeline import explain_rosbag
    from affordnav.outputs.timeline import (
        rows,
        timeline_csv,
        timeline_json,
        timeline_png,
        write_directory,
    )
    from affordnav.rosbag.scenes import (
        DEFAULT_COSTMAP_SCALE,
        MAX_COSTMAP_SCALE,
        NAV2_LETHAL,
        ReadOptions,
        TooManyTicks,
    )

    args.format = args.format or "text"  # -o names the output directory, not a format
    from affordnav.rosbag.topics import Topics, read_topics

    if args.uncertain or args.joint:
        raise UsageError("--rosbag", "cannot be combined with --uncertain or --joint")
    if args.reasoner != "native":
        raise UsageError("--reasoner", "--rosbag explains with the native rules only")
    if args.every is not None and not (math.isfinite(args.every) and args.every > 0):
        raise UsageError("--every", "must be a positive number of seconds")
    lethal = NAV2_LETHAL if args.lethal is None else args.lethal
    if not 1 <= lethal <= 100:
        raise UsageError("--lethal", "must lie in 1 … 100")
    scale = DEFAULT_COSTMAP_SCALE if args.costmap_scale is None else args.costmap_scale
    if not (math.isfinite(scale) and 0 <= scale <= MAX_COSTMAP_SCALE):
        raise UsageError("--costmap-scale",
                         f"must be a finite number in 0 … {MAX_COSTMAP_SCALE:g}")
    if args.costmap_scale is not None and not args.costmap_costs:
        raise UsageError("--costmap-scale", "needs --costmap-costs")
    if args.costmap_costs and args.format == "owl":
        raise UsageError("--format owl", "the ABox has no form for base cell costs yet; use "
                         "text or json with --costmap-costs")
    bag = Path(args.rosbag)
    topics = read_topics(args.topics) if args.topics else Topics()
    topics = topics.with_overrides(
        map=args.map_topic, pose=args.pose_topic, goal=args.goal_topic,
        objects=args.objects_topic, base_frame=args.base_frame, goal_label=args.goal_label)
    read = ReadOptions(topics=topics, every=args.every, lethal=lethal,
                       costmap_costs=args.costmap_costs, costmap_scale=scale)
    out_dir = Path(args.output) if args.output else Path(f"{_stem(bag)}.timeline")

    kb = knowledge(args)
    progress = Progress(sys.stderr)
    try:
        timeline = explain_rosbag(
            bag, read, progress=progress, kb=kb, top_k=args.top, profile=args.profile,
            connectivity=args.connectivity, lam=args.lam, ranking=args.ranking, beta=args.beta,
        )
    except TooManyTicks as exc:  # worded with the option that set the period
        raise SceneError(exc.source, exc.reason_naming("--every")) from None
    progress.done()
    table = rows(timeline.steps)
    meta: dict[str, Any] = {
        "bag": str(bag), "start_ns": timeline.start_ns, "duration": timeline.duration_s,
        "timesteps": len(timeline.steps), "skipped": timeline.skipped,
        "rebuilds": timeline.rebuilds,
        "topics": {k: getattr(topics, k) for k in ("map", "pose", "goal", "objects",
                                                    "base_frame", "goal_label")},
        "every": args.every, "lethal": lethal, "costmap_costs": args.costmap_costs,
        "costmap_scale": scale if args.costmap_costs else None,
    }
    files: dict[str, bytes | Callable[[], bytes]] = {
        "timeline.json": timeline_json(table, meta).encode("utf-8"),
        "timeline.csv": timeline_csv(table).encode("utf-8"),
        "timeline.png": timeline_png(table, f"{bag.name}: {len(table)} timesteps, goal "
                                     f"{topics.goal_label!r}"),
    }
    if args.format == "json":
        entries = []
        for step, r in zip(timeline.steps, table, strict=True):
            entry = {"time": r["time"],
                     **to_json(step.explanation, f"{bag.name}@{r['time']}", kb.vocabulary),
                     "changed": step.changed, "events": list(step.events)}
            entries.append(entry)
        files["explanations.json"] = (json.dumps(entries, indent=1, ensure_ascii=False)
                                      + "\n").encode("utf-8")
    elif args.format == "text":
        parts = [f"== t={s.timestep} at {s.seconds:.3f} s"
                 + (f": {'; '.join(s.events)}" if s.events else "") + "\n"
                 + to_text(s.explanation, kb.vocabulary) + "\n" for s in timeline.steps]
        files["explanations.txt"] = "\n".join(parts).encode("utf-8")
    else:
        from affordnav.outputs.writeback import explained_rdfxml
        from affordnav.writing.catalog import CATALOG_NAME, new_catalog

        total = len(timeline.steps)

        def abox(k: int, s: TimelineStep) -> Callable[[], bytes]:
            def content() -> bytes:  # built as it is written: one ABox in memory at a time
                progress.note(f"writing the explained ABoxes: {k + 1} of {total}")
                return explained_rdfxml(s.scene, s.explanation, kb)

            return content

        for k, s in enumerate(timeline.steps):
            files[f"scenes/t{s.timestep:06d}.explained.owl"] = abox(k, s)
        # beside them, the catalog Protégé resolves their TBox import with (docs/ontology.md)
        files[f"scenes/{CATALOG_NAME}"] = new_catalog(out_dir / "scenes", kb)
    written = write_directory(out_dir, files, inputs=[bag])
    progress.done()
    for s in timeline.steps:
        if s.changed:
            said = f"{'; '.join(s.events)}. " if s.events else ""
            print(f"* {s.seconds:9.3f} s  t={s.timestep}: {said}{s.explanation.sentence}")
    print(f"{len(timeline.steps)} timesteps ({sum(s.changed for s in timeline.steps)} changed "
          f"the explanation, {timeline.rebuilds} from scratch) over {timeline.duration_s:.1f} s "
          f"of {bag.name} -> {written}/")
    return 0


def _stem(bag: Path) -> str:
    return (bag.name if bag.is_dir() else bag.stem) or "rosbag"


class Progress:
    """How far a long run has got, on stderr: in place on a terminal, else every few seconds."""

    def __init__(self, stream: TextIO, every: float = PROGRESS_EVERY) -> None:
        self.stream = stream
        self.tty = bool(getattr(stream, "isatty", lambda: False)())
        self.every = 0.2 if self.tty else every
        self.start = time.monotonic()
        self.last = self.start
        self.shown = False

    def __call__(self, done: float, total: float, steps: int) -> None:
        if done > total:  # the messages run past the duration metadata.yaml gives
            self.note(f"{steps} timesteps, {done:.1f} s of the bag (its metadata.yaml says "
                      f"{total:.1f} s)")
            return
        share = f" ({100 * done / total:.0f} %)" if total > 0 else ""
        self.note(f"{steps} timesteps, {done:.1f} of {total:.1f} s of the bag{share}")

    def note(self, what: str) -> None:
        """Show ``what`` (and the time elapsed) if the last line is old enough."""
        now = time.monotonic()
        if now - self.last < self.every:
            return
        self.last = now
        line = f"affordnav: {what}, {now - self.start:.0f} s elapsed"
        if self.tty:
            self.stream.write("\r" + line + "\x1b[K")
        else:
            self.stream.write(line + "\n")
        self.stream.flush()
        self.shown = True

    def done(self) -> None:
        if self.tty and self.shown:
            self.stream.write("\r\x1b[K")
            self.stream.flush()

"""``affordnav explain SCENE``: why the robot cannot go on, and which change would help."""

from __future__ import annotations

import argparse
import math

from affordnav.cli import COMMANDS, knowledge
from affordnav.cli.formats import to_json, to_text
from affordnav.cli.output import report
from affordnav.cli.profiles import add_profile_option
from affordnav.errors import UsageError
from affordnav.explanation.explainer import explain
from affordnav.validation import load


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "explain",
        help=COMMANDS["explain"],
        description="Reads a .owl or .json scene, plans the route, evaluates every admissible "
        "unfulfilled affordance and prints the top explanation factors.",
    )
    p.add_argument("scene", metavar="SCENE", nargs="?")
    p.add_argument("--series", default=None, metavar="DIR",
                   help="explain every scene_t*.owl/.json in DIR in order and report when "
                   "the explanation changed and why (docs/stream.md)")
    p.add_argument("--top", type=int, default=2, metavar="K", help="factors to report (2)")
    p.add_argument("--format", choices=("text", "json", "owl"), default="text")
    p.add_argument("--reasoner", choices=("native", "pellet"), default="native")
    p.add_argument("--connectivity", type=int, choices=(4, 8), default=4)
    add_profile_option(p)
    p.add_argument("--lambda", dest="lam", type=float, default=1000.0,
                   help="utility of restoring a route (Λ, 1000)")
    p.add_argument("--ranking", choices=("utility", "effort", "lexicographic"),
                   default="utility", help="candidate order: the paper's utility (default), "
                   "U - beta*effort, or effect kind then effort (docs/effort.md)")
    p.add_argument("--beta", type=float, default=1.0, metavar="B",
                   help="weight of effort in --ranking effort (1)")
    p.add_argument("--uncertain", action="store_true",
                   help="rank by expected utility over uncertain affordance states "
                   "(an:stateProbability) and hedge the sentence (docs/uncertainty.md)")
    p.add_argument("--exact-limit", type=int, default=10, metavar="N",
                   help="--uncertain: enumerate up to N uncertain states exactly (10)")
    p.add_argument("--samples", type=int, default=None, metavar="N",
                   help="--uncertain: worlds to sample beyond the limit (Hoeffding default)")
    p.add_argument("--seed", type=int, default=0, help="--uncertain: sampling seed (0)")
    from affordnav.cli import joint, rosbag

    joint.add_arguments(p)  # --joint, --max-changes, --method (docs/joint.md)
    rosbag.add_arguments(p)  # --rosbag BAG and its topics (docs/rosbag.md)
    p.add_argument("-o", "--output", default=None, metavar="OUT",
                   help="write the result here instead of stdout (owl: default "
                   "<scene>.explained.owl beside the input)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.top < 1:
        raise UsageError("--top", "must be at least 1")
    if not (math.isfinite(args.beta) and args.beta >= 0):
        raise UsageError("--beta", "must be a finite number >= 0")
    if [args.scene, args.series, args.rosbag].count(None) != 2:
        raise UsageError("SCENE", "give one of a scene file, --series DIR or --rosbag BAG")
    from affordnav.cli import joint

    joint.check_options(args)  # --max-changes or --method without --joint: exit 2
    if args.rosbag is not None:
        from affordnav.cli import rosbag

        return rosbag.run(args)
    if args.joint:
        return joint.run(args)
    if args.series is not None:
        from affordnav.cli import series

        return series.run(args)
    if args.uncertain:
        from affordnav.cli import uncertain

        return uncertain.run(args)

    kb = knowledge(args)
    loaded = load.load_input(args.scene, kb=kb, engine="native")  # one parse, validated once
    scene = loaded.scene
    result = explain(
        loaded,
        kb=kb,
        top_k=args.top,
        profile=args.profile,
        connectivity=args.connectivity,
        reasoner=args.reasoner,
        lam=args.lam,
        ranking=args.ranking,
        beta=args.beta,
    )
    from affordnav.outputs.writeback import write_explained

    return report(
        args, result, to_json, lambda r: to_text(r) + joint.hint(r, args.scene),
        lambda out, source: write_explained(scene, result, out, source, kb),
    )

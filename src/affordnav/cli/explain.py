"""``affordnav explain SCENE``: why the robot cannot go on, and which change would help."""

from __future__ import annotations

import argparse

from affordnav.cli import COMMANDS, knowledge
from affordnav.cli.formats import to_json, to_text
from affordnav.cli.options import MAX_TOP, integer_in, number_in
from affordnav.cli.output import check_output, report
from affordnav.cli.profiles import add_profile_option
from affordnav.errors import UsageError
from affordnav.explanation.explainer import explain
from affordnav.gc_pause import frozen_heap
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
    p.add_argument("--top", type=int, default=2, metavar="K",
                   help=f"factors to report (2; 1..{MAX_TOP})")
    p.add_argument("--format", choices=("text", "json", "owl"), default=None,
                   help="text, json or owl (default: what -o's suffix names, .json or "
                   ".owl/.rdf/.xml, else text)")
    p.add_argument("--reasoner", choices=("native", "pellet"), default="native")
    p.add_argument("--connectivity", type=int, choices=(4, 8), default=4)
    add_profile_option(p)
    p.add_argument("--lambda", dest="lam", type=float, default=1000.0,
                   help="utility of restoring a route (Λ, 1000; a finite number > 0)")
    p.add_argument("--ranking", choices=("utility", "effort", "lexicographic"),
                   default="utility", help="candidate order: the paper's utility (default), "
                   "U - beta*effort, or effect kind then effort (docs/effort.md)")
    p.add_argument("--beta", type=float, default=1.0, metavar="B",
                   help="weight of effort in --ranking effort (1; a finite number >= 0)")
    p.add_argument("--uncertain", action="store_true",
                   help="rank by expected utility over uncertain affordance states "
                   "(an:stateProbability) and hedge the sentence (docs/uncertainty.md)")
    p.add_argument("--exact-limit", type=int, default=None, metavar="N",
                   help="--uncertain: enumerate up to N uncertain states exactly (10; "
                   f"0..{MAX_EXACT_LIMIT})")
    p.add_argument("--samples", type=int, default=None, metavar="N",
                   help="--uncertain: worlds to sample beyond the limit (Hoeffding default; "
                   f"1..{MAX_SAMPLES})")
    p.add_argument("--seed", type=int, default=None,
                   help="--uncertain: sampling seed (0; 0..2**63-1)")
    from affordnav.cli import joint, rosbag

    joint.add_arguments(p)  # --joint, --max-changes, --method (docs/joint.md)
    rosbag.add_arguments(p)  # --rosbag BAG and its topics (docs/rosbag.md)
    p.add_argument("-o", "--output", default=None, metavar="OUT",
                   help="write the result here instead of stdout, '-' for stdout (owl: "
                   "default <scene>.explained.owl beside the input)")
    p.set_defaults(func=run)


#: ``--exact-limit``: 2**16 worlds enumerated, each with every candidate evaluated
MAX_EXACT_LIMIT = 16
#: ``--samples``: worlds drawn, each evaluated (50× the Hoeffding default at 1000 candidates)
MAX_SAMPLES = 100_000
MAX_SEED = 2**63 - 1


def check_options(args: argparse.Namespace) -> None:
    """Range-check every numeric option (a one-line UsageError naming it, exit code 2)."""
    integer_in("--top", args.top, 1, MAX_TOP)
    number_in("--lambda", args.lam, 0.0, low_open=True)
    number_in("--beta", args.beta, 0.0)
    if args.exact_limit is not None:
        integer_in("--exact-limit", args.exact_limit, 0, MAX_EXACT_LIMIT)
    if args.samples is not None:
        integer_in("--samples", args.samples, 1, MAX_SAMPLES)
    if args.seed is not None:
        integer_in("--seed", args.seed, 0, MAX_SEED)
    if not args.uncertain:  # as --max-changes without --joint: not silently ignored
        for option, value in (("--exact-limit", args.exact_limit),
                              ("--samples", args.samples), ("--seed", args.seed)):
            if value is not None:
                raise UsageError(option, "applies to an uncertain explanation only; add "
                                 "--uncertain")


def run(args: argparse.Namespace) -> int:
    check_options(args)
    if [args.scene, args.series, args.rosbag].count(None) != 2:
        raise UsageError("SCENE", "give one of a scene file, --series DIR or --rosbag BAG")
    from affordnav.cli import joint

    joint.check_options(args)  # --max-changes or --method without --joint: exit 2
    from affordnav.cli import rosbag

    rosbag.check_options(args)  # --every, --topics, ... without --rosbag: exit 2
    if args.rosbag is not None:
        return rosbag.run(args)
    if not (args.series is not None and args.format == "owl"):
        check_output(args)  # (--series --format owl: -o names a folder, cli/series.py checks it)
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
    with frozen_heap():  # the input is loaded and stays to the end: gc_pause.py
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
        from affordnav.outputs.writeback import explained_rdfxml, write_explained

        return report(
            args, result, lambda r, label: to_json(r, label, kb.vocabulary),
            lambda r: to_text(r, kb.vocabulary) + joint.hint(r, args.scene),
            lambda out, source: write_explained(scene, result, out, source, kb),
            lambda: explained_rdfxml(scene, result, kb),
        )

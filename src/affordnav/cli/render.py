"""``affordnav render SCENE -o out.png``: explain a scene (or, with ``--joint``, find the set of
changes) and draw the explanation as a PNG."""

from __future__ import annotations

import argparse
from pathlib import Path

from affordnav.cli import COMMANDS
from affordnav.cli.profiles import add_profile_option


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "render",
        help=COMMANDS["render"],
    )
    p.add_argument("scene", metavar="SCENE")
    p.add_argument("-o", "--output", default=None, metavar="OUT.png",
                   help="where to write the picture (default: <scene stem>.png beside SCENE)")
    p.add_argument("--connectivity", type=int, choices=(4, 8), default=4)
    add_profile_option(p)
    p.add_argument("--top", type=int, default=2, metavar="K",
                   help="number of factors to report (the top one is drawn)")
    from affordnav.cli import joint

    joint.add_arguments(p)  # --joint: draw the route after the smallest set of changes
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from affordnav.cli import joint, knowledge
    from affordnav.errors import UsageError
    from affordnav.explanation.explainer import explain
    from affordnav.explanation.joint import JointExplanation, explain_joint
    from affordnav.explanation.result import Explanation
    from affordnav.outputs.atomic import refuse_inputs
    from affordnav.outputs.render import render
    from affordnav.validation import load

    if args.top < 1:
        raise UsageError("--top", "must be at least 1")  # a usage error: exit 2, not 3
    joint.check_options(args)  # --max-changes or --method without --joint: exit 2
    source = Path(args.scene)
    target = Path(args.output) if args.output else source.with_suffix(".png")
    refuse_inputs(target, [source])
    kb = knowledge(args)
    loaded = load.load_input(source, kb=kb, engine="native")  # one parse, validated once
    result: Explanation | JointExplanation
    if args.joint:
        result = explain_joint(loaded, kb=kb, profile=args.profile,
                               connectivity=args.connectivity,
                               max_changes=args.max_changes or joint.DEFAULT_MAX_CHANGES,
                               method=joint.method(args))
    else:
        result = explain(loaded, kb=kb, top_k=args.top, profile=args.profile,
                         connectivity=args.connectivity)
    written = render(loaded.scene, result, target, kb=kb)
    print(result.sentence)
    print(f"{source} -> {written}")
    return 0

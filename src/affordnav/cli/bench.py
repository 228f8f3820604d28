"""``affordnav bench``: the paper's benchmark and ours (main, clutter, noise, varied)."""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any, TextIO

from affordnav.bench.experiments import EXPERIMENTS, PIPELINES, BenchResults
from affordnav.bench.outputs import (
    method_summaries,
    oracle_summaries,
    prepare_out_dir,
    reference_summary,
    write_all,
)
from affordnav.bench.profiles import PROFILES, get_profile
from affordnav.bench.runner import default_jobs, max_jobs, run
from affordnav.bench.varied import MAX_SIZE, MIN_SIZE
from affordnav.cli import COMMANDS, knowledge
from affordnav.cli.options import integer_in

#: ``--seeds``: each seed's results stay in memory until the files are written (≈ 5 KiB per
#: seed with every experiment); 100 000 seeds keep a run well inside the 2 GiB bound
MAX_SEEDS = 100_000


def register(subparsers: Any) -> None:
    p = subparsers.add_parser(
        "bench",
        help=COMMANDS["bench"],
        description="Run the procedural benchmark (seeds 0..N-1) and write the reference's "
        "CSV/JSON files, our extra files (oracle ground truth, varied maps) and PNG plots "
        "into --out. 'all' runs main, clutter, noise and varied.",
    )
    p.add_argument("--experiment", type=experiment_list, default=EXPERIMENTS,
                   metavar="{" + ",".join((*EXPERIMENTS, "all")) + "}",
                   help="one experiment, a comma-separated list (main,clutter,noise) or "
                   "'all' (default)")
    p.add_argument("--profile", choices=tuple(PROFILES), default="paper",
                   help="paper (the reference, quirks kept), affordnav (quirks fixed), or a "
                   "paper+<fix> variant")
    p.add_argument("--pipeline", choices=PIPELINES, default="fast",
                   help="fast: in-memory reasoning; ontology: every environment through "
                   "explain() (ABox, SHACL, rules, SPARQL, planner); same results")
    p.add_argument("--out", required=True, help="output directory (created)")
    p.add_argument("--seeds", type=int, default=1000,
                   help=f"number of seeds, 0..N-1 (1000; 1..{MAX_SEEDS})")
    p.add_argument("--jobs", type=int, default=None,
                   help="worker processes (all cores; at most two per core)")
    p.add_argument("--method", choices=("fast", "brute"), default="fast",
                   help="counterfactual evaluator (same numbers; fast is quicker)")
    p.add_argument("--no-oracle", action="store_true",
                   help="skip the independent oracle on main/clutter/noise (varied needs it)")
    p.add_argument("--no-shacl", action="store_true",
                   help="ontology pipeline without SHACL validation (same numbers, faster)")
    p.add_argument("--max-size", type=int, default=MAX_SIZE,
                   help=f"largest varied map side ({MIN_SIZE}..{MAX_SIZE}; default {MAX_SIZE})")
    p.add_argument("--dask", metavar="ADDRESS", default=None,
                   help="run the seeds on the Dask distributed scheduler at ADDRESS "
                   "(tcp://host:port; needs the 'dask' extra); --jobs is then ignored")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG figures")
    p.set_defaults(func=run_command)


def experiment_list(text: str) -> tuple[str, ...]:
    """``--experiment``'s value: ``all``, one experiment or a comma-separated list of them."""
    names = [n.strip() for n in text.split(",") if n.strip()]
    if names == ["all"]:
        return EXPERIMENTS
    unknown = [n for n in names if n not in EXPERIMENTS]
    if unknown or not names:
        raise argparse.ArgumentTypeError(
            f"unknown experiment {', '.join(unknown) or repr(text)}; choose from "
            f"{', '.join(EXPERIMENTS)} or all")
    return tuple(e for e in EXPERIMENTS if e in names)


#: seconds between two progress lines when stderr is not a terminal (a log, a pipe)
PROGRESS_EVERY_S = 5.0


def progress_reporter(start: float, stream: TextIO, tty: bool | None = None,
                      every: float = PROGRESS_EVERY_S) -> Callable[[int, int], None]:
    """``progress(done, total)`` for the runner: on a terminal one line rewritten in place;
    otherwise (piped, redirected) a full line at most every ``every`` seconds, and one when
    the last seed is done, so a long run is never silent."""
    tty = stream.isatty() if tty is None else tty
    last = [start]

    def report(done: int, total: int) -> None:
        now = time.monotonic()
        elapsed = max(now - start, 1e-9)
        rate = done / elapsed
        left = (total - done) / rate if rate > 0 else math.inf
        text = (f"bench: {done}/{total} seeds ({rate:.0f}/s, {elapsed:.0f} s"
                + (f", ~{left:.0f} s left)" if done < total and math.isfinite(left) else ")"))
        if tty:
            print("\r" + text, end="\n" if done == total else "", file=stream, flush=True)
        elif done == total or now - last[0] >= every:
            last[0] = now
            print(text, file=stream, flush=True)

    return report


def _f(v: float | None, digits: int = 4) -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "-"
    return f"{v:.{digits}f}"


def format_table(results: BenchResults) -> str:
    """The summary table printed at the end of a run."""
    lines = []
    if "main" in results.experiments:
        ref = reference_summary(results)
        lines.append("main experiment (reference summary.json keys)")
        for k, v in ref.items():
            lines.append(f"  {k:<36} {v if isinstance(v, int) else _f(v)}")
        lines.append("")
    head = (f"{'experiment':<8} {'level':>5} {'method':<16} {'n_gt':>5} {'P@2':>7} {'R@2':>7} "
            f"{'n_inf':>5} {'rec@1':>7} {'rec@2':>7} {'U(top)':>8} {'gain_f':>7}")
    lines += [head, "-" * len(head)]
    for exp, level, s in method_summaries(results):
        lines.append(
            f"{exp:<8} {'' if level is None else f'{level:g}':>5} {s.method:<16} "
            f"{s.num_with_gt:>5} {_f(s.precision_at_2):>7} {_f(s.recall_at_2):>7} "
            f"{s.num_infeasible:>5} {_f(s.recovery_top1):>7} {_f(s.recovery_top2):>7} "
            f"{_f(s.mean_top_utility, 2):>8} {_f(s.mean_top_gain_feasible, 3):>7}"
        )
    lines.append("n_gt: envs with ground truth; rec@k: share of infeasible envs whose top-k "
                 "factor restores a route; U(top): mean utility of the top factor; gain_f: "
                 "mean cost saved by it on feasible envs")
    judged = oracle_summaries(results)
    if judged:
        lines.append("")
        lines.append("against the independent oracle (GT = single changes reaching the best "
                     "reachable cost; pairs where no single change restores)")
        head = (f"{'experiment':<8} {'level':>5} {'method':<16} {'n_gt':>5} {'P@2':>7} "
                f"{'R@2':>7} {'opt@1':>7} {'rec@1':>7} {'rec@2':>7} {'U(top)':>8} "
                f"{'U*':>8} {'pos':>5} {'n_pair':>6} {'jhit':>6} {'jrest':>6}")
        lines += [head, "-" * len(head)]
        for exp, level, o in judged:
            lines.append(
                f"{exp:<8} {'' if level is None else f'{level:g}':>5} {o.method:<16} "
                f"{o.num_with_gt:>5} {_f(o.precision_at_2):>7} {_f(o.recall_at_2):>7} "
                f"{_f(o.top1_optimal):>7} {_f(o.recovery_top1):>7} {_f(o.recovery_top2):>7} "
                f"{_f(o.mean_top_utility, 2):>8} {_f(o.mean_best_utility, 2):>8} "
                f"{_f(o.mean_oracle_positive, 2):>5} {o.num_pair_restorable:>6} "
                f"{_f(o.joint_hit_rate, 3):>6} {_f(o.joint_restore_rate, 3):>6}"
            )
        lines.append("opt@1: top factor among the oracle's best; U*: best single-change U; "
                     "pos: oracle's positive changes per env; n_pair: envs where only a pair "
                     "restores; jhit/jrest: the method's pair is an oracle-best pair / restores")
    return "\n".join(lines)


def run_command(args: argparse.Namespace) -> int:
    integer_in("--seeds", args.seeds, 1, MAX_SEEDS)
    if args.jobs is not None:
        integer_in("--jobs", args.jobs, 1, max_jobs())
    integer_in("--max-size", args.max_size, MIN_SIZE, MAX_SIZE)
    if args.dask:
        from affordnav.bench.dask_runner import check_address

        check_address(args.dask)
    kb = knowledge(args)  # a bad TBox is reported before the long run
    get_profile(args.profile, kb)
    out = prepare_out_dir(Path(args.out))  # refuse a bad --out before the long run
    experiments = args.experiment
    jobs = args.jobs or default_jobs()
    start = time.monotonic()
    progress = progress_reporter(start, sys.stderr)
    seeds = range(args.seeds)
    if args.dask:
        from affordnav.bench.dask_runner import run_dask

        results = run_dask(seeds, experiments, args.profile, address=args.dask,
                           method=args.method, pipeline=args.pipeline, shacl=not args.no_shacl,
                           oracle=not args.no_oracle, max_size=args.max_size,
                           progress=progress, kb=kb)
        where = f"dask {args.dask}"
    else:
        results = run(seeds, experiments, args.profile, jobs=jobs, method=args.method,
                      pipeline=args.pipeline, shacl=not args.no_shacl,
                      oracle=not args.no_oracle, max_size=args.max_size, progress=progress,
                      kb=kb)
        where = f"{jobs} jobs"
    plots: dict[str, bytes] = {}
    if not args.no_plots:
        from affordnav.bench.plots import render_plots  # matplotlib: only when drawing

        plots = render_plots(results, 1 if args.dask else jobs)
    written = write_all(results, out, plots)
    print(format_table(results))
    print(f"\n{len(written)} files written to {out} ({args.seeds} seeds, {args.profile} "
          f"profile, {args.pipeline} pipeline, {where}, {time.monotonic() - start:.1f} s)")
    return 0

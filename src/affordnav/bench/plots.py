"""PNG figures of a benchmark run: P/R bars, clutter and noise curves, feasibility recovery,
and, judged by the independent oracle, retrieval/recovery bars and joint explanations.

Each function returns PNG bytes (the caller writes them atomically). Figures are built as
bare ``matplotlib.figure.Figure`` objects, without pyplot, so no backend or global state is
touched and no display is needed.
"""

from __future__ import annotations

import io
import multiprocessing
from collections.abc import Callable

from matplotlib.figure import Figure

from affordnav.bench.experiments import METHODS, BenchResults
from affordnav.bench.methods import BASELINE, ONTOLOGY
from affordnav.bench.metrics import (
    MethodSummary,
    OracleSummary,
    Outcome,
    summarize,
    summarize_oracle,
)
from affordnav.bench.outputs import oracle_summaries
from affordnav.bench.pool import worker_pool

LABELS = {ONTOLOGY: "ontology-guided", BASELINE: "semantic-only baseline"}
COLOURS = {ONTOLOGY: "#1f77b4", BASELINE: "#ff7f0e"}


def _png(fig: Figure) -> bytes:
    buf = io.BytesIO()
    fig.tight_layout()
    fig.savefig(buf, format="png", dpi=150)
    return buf.getvalue()


def _summaries(outcomes: tuple[Outcome, ...]) -> dict[str, MethodSummary]:
    return {m: summarize(m, [o for o in outcomes if o.method == m]) for m in METHODS}


def _bars(
    groups: list[str], values: dict[str, list[float]], title: str, ylabel: str, note: str
) -> bytes:
    fig = Figure(figsize=(6.4, 4.2))
    ax = fig.subplots()
    width = 0.38
    for i, m in enumerate((ONTOLOGY, BASELINE)):
        xs = [g + (i - 0.5) * width for g in range(len(groups))]
        bars = ax.bar(xs, values[m], width, label=LABELS[m], color=COLOURS[m])
        ax.bar_label(bars, fmt="%.3f", padding=2, fontsize=8)
    ax.set_xticks(range(len(groups)), groups)
    ax.set_ylim(0, 1.22)
    ax.set_ylabel(ylabel)
    ax.set_title(f"{title}\n{note}", fontsize=10)
    ax.legend(loc="upper center", ncol=2, fontsize=8)
    return _png(fig)


def precision_recall_bars(results: BenchResults) -> bytes:
    """Main experiment: mean P@2 and R@2 of both methods over the environments with GT."""
    s = _summaries(results.main)
    n = s[ONTOLOGY].num_with_gt
    return _bars(
        ["Precision@2", "Recall@2"],
        {m: [s[m].precision_at_2, s[m].recall_at_2] for m in METHODS},
        "Explanation factor retrieval (main experiment)",
        "mean score",
        f"{n} environments with non-empty ground truth",
    )


def recovery_bars(results: BenchResults) -> bytes:
    """Main experiment: share of infeasible envs whose top-1 / top-2 factor restores a route."""
    s = _summaries(results.main)
    n = s[ONTOLOGY].num_infeasible
    return _bars(
        ["top-1 factor", "top-2 factors"],
        {m: [s[m].recovery_top1, s[m].recovery_top2] for m in METHODS},
        "Feasibility recovery (main experiment)",
        "share of infeasible environments",
        f"{n} infeasible environments; a factor counts when applied alone",
    )


def _curves(
    groups: dict[float, tuple[Outcome, ...]],
    methods: tuple[str, ...],
    xlabel: str,
    title: str,
    extra: Callable[[MethodSummary], float] | None = None,
    extra_label: str = "",
) -> bytes:
    levels = sorted(groups)
    summaries = {lv: _summaries(groups[lv]) for lv in levels}
    fig = Figure(figsize=(9.0, 4.2))
    ax = fig.subplots()
    for m in methods:
        p = [summaries[lv][m].precision_at_2 for lv in levels]
        r = [summaries[lv][m].recall_at_2 for lv in levels]
        ax.plot(levels, p, "o-", color=COLOURS[m], label=f"{LABELS[m]}: Precision@2")
        ax.plot(levels, r, "s--", color=COLOURS[m], label=f"{LABELS[m]}: Recall@2")
        if extra is not None:
            e = [extra(summaries[lv][m]) for lv in levels]
            ax.plot(levels, e, "^:", color=COLOURS[m], label=f"{LABELS[m]}: {extra_label}")
    counts = ", ".join(f"{summaries[lv][methods[0]].num_with_gt}" for lv in levels)
    ax.set_xticks(levels)
    ax.set_ylim(0, 1.05)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("score")
    ax.set_title(f"{title}\nenvironments with ground truth per level: {counts}", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return _png(fig)


def clutter_curves(results: BenchResults) -> bytes:
    """P@2, R@2 and top-1 feasibility recovery against the number of extra distractors."""
    return _curves(results.clutter, (ONTOLOGY, BASELINE), "extra distractors",
                   "Robustness to semantic clutter",
                   extra=lambda s: s.recovery_top1, extra_label="top-1 recovery")


def noise_curves(results: BenchResults) -> bytes:
    """Ontology-guided P@2, R@2 and top-1 recovery against the missing-affordance rate."""
    return _curves(results.noise, (ONTOLOGY,), "missing-affordance rate",
                   "Robustness to incomplete ontology knowledge",
                   extra=lambda s: s.recovery_top1, extra_label="top-1 recovery (clean world)")


def _oracle_by(results: BenchResults) -> dict[str, dict[str, OracleSummary]]:
    """experiment → method → oracle summary, for the unlevelled experiments (main, varied)."""
    out: dict[str, dict[str, OracleSummary]] = {}
    for exp, lvl, s in oracle_summaries(results):
        if lvl is None:
            out.setdefault(exp, {})[s.method] = s
    return out


def oracle_bars(results: BenchResults, experiment: str) -> bytes:
    """P@2, R@2, top-1 optimal and recovery against the oracle's ground truth."""
    s = _oracle_by(results)[experiment]
    n, inf = s[ONTOLOGY].num_with_gt, s[ONTOLOGY].num_infeasible
    return _bars(
        ["Precision@2", "Recall@2", "top-1 optimal", "recovery@1", "recovery@2"],
        {m: [s[m].precision_at_2, s[m].recall_at_2, s[m].top1_optimal, s[m].recovery_top1,
             s[m].recovery_top2] for m in METHODS},
        f"Against the independent oracle ({experiment}, {results.profile} profile)",
        "share",
        f"{n} envs with oracle GT (P, R, top-1); {inf} infeasible envs (recovery)",
    )


def joint_bars(results: BenchResults) -> bytes:
    """Per experiment: share of pair-needing envs where the method's pair is oracle-best."""
    by = _oracle_by(results)
    exps = [e for e in ("main", "varied") if e in by and by[e][ONTOLOGY].num_pair_restorable]
    exps = exps or [e for e in ("main", "varied") if e in by]
    groups = [f"{e}\n({by[e][ONTOLOGY].num_pair_restorable} envs)" for e in exps]
    return _bars(
        groups,
        {m: [_zero(by[e][m].joint_hit_rate) for e in exps] for m in METHODS},
        f"Joint explanations against the pair oracle ({results.profile} profile)",
        "share with an oracle-best pair",
        "envs without a route where no single change restores one but a pair does",
    )


SIZE_BINS: tuple[tuple[int, int], ...] = ((24, 60), (61, 100), (101, 150), (151, 200))


def varied_by_size(results: BenchResults) -> bytes:
    """Varied maps: oracle P@2 and top-1 recovery of both methods per map-size bin."""
    size = {c.seed: c.size for c in results.varied_cases}
    bins = [b for b in SIZE_BINS if any(b[0] <= v <= b[1] for v in size.values())]
    fig = Figure(figsize=(7.2, 4.2))
    ax = fig.subplots()
    for m in METHODS:
        per = [summarize_oracle(m, [o for o in results.varied if o.method == m
                                    and lo <= size[o.seed] <= hi]) for lo, hi in bins]
        xs = range(len(bins))
        ax.plot(xs, [s.precision_at_2 for s in per], "o-", color=COLOURS[m],
                label=f"{LABELS[m]}: P@2")
        ax.plot(xs, [s.recovery_top1 for s in per], "^:", color=COLOURS[m],
                label=f"{LABELS[m]}: top-1 recovery")
    counts = [sum(lo <= v <= hi for v in size.values()) for lo, hi in bins]
    ax.set_xticks(range(len(bins)), [f"{lo}–{hi}\n({n} maps)" for (lo, hi), n in
                                     zip(bins, counts, strict=True)])
    ax.set_ylim(0, 1.05)
    ax.set_xlabel("map side (cells)")
    ax.set_ylabel("score (against the oracle)")
    ax.set_title(f"Varied maps by size ({results.profile} profile)", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower left")
    return _png(fig)


def _zero(v: float) -> float:
    return 0.0 if v != v else v  # NaN (no such envs) plots as 0


def figures(results: BenchResults) -> list[tuple[str, Callable[[BenchResults], bytes]]]:
    """(file name, drawing function) of every figure the run's experiments allow."""
    out: list[tuple[str, Callable[[BenchResults], bytes]]] = []
    judged = _oracle_by(results)
    for exp in ("main", "varied"):
        if exp in judged:
            out.append((f"oracle_{exp}.png",
                        lambda r, exp=exp: oracle_bars(r, exp)))  # type: ignore[misc]
    if judged:
        out.append(("joint_explanations.png", joint_bars))
    if results.varied_cases:
        out.append(("varied_by_size.png", varied_by_size))
    if "main" in results.experiments:
        out.append(("precision_recall_barplot.png", precision_recall_bars))
        out.append(("feasibility_recovery.png", recovery_bars))
    if "clutter" in results.experiments:
        out.append(("distractor_robustness.png", clutter_curves))
    if "noise" in results.experiments:
        out.append(("ontology_noise_robustness.png", noise_curves))
    return out


def render_plots(results: BenchResults, jobs: int = 1) -> dict[str, bytes]:
    """File name → PNG bytes for every figure the run's experiments allow.

    With ``jobs`` > 1 (and where processes can be forked) the figures are drawn by up to
    ``jobs`` forked processes, which see ``results`` without pickling it; the PNGs are the
    same bytes as drawn here.
    """
    todo = figures(results)
    if jobs > 1 and len(todo) > 1 and "fork" in multiprocessing.get_all_start_methods():
        _SHARED.append((results, todo))
        try:
            with worker_pool(min(jobs, len(todo))) as pool:  # forked: stops at once on Ctrl-C
                pngs = pool.map(_draw, range(len(todo)))
        finally:
            _SHARED.clear()
        return {name: png for (name, _draw_it), png in zip(todo, pngs, strict=True)}
    return {name: draw(results) for name, draw in todo}


#: what a forked drawing process draws from (set only while ``render_plots`` runs)
_SHARED: list[tuple[BenchResults, list[tuple[str, Callable[[BenchResults], bytes]]]]] = []


def _draw(index: int) -> bytes:
    results, todo = _SHARED[0]
    return todo[index][1](results)

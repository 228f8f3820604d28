"""Result files: the reference's CSV/JSON (same names, columns, row order, number format) and ours.

Reference files (byte-compatible with the published ones where our numbers agree):
``benchmark_cases.csv``, ``method_comparison.csv``, ``distractor_robustness_results.csv``,
``distractor_robustness_summary.csv``, ``ontology_noise_results.csv``,
``ontology_noise_summary.csv`` and ``summary.json`` (the reference keys first, then ours).
Our additions go to extra files: ``benchmark_cases_extended.csv``, ``method_outcomes.csv``
(every environment, both methods, every experiment) and ``metrics_summary.csv``; judged by
the independent oracle: ``oracle_outcomes.csv`` and ``oracle_summary.csv``; the varied maps:
``varied_cases.csv``. ``summary.json`` gains the keys ``oracle`` and ``varied``.

Numbers are written as pandas ``to_csv`` writes them: floats by ``repr`` (``inf``, ``28.0``,
``0.3333333333333333``), integers plain. All files of a run are written by the package's one
atomic writer in one commit (``writing/atomic.write_files``): each to a temporary file beside
its target, fsynced, then renamed with Ctrl-C held back, so an interrupted run leaves the
previous files (or the complete new set), never a mixture; modes honour the umask.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import asdict
from operator import attrgetter
from pathlib import Path
from typing import TypeVar

import numpy as np

from affordnav.bench.experiments import METHODS, BenchResults
from affordnav.bench.methods import BASELINE, ONTOLOGY
from affordnav.bench.metrics import (
    MethodSummary,
    OracleOutcome,
    OracleSummary,
    Outcome,
    mean,
    summarize,
    summarize_oracle,
)
from affordnav.errors import OutputError
from affordnav.gc_pause import paused_gc
from affordnav.writing.atomic import write_files

CASE_COLUMNS = (
    "seed", "base_cost", "base_feasible", "num_positive_candidates", "top_delta", "gt_size",
    "example_explanation",
)
CASE_EXTRA_COLUMNS = ("top_object", "top_affordance", "top_hypothetical_cost")
SUMMARY_KEYS = (
    "num_envs", "finite_base_fraction", "cases_with_ground_truth_fraction",
    "mean_positive_candidates", "mean_top_delta_positive_cases", "ontology_precision_at_2",
    "ontology_recall_at_2", "baseline_precision_at_2", "baseline_recall_at_2",
)
_PREFIX = {ONTOLOGY: "ontology", BASELINE: "baseline"}
#: pandas' groupby order of the method names in the reference's summary CSVs
_SUMMARY_METHOD_ORDER = tuple(sorted(METHODS))

Cell = str | int | float | bool | None
T = TypeVar("T")


def _fmt(value: Cell) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return str(int(value))
    if isinstance(value, float):
        return repr(value)
    return str(value)


def _quoted(s: str) -> str:
    if '"' in s or "," in s or "\n" in s:
        return '"' + s.replace('"', '""') + '"'
    return s


def _field(v: Cell) -> str:
    return _quoted(_fmt(v))


#: the formatter of each exact cell type (``_field`` for anything else): one dict look-up per
#: cell, since the oracle's file alone has some 400 000 cells
_FIELD = {float: repr, int: str, bool: lambda v: "1" if v else "0",
          type(None): lambda v: "", str: _quoted}


_BOOL_OR_NONE = {True: "1", False: "0", None: ""}
_SPECIAL = ('"', ",", "\n")


def _column(values: Sequence[Cell]) -> Iterable[str]:
    """One column's fields: a column of one exact type (or one type and ``None``) formats in
    one pass; anything else cell by cell."""
    kinds = set(map(type, values))
    none = type(None)
    if kinds <= {float, none}:
        return map(repr, values) if none not in kinds else [
            "" if v is None else repr(v) for v in values]
    if kinds <= {int, none}:
        return map(str, values) if none not in kinds else [
            "" if v is None else str(v) for v in values]
    if kinds <= {bool, none}:  # only bools and None: True/False cannot meet 1/0 here
        return map(_BOOL_OR_NONE.__getitem__, values)  # type: ignore[arg-type]
    if kinds == {str}:
        texts: Sequence[str] = values  # type: ignore[assignment]
        joined = "".join(texts)
        if not any(c in joined for c in _SPECIAL):
            return texts
        return map(_quoted, texts)
    get = _FIELD.get
    return [get(type(v), _field)(v) for v in values]  # type: ignore[operator]


def csv_text(header: Sequence[str], rows: Iterable[Sequence[Cell]]) -> str:
    """CSV as the reference writes it: commas, ``\n``, quoting only where a field needs it."""
    table = list(rows)
    if not table:
        return ",".join(header) + "\n"
    return csv_columns(header, list(zip(*table, strict=True)))


def csv_columns(header: Sequence[str], columns: Sequence[Sequence[Cell]]) -> str:
    """:func:`csv_text` of a table given column by column (all of one length)."""
    lines = [",".join(header)]
    if columns and columns[0]:
        lines.extend(map(",".join, zip(*map(_column, columns), strict=True)))
    return "\n".join(lines) + "\n"


def prepare_out_dir(out: Path) -> Path:
    """Create ``out`` (and parents); refuse a path that exists and is not a directory."""
    if out.exists() and not out.is_dir():
        raise OutputError(str(out), "exists and is not a directory")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(str(out), exc.strerror or str(exc)) from exc
    return out


def _gt_rows(outcomes: Iterable[Outcome]) -> list[Outcome]:
    return [o for o in outcomes if o.precision is not None]


def _pr_mean(outcomes: Sequence[Outcome], method: str) -> tuple[float, float]:
    """P/R means as in the reference's summary CSVs (pandas groupby: compensated sum = fsum)."""
    s = summarize(method, [o for o in outcomes if o.method == method])
    return s.precision_at_2, s.recall_at_2


def _series_mean(values: Iterable[float]) -> float:
    """A mean as pandas ``Series.mean`` computes it (numpy's pairwise sum), for ``summary.json``."""
    arr = np.fromiter(values, dtype=np.float64)
    return float(arr.mean()) if arr.size else math.nan


def _pr_series_mean(outcomes: Sequence[Outcome], method: str) -> tuple[float, float]:
    scored = [o for o in outcomes if o.method == method and o.precision is not None]
    return (
        _series_mean(o.precision for o in scored if o.precision is not None),
        _series_mean(o.recall for o in scored if o.recall is not None),
    )


def reference_summary(results: BenchResults) -> dict[str, float | int]:
    """``summary.json``'s reference keys, computed from our main run."""
    cases = results.cases
    n = len(cases)
    op, orec = _pr_series_mean(results.main, ONTOLOGY)
    bp, brec = _pr_series_mean(results.main, BASELINE)
    return {
        "num_envs": n,
        "finite_base_fraction": _series_mean(float(c.base_feasible == 1) for c in cases),
        "cases_with_ground_truth_fraction": _series_mean(float(c.gt_size > 0) for c in cases),
        "mean_positive_candidates": _series_mean(float(c.num_positive_candidates) for c in cases),
        "mean_top_delta_positive_cases": _series_mean(
            c.top_delta for c in cases if c.top_delta > 0
        ),
        "ontology_precision_at_2": op,
        "ontology_recall_at_2": orec,
        "baseline_precision_at_2": bp,
        "baseline_recall_at_2": brec,
    }


_SUMMARIES: dict[tuple[str, int], tuple[BenchResults, list[object]]] = {}


def _once(kind: str, results: BenchResults, compute: Callable[[], list[T]]) -> list[T]:
    """``compute()`` once per results object (the files, summary.json and the CLI's table all
    read the same summaries)."""
    key = (kind, id(results))
    hit = _SUMMARIES.get(key)
    if hit is None or hit[0] is not results:
        if len(_SUMMARIES) > 8:
            _SUMMARIES.clear()
        hit = _SUMMARIES[key] = (results, list(compute()))
    return list(hit[1])  # type: ignore[arg-type]


def method_summaries(results: BenchResults) -> list[tuple[str, float | None, MethodSummary]]:
    """(experiment, level, summary) for every experiment, level and method that ran."""
    return _once("method", results, lambda: _method_summaries(results))


def _method_summaries(results: BenchResults) -> list[tuple[str, float | None, MethodSummary]]:
    out: list[tuple[str, float | None, MethodSummary]] = []
    if "main" in results.experiments:
        out += [("main", None, summarize(m, [o for o in results.main if o.method == m]))
                for m in METHODS]
    for name, groups in (("clutter", results.clutter), ("noise", results.noise)):
        for level, outs in groups.items():
            out += [(name, level, summarize(m, [o for o in outs if o.method == m]))
                    for m in METHODS]
    return out


def oracle_groups(
    results: BenchResults,
) -> list[tuple[str, float | None, tuple[OracleOutcome, ...]]]:
    """(experiment, level, oracle outcomes) for every experiment and level judged by the oracle."""
    groups: list[tuple[str, float | None, tuple[OracleOutcome, ...]]] = []
    if results.main_oracle:
        groups.append(("main", None, results.main_oracle))
    for name, by_level in (("clutter", results.clutter_oracle), ("noise", results.noise_oracle)):
        groups += [(name, lv, outs) for lv, outs in sorted((by_level or {}).items())]
    if results.varied:
        groups.append(("varied", None, results.varied))
    return groups


def oracle_summaries(results: BenchResults) -> list[tuple[str, float | None, OracleSummary]]:
    """(experiment, level, oracle summary) for every judged experiment, level and method."""
    return _once("oracle", results, lambda: _oracle_summaries(results))


def _oracle_summaries(results: BenchResults) -> list[tuple[str, float | None, OracleSummary]]:
    return [
        (exp, lvl, summarize_oracle(m, [o for o in outs if o.method == m]))
        for exp, lvl, outs in oracle_groups(results)
        for m in METHODS
    ]


def _json_number(v: float | int) -> float | int | None:
    return None if isinstance(v, float) and not math.isfinite(v) else v


def full_summary(results: BenchResults) -> dict[str, object]:
    """The reference keys first, then our metrics (recovery, top utility, candidates)."""
    summary: dict[str, object] = {}
    if "main" in results.experiments:
        summary.update({k: _json_number(v) for k, v in reference_summary(results).items()})
        for _exp, _lvl, s in (t for t in method_summaries(results) if t[0] == "main"):
            p = _PREFIX[s.method]
            summary[f"{p}_feasibility_recovery_top1"] = _json_number(s.recovery_top1)
            summary[f"{p}_feasibility_recovery_top2"] = _json_number(s.recovery_top2)
            summary[f"{p}_mean_top_utility"] = _json_number(s.mean_top_utility)
            summary[f"{p}_mean_top_gain_feasible"] = _json_number(s.mean_top_gain_feasible)
        summary["num_infeasible_envs"] = sum(c.base_feasible == 0 for c in results.cases)
        hist: dict[str, int] = {}
        for c in results.cases:
            key = str(c.num_positive_candidates)
            hist[key] = hist.get(key, 0) + 1
        summary["positive_candidates_histogram"] = dict(
            sorted(hist.items(), key=lambda t: int(t[0]))
        )
    summary["profile"] = results.profile
    summary["pipeline"] = results.pipeline
    summary["experiments"] = list(results.experiments)
    summary["num_seeds"] = len(results.seeds)
    summary["by_experiment"] = [
        {"experiment": e, "level": lvl}
        | {k: _json_number(v) if isinstance(v, float) else v for k, v in asdict(s).items()}
        for e, lvl, s in method_summaries(results)
    ]
    summary["oracle"] = [
        {"experiment": e, "level": lvl}
        | {k: _json_number(v) if isinstance(v, float) else v for k, v in asdict(s).items()}
        for e, lvl, s in oracle_summaries(results)
    ]
    if results.varied_cases:
        cats: dict[str, int] = {}
        for v in results.varied_cases:
            cats[v.category] = cats.get(v.category, 0) + 1
        sizes = [v.size for v in results.varied_cases]
        summary["varied"] = {
            "num_envs": len(results.varied_cases),
            "categories": dict(sorted(cats.items())),
            "size_min": min(sizes),
            "size_max": max(sizes),
            "mean_objects": mean(float(v.num_objects) for v in results.varied_cases),
            "mean_candidates": mean(float(v.num_candidates) for v in results.varied_cases),
        }
    return summary


ORACLE_COLUMNS = (
    "seed", "method", "gt_size", "precision", "recall", "base_feasible", "num_predicted",
    "top_utility", "best_utility", "top1_optimal", "restores_top1", "restores_top2",
    "oracle_positive", "needs_pair", "pair_gt_size", "joint_size", "joint_hit",
    "joint_restores",
)
VARIED_COLUMNS = (
    "seed", "size", "num_objects", "num_candidates", "base_cost", "best_single_cost",
    "best_pair_cost", "category", "top_object", "top_affordance", "top_hypothetical_cost",
    "example_explanation",
)


def _oracle_files(results: BenchResults) -> dict[str, str]:
    files: dict[str, str] = {}
    groups = oracle_groups(results)
    if groups:
        files["oracle_outcomes.csv"] = csv_columns(
            ("experiment", "level", *ORACLE_COLUMNS), _grouped_columns(groups, ORACLE_COLUMNS))
        fields = tuple(OracleSummary.__dataclass_fields__)
        files["oracle_summary.csv"] = csv_text(
            ("experiment", "level", *fields),
            ((e, lvl, *(getattr(s, k) for k in fields))
             for e, lvl, s in oracle_summaries(results)),
        )
    if results.varied_cases:
        files["varied_cases.csv"] = csv_text(
            VARIED_COLUMNS,
            ([getattr(c, k) for k in VARIED_COLUMNS] for c in results.varied_cases),
        )
    return files


def render_files(results: BenchResults) -> dict[str, str]:
    """File name → text of every CSV/JSON this run produces (the cyclic collector paused:
    the tables hold no cycles, and a full collection would walk every result of the run,
    gc_pause.py)."""
    with paused_gc():
        return _render_files(results)


def _render_files(results: BenchResults) -> dict[str, str]:
    files: dict[str, str] = {}
    if "main" in results.experiments:
        files["benchmark_cases.csv"] = csv_text(
            CASE_COLUMNS, ([getattr(c, k) for k in CASE_COLUMNS] for c in results.cases)
        )
        files["benchmark_cases_extended.csv"] = csv_text(
            CASE_COLUMNS + CASE_EXTRA_COLUMNS,
            ([getattr(c, k) for k in CASE_COLUMNS + CASE_EXTRA_COLUMNS] for c in results.cases),
        )
        files["method_comparison.csv"] = csv_text(
            ("seed", "method", "precision_at_2", "recall_at_2"),
            ((o.seed, o.method, o.precision, o.recall) for o in _gt_rows(results.main)),
        )
    if "clutter" in results.experiments:
        levels = sorted(results.clutter)
        files["distractor_robustness_results.csv"] = csv_text(
            ("seed", "extra_distractors", "method", "precision_at_2", "recall_at_2"),
            ((o.seed, int(lv), o.method, o.precision, o.recall)
             for lv in levels for o in _gt_rows(results.clutter[lv])),
        )
        files["distractor_robustness_summary.csv"] = csv_text(
            ("extra_distractors", "method", "precision_at_2", "recall_at_2"),
            ((int(lv), m, *_pr_mean(results.clutter[lv], m))
             for lv in levels for m in _SUMMARY_METHOD_ORDER),
        )
    if "noise" in results.experiments:
        rates = sorted(results.noise)
        files["ontology_noise_results.csv"] = csv_text(
            ("seed", "miss_rate", "precision_at_2", "recall_at_2"),
            sorted(
                ((o.seed, r, o.precision, o.recall)
                 for r in rates for o in _gt_rows(results.noise[r]) if o.method == ONTOLOGY),
                key=lambda t: (t[0], t[1]),
            ),
        )
        files["ontology_noise_summary.csv"] = csv_text(
            ("miss_rate", "precision_at_2", "recall_at_2"),
            ((r, *_pr_mean(results.noise[r], ONTOLOGY)) for r in rates),
        )
    files["summary.json"] = json.dumps(full_summary(results), indent=2)
    files.update(_oracle_files(results))
    files["method_outcomes.csv"] = csv_columns(
        ("experiment", "level", "seed", "method", "gt_size", "precision_at_2", "recall_at_2",
         "base_feasible", "num_predicted", "top_utility", "restores_top1", "restores_top2"),
        _grouped_columns(_outcome_groups(results), OUTCOME_COLUMNS),
    )
    files["metrics_summary.csv"] = csv_text(
        ("experiment", "level", "method", "num_envs", "num_with_gt", "precision_at_2",
         "recall_at_2", "num_infeasible", "feasibility_recovery_top1",
         "feasibility_recovery_top2", "mean_top_utility", "mean_top_gain_feasible"),
        ((e, lvl, s.method, s.num_envs, s.num_with_gt, s.precision_at_2, s.recall_at_2,
          s.num_infeasible, s.recovery_top1, s.recovery_top2, s.mean_top_utility,
          s.mean_top_gain_feasible) for e, lvl, s in method_summaries(results)),
    )
    return files


def _grouped_columns(groups: Sequence[tuple[str, float | None, Sequence[object]]],
                     names: Sequence[str]) -> list[Sequence[Cell]]:
    """The columns experiment, level and ``names`` (attributes) of every record of every
    (experiment, level, records) group, in order."""
    records = [o for _e, _l, outs in groups for o in outs]
    experiments = [e for e, _l, outs in groups for _ in range(len(outs))]
    levels = [lvl for _e, lvl, outs in groups for _ in range(len(outs))]
    if not records:
        return [experiments, levels, *([] for _ in names)]
    if len(names) == 1:
        return [experiments, levels, [getattr(o, names[0]) for o in records]]
    values = list(zip(*map(attrgetter(*names), records), strict=True))
    return [experiments, levels, *values]


#: the attributes of ``Outcome`` that ``method_outcomes.csv`` writes, in its column order
OUTCOME_COLUMNS = ("seed", "method", "gt_size", "precision", "recall", "base_feasible",
                   "num_predicted", "top_utility", "restores_top1", "restores_top2")


def _outcome_groups(results: BenchResults) -> list[tuple[str, float | None, Sequence[Outcome]]]:
    groups: list[tuple[str, float | None, Sequence[Outcome]]] = []
    if "main" in results.experiments:
        groups.append(("main", None, results.main))
    groups += [("clutter", lv, outs) for lv, outs in sorted(results.clutter.items())]
    groups += [("noise", lv, outs) for lv, outs in sorted(results.noise.items())]
    return groups


def write_all(
    results: BenchResults, out: Path, extra: Mapping[str, bytes] | None = None
) -> list[Path]:
    """Write every result file (and ``extra`` binary files, e.g. plots) into ``out``."""
    prepare_out_dir(out)
    files: list[tuple[Path, bytes]] = [
        (out / name, text.encode("utf-8")) for name, text in render_files(results).items()
    ]
    for name, data in (extra or {}).items():
        target = out / name
        try:
            target.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise OutputError(str(target.parent), exc.strerror or str(exc)) from None
        files.append((target, data))
    return write_files(files)

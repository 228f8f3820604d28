"""What a person reads of an explained run: the timeline as JSON, CSV and a PNG plot.

Rows (:func:`rows`) hold per step the time (seconds since the bag's first message), the
timestep, the status, the baseline cost C0 (``None`` for no route), the top factor ("open
door_1") and the sentence. The plot shows the status as coloured bands over time, C0 as a step
line (shaded where there is no route) and the top factor's name wherever it changes.
:func:`write_directory` puts several outputs into one directory atomically.
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import math
import os
import shutil
import tempfile
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Patch

from affordnav.errors import OutputError
from affordnav.explanation.result import Status
from affordnav.explanation.timeline import TimelineStep
from affordnav.writing.atomic import refuse_inputs

TIMELINE_FORMAT = "affordnav-timeline/1"
#: the file that marks a directory as one :func:`write_directory` made (so it may be replaced)
MARKER = ".affordnav-timeline"

STATUS_COLOURS = {
    Status.ROUTE_CLEAR.value: "#2ca02c",
    Status.ROUTE_IMPROVABLE.value: "#ffbf00",
    Status.BLOCKED_EXPLAINED.value: "#d62728",
    Status.BLOCKED_UNEXPLAINED.value: "#555555",
}
STATUS_LABELS = {
    Status.ROUTE_CLEAR.value: "route clear",
    Status.ROUTE_IMPROVABLE.value: "route improvable",
    Status.BLOCKED_EXPLAINED.value: "blocked, explained",
    Status.BLOCKED_UNEXPLAINED.value: "blocked, unexplained",
}
CSV_COLUMNS = ("time", "timestep", "status", "baseline_cost", "top_factor", "sentence",
               "changed")


def row(step: TimelineStep) -> dict[str, Any]:
    """One step of the timeline (JSON-ready; ∞ is None)."""
    e = step.explanation
    top = step.top_factor
    return {
        "time": round(step.seconds, 9),
        "stamp_ns": step.time_ns,
        "timestep": step.timestep,
        "status": e.status.value,
        "baseline_cost": None if math.isinf(e.baseline_cost) else e.baseline_cost,
        "top_factor": step.top_factor_name,
        "top_object": top.candidate.object_id if top else None,
        "top_affordance": top.candidate.affordance if top else None,
        "sentence": e.sentence,
        "changed": step.changed,
        "events": list(step.events),
    }


def rows(steps: Iterable[TimelineStep]) -> list[dict[str, Any]]:
    return [row(s) for s in steps]


def timeline_json(table: Sequence[Mapping[str, Any]], meta: Mapping[str, Any]) -> str:
    """``{"format": "affordnav-timeline/1", <meta>, "steps": [...]}`` as text."""
    doc = {"format": TIMELINE_FORMAT, **meta, "steps": list(table)}
    return json.dumps(doc, indent=1, ensure_ascii=False) + "\n"


def timeline_csv(table: Sequence[Mapping[str, Any]]) -> str:
    """The columns of :data:`CSV_COLUMNS`; no route is ``inf``; RFC 4180 quoting."""
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    w.writerow(CSV_COLUMNS)
    for r in table:
        c0 = r["baseline_cost"]
        w.writerow([f"{r['time']:.3f}", r["timestep"], r["status"],
                    "inf" if c0 is None else f"{c0:g}", r["top_factor"], r["sentence"],
                    "1" if r["changed"] else "0"])
    return out.getvalue()


def timeline_png(table: Sequence[Mapping[str, Any]], title: str, *, dpi: int = 110) -> bytes:
    """The timeline plot as PNG bytes (status bands, C0, top factor names where they change)."""
    fig = Figure(figsize=(11, 4.8))
    FigureCanvasAgg(fig)
    grid = fig.add_gridspec(2, 1, height_ratios=(1, 5), hspace=0.08)
    bands = fig.add_subplot(grid[0])
    ax = fig.add_subplot(grid[1], sharex=bands)
    times = [float(r["time"]) for r in table]
    end = times[-1] + _step_width(times) if times else 1.0
    edges = times[1:] + [end]
    # status bands: one rectangle per run of equal status
    for start, stop, status in _runs(times, edges, [r["status"] for r in table]):
        bands.axvspan(start, stop, color=STATUS_COLOURS.get(status, "#999999"), lw=0)
    bands.set_yticks([])
    bands.set_ylabel("status", rotation=0, ha="right", va="center")
    bands.tick_params(labelbottom=False)
    bands.set_title(title, loc="left", fontsize=10)
    seen = [s for s in STATUS_COLOURS if any(r["status"] == s for r in table)]
    bands.legend(handles=[Patch(color=STATUS_COLOURS[s], label=STATUS_LABELS[s]) for s in seen],
                 loc="lower right", bbox_to_anchor=(1.0, 1.02), ncol=len(seen), fontsize=8,
                 frameon=False)
    # C0 as a step line; where there is no route, a hatched band
    finite = [r["baseline_cost"] for r in table if r["baseline_cost"] is not None]
    top = max(finite) * 1.15 if finite else 1.0
    xs, ys = [], []
    for t, e, r in zip(times, edges, table, strict=True):
        c0 = r["baseline_cost"]
        xs += [t, e]
        ys += [math.nan, math.nan] if c0 is None else [c0, c0]
    ax.plot(xs, ys, color="#1f77b4", lw=1.6, label="baseline cost C0")
    for start, stop, none in _runs(times, edges, [r["baseline_cost"] is None for r in table]):
        if none:
            ax.axvspan(start, stop, facecolor="none", edgecolor="#d62728", hatch="///", lw=0,
                       alpha=0.5)
    if any(r["baseline_cost"] is None for r in table):
        ax.plot([], [], color="#d62728", lw=0, marker="s", markerfacecolor="none",
                label="no route (C0 = ∞)")
    ax.set_ylim(0, top * 1.25)
    ax.set_xlim(times[0] if times else 0.0, end)
    ax.set_xlabel("time since the bag's first message (s)")
    ax.set_ylabel("C0 (cost of the route)")
    ax.grid(True, alpha=0.3)
    # the top factor's name where it changes (labels closer than 2 % of the axis are skipped)
    span = max(end - (times[0] if times else 0.0), 1e-9)
    last_name, last_x = None, -math.inf
    for t, r in zip(times, table, strict=True):
        name = r["top_factor"] or "no factor"
        if name == last_name:
            continue
        last_name = name
        ax.axvline(t, color="#444444", lw=0.6, ls=":")
        if (t - last_x) / span >= 0.02:
            ax.text(t, top * 1.22, name, rotation=90, va="top", ha="left", fontsize=7.5,
                    color="#222222", clip_on=True,
                    bbox={"facecolor": "white", "alpha": 0.8, "lw": 0, "pad": 1.5})
            last_x = t
    ax.plot([], [], color="#444444", lw=0.6, ls=":", label="the top factor changes (its name)")
    ax.legend(loc="upper left", bbox_to_anchor=(0.0, -0.14), ncol=3, fontsize=8,
              frameon=False)
    fig.subplots_adjust(left=0.1, right=0.98, top=0.88, bottom=0.2)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return buf.getvalue()


def _step_width(times: Sequence[float]) -> float:
    if len(times) < 2:
        return 1.0
    return max((times[-1] - times[0]) / (len(times) - 1), 1e-3)


def _runs(starts: Sequence[float], stops: Sequence[float], keys: Sequence[Any]
          ) -> list[tuple[float, float, Any]]:
    out: list[tuple[float, float, Any]] = []
    for a, b, k in zip(starts, stops, keys, strict=True):
        if out and out[-1][2] == k:
            out[-1] = (out[-1][0], b, k)
        else:
            out.append((a, b, k))
    return out


def write_directory(target: str | Path, files: Mapping[str, bytes | Callable[[], bytes]],
                    inputs: Iterable[str | Path] = ()) -> Path:
    """Write ``files`` (relative names → bytes, or a function giving them, called when that
    file is written so that many large files need not be in memory at once) as the directory
    ``target``, atomically.

    Everything is written into a temporary directory beside ``target`` and renamed into place,
    so a reader sees the old directory or the complete new one. An existing ``target`` is
    replaced only if it is empty or was made by this function (it holds :data:`MARKER`);
    anything else is refused (OutputError), and so is a target that is an input or holds one.
    """
    target = Path(target)
    refuse_inputs(target, inputs)
    for src in inputs:
        if Path(src).exists() and target.exists() and Path(src).resolve().is_relative_to(
                target.resolve()):
            raise OutputError(str(target), "the output directory holds an input; refusing")
    parent = target.parent
    if not parent.is_dir():
        raise OutputError(str(target), f"directory {str(parent)!r} does not exist")
    if target.exists() and not target.is_dir():
        raise OutputError(str(target), "exists and is not a directory")
    if target.is_dir() and any(target.iterdir()) and not (target / MARKER).is_file():
        raise OutputError(str(target), "directory exists and was not written by affordnav "
                          f"(no {MARKER}); refusing to replace it")
    try:
        tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".tmp", dir=parent))
    except OSError as exc:
        raise OutputError(str(target), f"cannot write here ({exc.strerror or exc})") from None
    old: Path | None = None
    try:
        for name, content in {**files, MARKER: b"written by affordnav explain --rosbag\n"
                              }.items():
            data = content if isinstance(content, bytes) else content()
            path = tmp / name
            path.parent.mkdir(parents=True, exist_ok=True)
            with open(path, "wb") as fh:
                fh.write(data)
                fh.flush()
                os.fsync(fh.fileno())
        os.chmod(tmp, 0o755)
        if target.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".old", dir=parent))
            os.replace(target, old / "x")
        os.replace(tmp, target)
    except BaseException as exc:
        if old is not None and (old / "x").exists() and not target.exists():
            os.replace(old / "x", target)  # put the previous outputs back
        with contextlib.suppress(OSError):
            shutil.rmtree(tmp)
        if isinstance(exc, OSError):
            raise OutputError(str(target), f"cannot write ({exc.strerror or exc})") from None
        raise
    finally:
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
    return target


__all__ = ["CSV_COLUMNS", "MARKER", "TIMELINE_FORMAT", "row", "rows", "timeline_csv",
           "timeline_json", "timeline_png", "write_directory"]

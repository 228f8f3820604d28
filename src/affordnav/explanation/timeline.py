"""A timeline of explanations: timed scenes in, one explained step per scene out.

Each scene goes through one :class:`~affordnav.explanation.stream.Explainer`: the first is
explained from scratch, every later one by ``Explainer.update`` with only what changed (a new
map or goal rebuilds, as the stream does). A step records when it happened, what changed in
words (``stream.describe``) and whether the explanation's gist (status, sentence, factors)
changed, which is what a person scanning a long run looks for.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Protocol

from affordnav.explanation.result import Explanation, Factor
from affordnav.explanation.stream import Explainer, SceneChange, describe, diff
from affordnav.knowledge.tbox import load_vocabulary
from affordnav.scene.model import Scene

if TYPE_CHECKING:
    from affordnav.rosbag.scenes import ReadOptions


class TimedInput(Protocol):
    """What a timeline step is made from: a scene and the time it stands for
    (``affordnav.rosbag.scenes.TimedScene`` is one)."""

    @property
    def time_ns(self) -> int: ...
    @property
    def seconds(self) -> float: ...
    @property
    def scene(self) -> Scene: ...


@dataclass(frozen=True)
class TimelineStep:
    """One explained moment of a run."""

    timestep: int
    time_ns: int
    seconds: float
    explanation: Explanation
    changes: tuple[SceneChange, ...]
    events: tuple[str, ...]
    changed: bool
    rebuilt: bool
    scene: Scene = field(repr=False, compare=False)

    @property
    def top_factor(self) -> Factor | None:
        return self.explanation.factors[0] if self.explanation.factors else None

    @property
    def top_factor_name(self) -> str:
        """``"open door_1"``: the top factor's verb and object, or ``""`` without factors."""
        f = self.top_factor
        if f is None:
            return ""
        verb = load_vocabulary().affordances[f.candidate.affordance].verb
        return f"{verb} {f.candidate.object_id}"


def _gist(e: Explanation) -> tuple[object, ...]:
    return (e.status, e.sentence, tuple((f.object_id, f.affordance) for f in e.factors))


def explain_timeline(inputs: Iterable[TimedInput], **options: object) -> Iterator[TimelineStep]:
    """Explain timed scenes in order with one stream explainer (``options``: its keywords)."""
    explainer: Explainer | None = None
    for item in inputs:
        scene = item.scene
        if explainer is None:
            explainer = Explainer(scene, **options)  # type: ignore[arg-type]
            yield TimelineStep(scene.timestep, item.time_ns, item.seconds,
                               explainer.explanation, (), (), True, True, scene)
            continue
        before, previous, rebuilds = explainer.scene, explainer.explanation, explainer.rebuilds
        delta = diff(before, scene)
        result = explainer.update(scene)
        if delta is None:
            changes: tuple[SceneChange, ...] = ()
            events: tuple[str, ...] = (_what_changed(before, scene),)
        else:
            changes = tuple(delta)
            events = tuple(describe(c, before, explainer.scene) for c in changes)
        yield TimelineStep(scene.timestep, item.time_ns, item.seconds, result, changes, events,
                           _gist(result) != _gist(previous), explainer.rebuilds != rebuilds,
                           explainer.scene)


def _what_changed(before: Scene, after: Scene) -> str:
    if before.task != after.task and before.map == after.map:
        return f"a new goal {tuple(after.task.goal)}"
    if before.task != after.task:
        return "a new map and a new goal"
    return "the map changed"


@dataclass(frozen=True)
class Timeline:
    """An explained run: its steps and where they came from."""

    source: str
    start_ns: int
    duration_s: float
    steps: tuple[TimelineStep, ...]
    skipped: int
    """moments before the map, pose, goal and objects had all been seen"""

    @property
    def rebuilds(self) -> int:
        """Steps explained from scratch (the first, and each new map or goal)."""
        return sum(s.rebuilt for s in self.steps)


Progress = Callable[[float, float, int], None]
"""``progress(seconds_done, duration_s, steps)``: how far into the bag the run has got."""


def explain_rosbag(
    bag: str | Path,
    read: ReadOptions | None = None,
    *,
    progress: Progress | None = None,
    on_step: Callable[[TimelineStep], None] | None = None,
    **options: object,
) -> Timeline:
    """Explain a recorded run: every timed scene of ``bag`` through one stream explainer.

    ``read`` is an :class:`affordnav.rosbag.scenes.ReadOptions` (topics, ``every``, lethal
    threshold, costmap costs); ``options`` are the explainer's keywords (``top_k``,
    ``profile``, ``connectivity``, ``lam``, ``ranking``, ``beta``, ``validate``).
    ``on_step`` sees each step as it is explained (e.g. to add it to a store). Bad bags raise
    a one-line :class:`affordnav.errors.SceneError` before any step is returned.
    """
    from affordnav.rosbag.scenes import RunReader

    reader = RunReader(bag, read)
    steps: list[TimelineStep] = []
    for step in explain_timeline(reader, **options):
        steps.append(step)
        if on_step is not None:
            on_step(step)
        if progress is not None:
            progress(step.seconds, reader.duration_ns / 1e9, len(steps))
    return Timeline(str(bag), reader.start_ns, reader.duration_ns / 1e9, tuple(steps),
                    reader.skipped)


__all__ = ["Progress", "TimedInput", "Timeline", "TimelineStep", "explain_rosbag",
           "explain_timeline"]

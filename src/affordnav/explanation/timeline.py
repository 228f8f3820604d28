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

from affordnav import arguments
from affordnav.errors import ArgumentError, InvalidScene, SceneError, ValidationFailed
from affordnav.explanation.result import Explanation, Factor
from affordnav.explanation.stream import Explainer, SceneChange, describe, diff
from affordnav.knowledge.base import KnowledgeBase, bundled, or_bundled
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
    top_factor_name: str = ""
    """``"open door_1"``: the top factor's verb (TBox label) and object; ``""`` without one"""

    @property
    def top_factor(self) -> Factor | None:
        return self.explanation.factors[0] if self.explanation.factors else None


def _factor_name(e: Explanation, kb: KnowledgeBase) -> str:
    if not e.factors:
        return ""
    c = e.factors[0].candidate
    return f"{kb.vocabulary.affordances[c.affordance].verb} {c.object_id}"


def _gist(e: Explanation) -> tuple[object, ...]:
    return (e.status, e.sentence, tuple((f.object_id, f.affordance) for f in e.factors))


def explain_timeline(inputs: Iterable[TimedInput], *, kb: KnowledgeBase | None = None,
                     **options: object) -> Iterator[TimelineStep]:
    """Explain timed scenes in order with one stream explainer (``options``: its keywords)."""
    kb = kb or bundled()
    if arguments.is_path(inputs) or not isinstance(inputs, Iterable):
        raise ArgumentError("inputs", f"expected timed scenes, got {arguments.shown(inputs)}")
    explainer: Explainer | None = None
    for i, item in enumerate(inputs):
        scene = getattr(item, "scene", None)
        if not isinstance(scene, Scene) or not all(
                hasattr(item, a) for a in ("time_ns", "seconds")):
            raise ArgumentError(f"inputs[{i}]", "expected a timed scene (time_ns, seconds, "
                                f"scene: affordnav.rosbag.scenes.TimedScene), got "
                                f"{arguments.shown(item)}")
        if explainer is None:
            explainer = Explainer(scene, kb=kb, **options)  # type: ignore[arg-type]
            e = explainer.explanation
            yield TimelineStep(scene.timestep, item.time_ns, item.seconds, e, (), (), True,
                               True, scene, _factor_name(e, kb))
            continue
        before, previous, rebuilds = explainer.scene, explainer.explanation, explainer.rebuilds
        delta = diff(before, scene)
        result = explainer.update(scene)
        if delta is None:
            changes: tuple[SceneChange, ...] = ()
            events: tuple[str, ...] = (_what_changed(before, scene),)
        else:
            changes = tuple(delta)
            events = tuple(describe(c, before, explainer.scene, kb) for c in changes)
        yield TimelineStep(scene.timestep, item.time_ns, item.seconds, result, changes, events,
                           _gist(result) != _gist(previous), explainer.rebuilds != rebuilds,
                           explainer.scene, _factor_name(result, kb))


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
        """Steps explained from scratch (the first, and each new map; a new goal is patched
        into the stream, unless a TBox rule reads the task)."""
        return sum(s.rebuilt for s in self.steps)


Progress = Callable[[float, float, int], None]
"""``progress(seconds_done, duration_s, steps)``: how far into the bag the run has got."""


def explain_rosbag(
    bag: str | Path,
    read: ReadOptions | None = None,
    *,
    progress: Progress | None = None,
    on_step: Callable[[TimelineStep], None] | None = None,
    kb: KnowledgeBase | None = None,
    **options: object,
) -> Timeline:
    """Explain a recorded run: every timed scene of ``bag`` through one stream explainer.

    ``read`` is an :class:`affordnav.rosbag.scenes.ReadOptions` (topics, ``every``, lethal
    threshold, costmap costs); ``options`` are the explainer's keywords (``top_k``,
    ``profile``, ``connectivity``, ``lam``, ``ranking``, ``beta``, ``validate``); ``kb`` the
    knowledge base (default: the bundled TBox and shapes).
    ``on_step`` sees each step as it is explained (e.g. to add it to a store). Bad bags raise
    a one-line :class:`affordnav.errors.SceneError` before any step is returned.
    """
    from affordnav.rosbag.scenes import ReadOptions, RunReader

    bag = arguments.path("bag", bag, "the path of a rosbag2 folder or of its .mcap/.db3 file")
    if read is not None:
        arguments.instance("read", read, ReadOptions,
                           "an affordnav.rosbag.scenes.ReadOptions (topics, every, ...)")
    kb = or_bundled(kb)
    reader = RunReader(bag, read, kb)
    steps: list[TimelineStep] = []
    current: list[TimedInput] = []  # the timed scene being explained (none while reading)

    def scenes() -> Iterator[TimedInput]:
        items = iter(reader)
        while True:
            current.clear()  # an error while reading names the bag's topic already
            item = next(items, None)
            if item is None:
                return
            current.append(item)
            yield item

    try:
        for step in explain_timeline(scenes(), kb=kb, **options):
            steps.append(step)
            if on_step is not None:
                on_step(step)
            if progress is not None:
                progress(step.seconds, reader.duration_ns / 1e9, len(steps))
    except ValidationFailed as exc:
        if not current:
            raise
        raise _at_moment(exc, str(bag), current[0]) from None
    except InvalidScene as exc:  # content no scene may hold (an empty id), named by the scene
        if not current:
            raise
        item = current[0]
        raise SceneError(str(bag), f"at {item.seconds:.3f} s (t={item.scene.timestep}): "
                         f"{exc.reason}") from None
    return Timeline(str(bag), reader.start_ns, reader.duration_ns / 1e9, tuple(steps),
                    reader.skipped)


def _at_moment(exc: ValidationFailed, bag: str, item: TimedInput) -> ValidationFailed:
    """The SHACL lines of one timed scene, each naming the bag, the time and the timestep in
    place of the scene's name (``<bag>: at 2.500 s (t=1): task <…/t001#task> …``)."""
    name = f"{item.scene.name}: "
    where = f"{bag}: at {item.seconds:.3f} s (t={item.scene.timestep}): "
    return ValidationFailed(bag, [where + (m[len(name):] if m.startswith(name) else m)
                                  for m in exc.messages])


__all__ = ["Progress", "TimedInput", "Timeline", "TimelineStep", "explain_rosbag",
           "explain_timeline"]

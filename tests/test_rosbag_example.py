"""examples/rosbag: the committed bag is what its script builds, and explaining it tells the
series example's story (each timestep equal to the series scene explained from scratch)."""

from __future__ import annotations

import importlib.util
from dataclasses import replace
from pathlib import Path

import pytest

from affordnav.explanation.explainer import explain
from affordnav.explanation.timeline import explain_rosbag
from affordnav.rosbag.bag import Bag
from affordnav.rosbag.scenes import ReadOptions
from affordnav.rosbag.topics import read_topics
from tracked import tracked

HERE = Path(__file__).resolve().parent.parent / "examples" / "rosbag"


@pytest.fixture(scope="module")
def build():
    spec = importlib.util.spec_from_file_location("build_rosbag", HERE / "build_rosbag.py")
    assert spec and spec.loader
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def decoded(path: Path) -> list[tuple[str, int, object]]:
    with Bag(path, read_topics(HERE / "topics.yaml")) as bag:
        return [(m.topic, m.time_ns, m.body) for m in bag.messages()]


def test_the_committed_bag_is_what_the_script_builds(build, tmp_path: Path):
    fresh = build.build(tmp_path / "library_run")
    committed, rebuilt = decoded(HERE / "library_run"), decoded(fresh)
    assert len(committed) == len(rebuilt)
    for a, b in zip(committed, rebuilt, strict=True):
        assert a[:2] == b[:2]
        if hasattr(a[2], "values"):
            assert a[2].frame == b[2].frame and (a[2].values == b[2].values).all()
        else:
            assert a[2] == b[2]
    size = sum(f.stat().st_size for f in tracked(HERE / "library_run", recursive=True))
    assert size < 200_000, "keep the example bag small"


def test_each_timestep_is_the_series_scene_explained_from_scratch(build):
    scenes = build.series()
    timeline = explain_rosbag(HERE / "library_run",
                              ReadOptions(topics=read_topics(HERE / "topics.yaml")))
    per_scene = round(build.SECONDS_PER_STEP * build.OBJECTS_HZ)
    assert len(timeline.steps) == len(scenes) * per_scene
    for step in timeline.steps[:: per_scene // 2]:
        scene = scenes[step.timestep // per_scene]
        expected = replace(scene, timestep=step.timestep, name="library_run")
        assert step.explanation == explain(expected), step.timestep

"""Build the joint-explanation example: a chair and a cart in the one corridor to the bookshelf.

The robot stands in the west room; the bookshelf is in the east room; the only way between
them is a corridor through a thick wall (row 3), and a chair and a cart stand in it. No single
change gives the robot a route, so it asks for both. A closed door and a person in the west
room are candidates too, but neither helps. Running this script rewrites ``scene.json`` and
``scene.owl`` beside it and prints the single-change and the joint explanation.

    python3 examples/joint/build_joint.py [OUT_DIR]
"""

from __future__ import annotations

import sys
from pathlib import Path

from affordnav.scene import io
from affordnav.scene.model import GridMap, Heading, Robot, Scene, SceneObject, Task

ROWS = [
    "#############",
    "#...#####...#",
    "#...#####...#",
    "#...........#",
    "#...#####...#",
    "#############",
]


def scene() -> Scene:
    return Scene(
        map=GridMap.from_rows(ROWS),
        robot=Robot((1, 3), Heading.EAST),
        task=Task(start=(1, 3), goal=(11, 3), goal_label="bookshelf"),
        objects=(
            SceneObject("chair_1", "chair", ((5, 3),), {"movable": False}),
            SceneObject("cart_1", "cart", ((7, 3),), {"movable": False}),
            SceneObject("door_1", "door", ((2, 1),), {"openable": False}),
            SceneObject("person_1", "person", ((2, 4),), {"can_step_aside": False}),
        ),
        name="joint_corridor",
    )


def main(out_dir: Path) -> None:
    from affordnav.explanation.explainer import explain
    from affordnav.explanation.joint import explain_joint

    s = scene()
    out_dir.mkdir(parents=True, exist_ok=True)
    io.save(s, out_dir / "scene.json")
    io.save(s, out_dir / "scene.owl")
    single = explain(s)
    print(f"single change: {single.status.value}: {single.sentence}")
    joint = explain_joint(s, max_changes=3)
    print(f"joint:         {joint.status.value}: {joint.sentence}")
    print(f"  members:     {', '.join(f'{m.object_id}/{m.affordance}' for m in joint.members)}")
    print(
        f"  cost:        {joint.baseline_cost} -> {joint.resulting_cost}, "
        f"effort {joint.total_effort}, solver {joint.method}"
    )
    print(f"  route:       {' '.join(f'({x},{y})' for x, y in joint.resulting_path)}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).resolve().parent)

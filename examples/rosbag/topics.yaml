# Topics of examples/rosbag/library_run (Nav2's names; see docs/rosbag.md)
map: /map
pose: /amcl_pose
goal: /goal_pose
objects: /semantic_objects
goal_label: bookshelf

# Every semantic object the robot knows of at one time: a complete snapshot, so an
# object that was in the previous message and is not in this one is gone.

# stamp: when the snapshot was taken; frame_id: the frame of every footprint, which
# must be the map's frame (the frame_id of the nav_msgs/OccupancyGrid, e.g. "map").
std_msgs/Header header

SemanticObject[] objects

"""The ROS 2 message types a bag is read with: the standard ones and ``affordnav_msgs``.

``rosbags`` ships the standard definitions (``nav_msgs/msg/OccupancyGrid``, ``geometry_msgs``,
``tf2_msgs``) per ROS distribution; the ``affordnav_msgs`` types are parsed at run time from
the ``.msg`` files of the interface package in ``ros/affordnav_msgs/msg`` (shipped in the
wheel), the very files a ROS 2 user builds, so a bag that uses them decodes without ROS.
"""

from __future__ import annotations

from functools import cache

from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

from affordnav import resources

PACKAGE = "affordnav_msgs"
#: the message files of the package, in dependency order
MESSAGES = ("AffordanceState", "SemanticObject", "SemanticObjectArray")

OCCUPANCY_GRID = "nav_msgs/msg/OccupancyGrid"
POSE_WITH_COVARIANCE = "geometry_msgs/msg/PoseWithCovarianceStamped"
POSE_STAMPED = "geometry_msgs/msg/PoseStamped"
TF_MESSAGE = "tf2_msgs/msg/TFMessage"
OBJECT_ARRAY = f"{PACKAGE}/msg/SemanticObjectArray"

#: the longest sequence a message may declare (a 2000 x 2000 grid has 4 000 000 cells);
#: rosbags also checks every declared length against the bytes that remain
MAX_SEQUENCE = 4_000_000


def message_texts() -> dict[str, str]:
    """``{"affordnav_msgs/msg/SemanticObject": <.msg text>, ...}`` from the shipped files."""
    directory = resources.ros_msg_dir()
    return {
        f"{PACKAGE}/msg/{name}": (directory / f"{name}.msg").read_text(encoding="utf-8")
        for name in MESSAGES
    }


@cache
def typestore() -> Typestore:
    """ROS 2 Humble's standard types plus ``affordnav_msgs`` (built once per process).

    The standard types used here (OccupancyGrid, poses, TF) have kept their definitions
    since Foxy, so one store reads bags of every current distribution.
    """
    store = get_typestore(Stores.ROS2_HUMBLE)
    store.max_sequence_length = MAX_SEQUENCE
    types = {}
    for name, text in message_texts().items():
        types.update(get_types_from_msg(text, name))
    store.register(types)
    return store


__all__ = [
    "MESSAGES",
    "OBJECT_ARRAY",
    "OCCUPANCY_GRID",
    "PACKAGE",
    "POSE_STAMPED",
    "POSE_WITH_COVARIANCE",
    "TF_MESSAGE",
    "message_texts",
    "typestore",
]

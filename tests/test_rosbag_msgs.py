"""ros/affordnav_msgs is a valid ROS 2 interface package, and its .msg files decode with rosbags."""

from __future__ import annotations

import math
import re
import tomllib
import xml.etree.ElementTree as ET
from pathlib import Path

from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from affordnav import resources
from affordnav.rosbag import messages

ROOT = Path(__file__).resolve().parent.parent
PKG = ROOT / "ros" / "affordnav_msgs"
FIELD_NAME = re.compile(r"^[a-z][a-z0-9]*(_[a-z0-9]+)*$")  # rosidl: lower snake, no "__"
MSG_NAME = re.compile(r"^[A-Z][A-Za-z0-9]*$")  # rosidl: CamelCase


def msg_fields(text: str) -> list[tuple[str, str]]:
    out = []
    for line in text.splitlines():
        line = line.split("#", 1)[0].strip()
        if line:
            typ, name = line.split()[:2]
            out.append((typ, name))
    return out


def test_package_xml_is_format_3_with_the_rosidl_build_dependencies():
    root = ET.parse(PKG / "package.xml").getroot()
    assert root.tag == "package" and root.get("format") == "3"
    assert root.findtext("name") == "affordnav_msgs" == PKG.name
    assert re.fullmatch(r"\d+\.\d+\.\d+", root.findtext("version") or "")
    for tag in ("description", "maintainer", "license"):
        assert (root.findtext(tag) or "").strip(), tag
    assert root.find("maintainer").get("email")  # type: ignore[union-attr]
    build_tools = {e.text for e in root.findall("buildtool_depend")}
    assert {"ament_cmake", "rosidl_default_generators"} <= build_tools
    assert "rosidl_default_runtime" in {e.text for e in root.findall("exec_depend")}
    assert root.findtext("member_of_group") == "rosidl_interface_packages"
    assert root.findtext("export/build_type") == "ament_cmake"
    # every package a message refers to is a dependency
    deps = {e.text for e in root.findall("depend")} | {e.text for e in root.findall(
        "build_depend")}
    used = {typ.split("/")[0] for f in (PKG / "msg").glob("*.msg")
            for typ, _ in msg_fields(f.read_text()) if "/" in typ}
    assert used <= deps, used - deps


def test_cmakelists_generates_exactly_the_shipped_messages():
    text = (PKG / "CMakeLists.txt").read_text()
    assert re.search(r"^project\(affordnav_msgs\)", text, re.M)
    assert "find_package(rosidl_default_generators REQUIRED)" in text
    call = re.search(r"rosidl_generate_interfaces\(\$\{PROJECT_NAME\}(.*?)\)", text, re.S)
    assert call, "rosidl_generate_interfaces(${PROJECT_NAME} ...) is missing"
    listed = re.findall(r'"(msg/[^"]+\.msg)"', call.group(1))
    shipped = sorted(f"msg/{p.name}" for p in (PKG / "msg").glob("*.msg"))
    assert sorted(listed) == shipped
    deps = re.search(r"DEPENDENCIES\s+([^\n)]*)", call.group(1))
    assert deps and set(deps.group(1).split()) == {"std_msgs", "geometry_msgs"}
    for pkg in deps.group(1).split():
        assert f"find_package({pkg} REQUIRED)" in text
    assert text.rstrip().endswith("ament_package()")


def test_message_and_field_names_follow_rosidl():
    for f in (PKG / "msg").glob("*.msg"):
        assert MSG_NAME.match(f.stem), f.name
        fields = msg_fields(f.read_text())
        assert fields, f.name
        for _typ, name in fields:
            assert FIELD_NAME.match(name), (f.name, name)
            assert not name.endswith("_"), (f.name, name)


def test_the_shipped_files_are_the_ones_affordnav_registers():
    assert resources.ros_msg_dir().resolve() == (PKG / "msg").resolve()
    assert set(messages.MESSAGES) == {p.stem for p in (PKG / "msg").glob("*.msg")}
    texts = messages.message_texts()
    for name in messages.MESSAGES:
        assert texts[f"affordnav_msgs/msg/{name}"] == (PKG / "msg" / f"{name}.msg").read_text()


def test_the_wheel_ships_the_msg_files():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())
    include = project["tool"]["hatch"]["build"]["targets"]["wheel"]["force-include"]
    assert include["ros/affordnav_msgs/msg"] == "affordnav/_data/ros/affordnav_msgs/msg"
    assert any(d.startswith("rosbags") for d in project["project"]["dependencies"])


def test_rosbags_parses_every_msg_file_on_a_fresh_store():
    store = get_typestore(Stores.ROS2_HUMBLE)
    types = {}
    for name in messages.MESSAGES:
        text = (PKG / "msg" / f"{name}.msg").read_text()
        parsed = get_types_from_msg(text, f"affordnav_msgs/msg/{name}")
        assert f"affordnav_msgs/msg/{name}" in parsed
        types.update(parsed)
    store.register(types)
    assert [f for f, _ in store.fielddefs["affordnav_msgs/msg/SemanticObject"][1]] == [
        "id", "type", "footprint", "affordances"]
    assert store.hash_rihs01("affordnav_msgs/msg/SemanticObjectArray").startswith("RIHS01_")


def test_a_message_round_trips_through_cdr():
    store = messages.typestore()
    t = store.types
    state = t["affordnav_msgs/msg/AffordanceState"]
    msg = t["affordnav_msgs/msg/SemanticObjectArray"](
        header=t["std_msgs/msg/Header"](
            stamp=t["builtin_interfaces/msg/Time"](sec=12, nanosec=3), frame_id="map"),
        objects=[t["affordnav_msgs/msg/SemanticObject"](
            id="door_1", type="door",
            footprint=t["geometry_msgs/msg/Polygon"](points=[
                t["geometry_msgs/msg/Point32"](x=1.0, y=2.0, z=0.0),
                t["geometry_msgs/msg/Point32"](x=1.5, y=2.0, z=0.0)]),
            affordances=[state(name="openable", fulfilled=False, probability=0.25),
                         state(name="other", fulfilled=True, probability=math.nan)])])
    raw = store.serialize_cdr(msg, messages.OBJECT_ARRAY)
    back = store.deserialize_cdr(raw, messages.OBJECT_ARRAY)
    obj = back.objects[0]
    assert (back.header.frame_id, obj.id, obj.type) == ("map", "door_1", "door")
    assert [(p.x, p.y) for p in obj.footprint.points] == [(1.0, 2.0), (1.5, 2.0)]
    assert obj.affordances[0].probability == 0.25 and math.isnan(obj.affordances[1].probability)

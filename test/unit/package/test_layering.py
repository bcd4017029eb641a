"""The rooms' import rule, read from the source (ast): which room may import which.

model/ imports no other room; sim/ and features/ import model/ only (never each other);
experiments/ may import model/, sim/ and features/; only ros/ imports ros/, and only ros/
imports rospy, rosbag, actionlib, dynamic_reconfigure or generated message classes.

The unit tests follow the same rule by room: a test under test/unit/<room>/ imports what
<room> may (test/unit/features/controller/ is features/). The other test rooms: system/
(behaviour across rooms, in-process) imports what experiments/ may; package/ and tools/ (the
tree, its manifest and its scripts) may import every room and generated messages; the shared
helpers at test/unit/ import what experiments/ may. No test outside test/unit/ros/ imports
rospy, rosbag, actionlib or the other ROS libraries.
"""
import ast
from pathlib import Path

import pytest

PACKAGE_DIR = Path(__file__).resolve().parents[3] / "src" / "panda_sim"
UNIT_DIR = Path(__file__).resolve().parents[1]
ROOMS = ("model", "sim", "features", "experiments", "ros")
ALLOWED = {
    "model": {"model"},
    "sim": {"model", "sim"},
    "features": {"model", "features"},
    "experiments": {"model", "sim", "features", "experiments"},
    "ros": set(ROOMS),
}
ROS_ONLY_MODULES = ("rospy", "rosbag", "actionlib", "dynamic_reconfigure", "rosgraph",
                    "roslaunch", "genpy", "tf", "tf2_ros")
#: generated code: <pkg>.msg / <pkg>.srv / <pkg>.cfg (panda_sim's own, the vendors', std_msgs ...)
GENERATED_SUFFIXES = (".msg", ".srv", ".cfg")


def imported_modules(tree):
    """Every absolute module name an import statement names (``from a import b`` gives a.b too)."""
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield node.lineno, alias.name
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            yield node.lineno, node.module
            for alias in node.names:
                yield node.lineno, f"{node.module}.{alias.name}"


def room_of_module(name):
    parts = name.split(".")
    if parts[0] != "panda_sim" or len(parts) < 2:
        return None
    return parts[1]


#: the test rooms that are no source room: what each may import (rooms, generated messages)
TEST_ROOMS = {
    "system": (ALLOWED["experiments"], False),
    "package": (set(ROOMS), True),
    "tools": (set(ROOMS), True),
}


def violations(source, room, allowed=None, generated_ok=None):
    """The forbidden imports of one module's source, as readable lines: ``room``'s rule, or
    the rooms ``allowed`` and whether generated messages are (``generated_ok``)."""
    allowed = ALLOWED[room] if allowed is None else allowed
    generated_ok = room == "ros" if generated_ok is None else generated_ok
    found = []
    for lineno, name in imported_modules(ast.parse(source)):
        top = name.split(".")[0]
        generated = any(name.endswith(s) or s + "." in name for s in GENERATED_SUFFIXES)
        ros_library = top in ROS_ONLY_MODULES
        if room != "ros" and (ros_library or not generated_ok and (
                generated or top.endswith("_msgs") or top.endswith("_srvs"))):
            found.append(f"line {lineno}: imports {name} (ROS code belongs in ros/)")
            continue
        target = room_of_module(name)
        if target is None or generated:
            continue
        if target not in ROOMS:
            if name.count(".") == 1 and target not in ("msg", "srv", "cfg"):
                found.append(f"line {lineno}: imports {name}, which is in no room")
            continue
        if target not in allowed:
            found.append(f"line {lineno}: {room}/ imports {name} ({target}/)")
    return found


def room_of_test(rel):
    """The test room of a file under test/unit (``rel`` relative to it): its source room, a
    room of TEST_ROOMS, or "" for the shared helpers at the top."""
    return rel.parts[0] if len(rel.parts) > 1 else ""


def violations_of_test(source, test_room):
    """The forbidden imports of one unit test's source (see the module's docstring)."""
    if test_room in ROOMS:
        return violations(source, test_room)
    allowed, generated_ok = TEST_ROOMS.get(test_room, (ALLOWED["experiments"], False))
    return violations(source, test_room or "helpers", allowed, generated_ok)


def modules():
    return sorted(p for p in PACKAGE_DIR.rglob("*.py"))


def test_every_module_is_in_a_room():
    loose = [p.name for p in PACKAGE_DIR.glob("*.py") if p.name != "__init__.py"]
    assert not loose, f"modules outside the rooms {ROOMS}: {loose}"
    assert sorted(d.name for d in PACKAGE_DIR.iterdir()
                  if d.is_dir() and d.name != "__pycache__") == sorted(ROOMS)


@pytest.mark.parametrize("path", modules(), ids=lambda p: str(p.relative_to(PACKAGE_DIR)))
def test_imports_follow_the_rooms(path):
    rel = path.relative_to(PACKAGE_DIR)
    room = rel.parts[0] if len(rel.parts) > 1 else "model"   # the package's __init__: no imports
    assert not violations(path.read_text(encoding="utf-8"), room), \
        f"{rel}: " + "; ".join(violations(path.read_text(encoding="utf-8"), room))


def unit_tests():
    return sorted(p for p in UNIT_DIR.rglob("*.py"))


def test_every_test_room_is_a_source_room_or_says_what_it_holds():
    rooms = {d.name for d in UNIT_DIR.iterdir() if d.is_dir() and (d / "__init__.py").is_file()}
    assert rooms == set(ROOMS) | set(TEST_ROOMS)
    for d in rooms:
        assert ast.get_docstring(ast.parse((UNIT_DIR / d / "__init__.py").read_text())), d


@pytest.mark.parametrize("path", unit_tests(), ids=lambda p: str(p.relative_to(UNIT_DIR)))
def test_unit_tests_import_what_their_room_may(path):
    rel = path.relative_to(UNIT_DIR)
    found = violations_of_test(path.read_text(encoding="utf-8"), room_of_test(rel))
    assert not found, f"test/unit/{rel}: " + "; ".join(found)


@pytest.mark.parametrize("room, source, expected", [
    ("sim", "from panda_sim.features.paths import CubicPath\n", "sim/ imports"),
    ("features", "import panda_sim.sim.plants\n", "features/ imports"),
    ("model", "from panda_sim.sim import world\n", "model/ imports"),
    ("experiments", "from panda_sim.ros import reproduce\n", "experiments/ imports"),
    ("features", "import rospy\n", "ROS code"),
    ("sim", "from panda_sim.msg import RobotState\n", "ROS code"),
    ("experiments", "import rosbag\n", "ROS code"),
    ("model", "from geometry_msgs.msg import Pose\n", "ROS code"),
    ("features", "def f():\n    from dynamic_reconfigure.server import Server\n", "ROS code"),
    ("sim", "from panda_sim import loose_module\n", "in no room"),
    # test rooms (a source room's tests follow its rule; "": the shared helpers)
    ("system", "from panda_sim.ros import state_messages\n", "system/ imports"),
    ("system", "import rosbag\n", "ROS code"),
    ("tools", "import actionlib\n", "ROS code"),
    ("", "import rospy\n", "ROS code"),
])
def test_a_forbidden_edge_is_named(room, source, expected):
    found = violations_of_test(source, room)
    assert found and expected in found[0], found


@pytest.mark.parametrize("room, source", [
    ("sim", "from panda_sim.model.panda_model import N_JOINTS\n"),
    ("experiments", "from panda_sim.features import paths\nfrom panda_sim.sim import plants\n"),
    ("ros", "import rospy\nfrom panda_sim.msg import RobotState\nfrom panda_sim.ros import params\n"),
    ("features", "import numpy as np\nfrom panda_sim.model import cubic\n"),
    ("system", "from panda_sim.experiments import inprocess\nfrom panda_sim.sim import plants\n"),
    ("tools", "from franka_msgs.msg import Errors\nfrom panda_sim.ros import params\n"),
])
def test_allowed_edges_pass(room, source):
    assert violations_of_test(source, room) == []


def private_reaches(source):
    """``(line, expression)`` of each reach into another object's private member (``x._name``
    where ``x`` is not ``self`` or ``cls``; dunders aside)."""
    found = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Attribute) and node.attr.startswith("_") \
                and not node.attr.startswith("__") \
                and not (isinstance(node.value, ast.Name) and node.value.id in ("self", "cls")):
            found.append((node.lineno, ast.unparse(node)))
    return found


@pytest.mark.parametrize("path", sorted((PACKAGE_DIR / "ros").glob("*.py")), ids=lambda p: p.name)
def test_the_shell_reaches_into_no_private_member(path):
    found = private_reaches(path.read_text(encoding="utf-8"))
    assert not found, f"ros/{path.name} reaches into private members: {found}"


def test_a_private_reach_is_named():
    assert private_reaches("def f(node, t):\n    self._own = node._clock(t)\n") == \
        [(2, "node._clock")]

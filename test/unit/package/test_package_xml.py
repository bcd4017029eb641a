"""package.xml's run dependencies against what the ROS shell imports: every ROS package a
module of src/panda_sim/ros imports is a ``<depend>`` or ``<exec_depend>`` of package.xml, and
package.xml declares no ROS Python package nothing imports (launch-only and build-only
dependencies are listed below)."""
import ast
import sys
from pathlib import Path
from xml.etree import ElementTree

import pytest

ROOT = Path(__file__).resolve().parents[3]
sys.path.insert(0, str(ROOT / "tools"))
from vendor_msgs import VENDOR_PACKAGES  # noqa: E402

#: imported by ros/ but no ROS package: this package itself and plain Python libraries
NOT_ROS = {"panda_sim", "numpy"}
#: run dependencies no Python module imports: launch files' nodes and message generation
NOT_IMPORTED = {"message_runtime", "robot_state_publisher", "rviz", "actionlib_msgs"}


def imported_packages(sources):
    """The top-level modules the given Python sources import (absolute imports only)."""
    found = set()
    for source in sources:
        for node in ast.walk(ast.parse(source)):
            if isinstance(node, ast.Import):
                found.update(a.name.split(".")[0] for a in node.names)
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                found.add(node.module.split(".")[0])
    return found


def ros_packages(modules):
    """The imported modules that are ROS packages: not the standard library, not
    :data:`NOT_ROS`, not a message package tools/vendor_msgs.py generates in the workspace."""
    return {m for m in modules if m not in sys.stdlib_module_names and m not in NOT_ROS
            and m not in VENDOR_PACKAGES}


def run_dependencies(package_xml_text):
    root = ElementTree.fromstring(package_xml_text)
    return {e.text.strip() for tag in ("depend", "exec_depend", "run_depend")
            for e in root.findall(tag)}


@pytest.fixture(scope="module")
def shell_imports():
    return ros_packages(imported_packages(
        p.read_text(encoding="utf-8") for p in sorted((ROOT / "src/panda_sim/ros").glob("*.py"))))


@pytest.fixture(scope="module")
def declared():
    return run_dependencies((ROOT / "package.xml").read_text(encoding="utf-8"))


def test_every_ros_import_is_a_run_dependency(shell_imports, declared):
    missing = sorted(shell_imports - declared)
    assert not missing, f"package.xml lacks <exec_depend> for {missing} (imported by ros/)"


def test_no_run_dependency_is_left_over(shell_imports, declared):
    unused = sorted(declared - shell_imports - NOT_IMPORTED)
    assert not unused, f"package.xml declares {unused}, which nothing in ros/ imports"


def test_the_check_sees_a_missing_dependency():
    modules = imported_packages(["import rospy\nfrom nav_msgs.msg import Path\nimport json\n"
                                 "import numpy as np\nfrom franka_msgs.msg import Errors\n"])
    assert ros_packages(modules) == {"rospy", "nav_msgs"}
    assert ros_packages(modules) - run_dependencies(
        "<package><exec_depend>rospy</exec_depend></package>") == {"nav_msgs"}

"""tools/check_fri's pieces that need no franka_ros_interface checkout (none can be had on this
machine): the Python path it builds from a checkout's layout, the script's environment, its
report, and the stand-ins the ArmInterface script installs before importing FRI."""
import importlib.machinery
import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]


def _load(name, path):
    loader = importlib.machinery.SourceFileLoader(name, str(path))
    spec = importlib.util.spec_from_loader(name, loader)
    module = importlib.util.module_from_spec(spec)
    loader.exec_module(module)
    return module


check_fri = _load("check_fri", ROOT / "tools" / "check_fri")


def fake_checkout(root):
    for marker in check_fri.FRI_MARKERS:
        (root / marker).parent.mkdir(parents=True, exist_ok=True)
        (root / marker).write_text("")
    (root / "franka_core_msgs" / "msg").mkdir(parents=True)   # message packages: left out
    return root


def test_the_python_path_is_fri_s_python_packages_without_its_message_packages(tmp_path):
    checkout = fake_checkout(tmp_path / "franka_ros_interface")
    path = check_fri.fri_python_path(checkout)
    assert path == [checkout.resolve() / d for d in ("franka_interface/src", "franka_tools/src",
                                                     "franka_interface/src/franka_interface")]
    assert not any("msgs" in str(p) for p in path)


def test_a_directory_that_is_no_checkout_or_lies_inside_panda_sim_is_refused(tmp_path):
    with pytest.raises(check_fri.CheckoutError, match="arm.py"):
        check_fri.fri_python_path(tmp_path)
    with pytest.raises(check_fri.CheckoutError, match="not a directory"):
        check_fri.fri_python_path(tmp_path / "nothing")
    with pytest.raises(check_fri.CheckoutError, match="inside panda_sim"):
        check_fri.fri_python_path(ROOT / "tools")


def test_the_script_environment_puts_fri_first_and_keeps_the_workspace(tmp_path):
    env = check_fri.script_env({"PYTHONPATH": "/ws/devel/lib/python3/dist-packages", "X": "1"},
                               [tmp_path / "a", tmp_path / "b"], "http://localhost:12345")
    assert env["PYTHONPATH"] == f"{tmp_path}/a:{tmp_path}/b:/ws/devel/lib/python3/dist-packages"
    assert env["ROS_MASTER_URI"] == "http://localhost:12345" and env["X"] == "1"


def test_the_report_is_read_from_the_script_s_lines():
    lines = ["STUB franka_moveit: MoveIt ...", "[INFO] noise", "PASS ArmInterface()",
             "FAIL move_to_neutral(): RuntimeError: 2e-3 rad", "PASS endpoint_pose()"]
    passed, failed, stubbed = check_fri.summarize(lines)
    assert passed == ["ArmInterface()", "endpoint_pose()"]
    assert failed == ["move_to_neutral(): RuntimeError: 2e-3 rad"]
    assert stubbed == ["franka_moveit: MoveIt ..."]


STUB_PROBE = r"""
import sys
sys.path.insert(0, {tools!r})
import check_fri_script as s
stubbed = s.install_stubs(report=lambda line: None)
print("STUBBED", sorted(stubbed))
from franka_moveit import PandaMoveGroupInterface
try:
    PandaMoveGroupInterface()
except RuntimeError:
    print("MOVEIT raises")
from franka_moveit.utils import create_pose_msg
try:
    create_pose_msg([0, 0, 0], [1, 0, 0, 0])
except RuntimeError:
    print("MOVEIT UTILS raise")
from rospy_message_converter import message_converter
from franka_msgs.msg import Errors
d = message_converter.convert_ros_message_to_dictionary(Errors())
print("ERRORS", len(d), any(d.values()))
from future.utils import iteritems
print("ITERITEMS", sorted(iteritems({{"b": 2, "a": 1}})))
from franka_msgs.srv import SetEEFrame, SetForceTorqueCollisionBehavior
print("VENDORED SRV", SetEEFrame._md5sum)
from franka_msgs.srv import SetSomethingNotVendored
try:
    SetSomethingNotVendored()
except RuntimeError:
    print("SRV raises")
import franka_msgs.msg
print("REAL MSG", Errors._md5sum)
print("REAL SRV", SetForceTorqueCollisionBehavior._md5sum)
from franka_control.srv import SetForceTorqueCollisionBehavior as Old, SetFullCollisionBehavior
print("OLD NAME", Old is SetForceTorqueCollisionBehavior)
import rospy
rospy.ServiceProxy("/franka_ros_interface/franka_control/set_full_collision_behavior",
                   SetFullCollisionBehavior)
print("PROXY builds")
"""


def test_the_stubs_stand_in_for_what_fri_imports_and_leave_the_vendored_messages_alone():
    probe = STUB_PROBE.format(tools=str(ROOT / "tools"))
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                         timeout=60)
    assert out.returncode == 0, out.stderr
    lines = out.stdout.splitlines()
    stubbed = eval(next(line for line in lines if line.startswith("STUBBED"))[8:])
    assert {"franka_moveit", "franka_msgs.srv"} <= set(stubbed)
    assert "MOVEIT raises" in lines and "SRV raises" in lines
    assert "ITERITEMS [('a', 1), ('b', 2)]" in lines
    assert "MOVEIT UTILS raise" in lines
    errors = next(line for line in lines if line.startswith("ERRORS")).split()
    assert int(errors[1]) > 10 and errors[2] == "False"   # every flag, none set
    from franka_msgs.msg import Errors
    assert f"REAL MSG {Errors._md5sum}" in lines
    # the one service panda_sim serves is the vendored type, under FRI's old import too
    assert "REAL SRV b1e592d1b6960bc05e6e3cba1eb02349" in lines
    assert "OLD NAME True" in lines and "PROXY builds" in lines
    # franka_msgs 0.7.1's other services are vendored too: kept, not replaced by stand-ins
    assert "VENDORED SRV 1e4ea5c444c20450d45357b4d238129b" in lines

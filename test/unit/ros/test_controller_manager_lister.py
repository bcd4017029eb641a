"""controller_manager_msgs.utils as the vendored package provides it (franka_ros_interface
imports it): which parameter namespaces are controller configurations (no ROS master)."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[3] / "tools" / "vendored"))

from controller_manager_lister import controller_names_from_params  # noqa: E402

PARAMS = ["/position_joint_trajectory_controller/type",
          "/position_joint_trajectory_controller/joints",
          "/panda_simulator/effort_joint_torque_controller/type",
          "/panda_controller/workspace_region/type",
          "/robot_config/joint_names",
          "/type",
          "/franka_gripper/type"]


def test_the_configurations_directly_below_the_namespace_are_listed_once_in_order():
    assert controller_names_from_params(PARAMS + PARAMS[:1], "/") == [
        "position_joint_trajectory_controller", "franka_gripper"]
    assert controller_names_from_params(PARAMS, "") == [
        "position_joint_trajectory_controller", "franka_gripper"]


def test_a_namespace_lists_its_own_children_only():
    assert controller_names_from_params(PARAMS, "/panda_simulator") == [
        "effort_joint_torque_controller"]
    assert controller_names_from_params(PARAMS, "/panda_simulator/") == [
        "effort_joint_torque_controller"]
    assert controller_names_from_params(PARAMS, "/nowhere") == []

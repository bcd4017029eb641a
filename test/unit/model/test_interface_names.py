"""The names contract: panda_simulator's, franka_ros_interface's and franka_ros's names spelled
out literally (from panda_simulator v1.0.0's node graph, franka_ros_interface v0.7.1-dev's
sources and franka_ros 0.7.1), against :mod:`panda_sim.model.interface_names`, so that a typo
there cannot pass; and the nodes take their names from that module only.
"""
import ast
from pathlib import Path

import pytest

from panda_sim.model import interface_names as names
from panda_sim.model.interface_names import RobotNames, in_namespace, private, robot_root

SRC = Path(__file__).resolve().parents[3] / "src" / "panda_sim"

ROBOT = RobotNames()

#: panda_simulator's topics and services (its node graph)
PANDA_SIMULATOR = [
    (ROBOT.robot_state, "/panda_simulator/custom_franka_state_controller/robot_state"),
    (ROBOT.tip_state, "/panda_simulator/custom_franka_state_controller/tip_state"),
    (ROBOT.joint_states, "/joint_states"),
    (ROBOT.tf_joint_states, "/tf_joint_states"),
    (ROBOT.state_joint_states, "/panda_simulator/custom_franka_state_controller/joint_states"),
    (ROBOT.joint_limits, "/panda_simulator/joint_limits"),
    (ROBOT.joint_commands, "/panda_simulator/motion_controller/arm/joint_commands"),
    (ROBOT.joint_command_timeout, "/panda_simulator/motion_controller/arm/joint_command_timeout"),
    (ROBOT.set_speed_ratio, "/panda_simulator/arm/set_speed_ratio"),
    (names.SIM_ESTOP, "/sim_estop"),
    (names.APPLY_BODY_WRENCH, "/gazebo/apply_body_wrench"),
    (names.CLEAR_BODY_WRENCHES, "/gazebo/clear_body_wrenches"),
    (names.SIMULATOR_NAMESPACE, "panda_simulator"),
]

#: what franka_ros_interface's ArmInterface, RobotEnable, GripperInterface and its
#: controller-manager and collision-behaviour interfaces look up in simulation
FRANKA_ROS_INTERFACE = [
    (ROBOT.in_root(names.LIST_CONTROLLERS), "/controller_manager/list_controllers"),
    (ROBOT.in_root(names.SWITCH_CONTROLLER), "/controller_manager/switch_controller"),
    (ROBOT.in_root(names.LOAD_CONTROLLER), "/controller_manager/load_controller"),
    (ROBOT.in_root(names.UNLOAD_CONTROLLER), "/controller_manager/unload_controller"),
    (ROBOT.in_root(names.LIST_CONTROLLER_TYPES), "/controller_manager/list_controller_types"),
    (ROBOT.in_root(names.RELOAD_CONTROLLER_LIBRARIES),
     "/controller_manager/reload_controller_libraries"),
    (ROBOT.controllers_config, "/controllers_config"),
    (ROBOT.follow_joint_trajectory,
     "/position_joint_trajectory_controller/follow_joint_trajectory"),
    (ROBOT.error_recovery[1], "/panda_simulator/franka_control/error_recovery"),
    (ROBOT.collision_behavior[0],
     "/franka_ros_interface/franka_control/set_force_torque_collision_behavior"),
    (ROBOT.gripper_joint_states, "/franka_gripper/joint_states"),
]

#: franka_ros 0.7.1 (franka_control, franka_gripper), at the robot's root
FRANKA_ROS = [
    (ROBOT.error_recovery[0], "/franka_control/error_recovery"),
    (ROBOT.franka_control("set_force_torque_collision_behavior"),
     "/franka_control/set_force_torque_collision_behavior"),
    (ROBOT.franka_control("set_full_collision_behavior"),
     "/franka_control/set_full_collision_behavior"),
    (ROBOT.franka_control("set_load"), "/franka_control/set_load"),
    (ROBOT.franka_control("set_EE_frame"), "/franka_control/set_EE_frame"),
    (ROBOT.franka_control("set_K_frame"), "/franka_control/set_K_frame"),
    (ROBOT.franka_control("set_joint_impedance"), "/franka_control/set_joint_impedance"),
    (ROBOT.franka_control("set_cartesian_impedance"), "/franka_control/set_cartesian_impedance"),
    (ROBOT.franka_states, "/franka_state_controller/franka_states"),
    (ROBOT.franka_f_ext, "/franka_state_controller/F_ext"),
    (ROBOT.franka_joint_states, "/franka_state_controller/joint_states"),
    (ROBOT.franka_joint_states_desired, "/franka_state_controller/joint_states_desired"),
    (ROBOT.gripper_action, "/franka_gripper/gripper_action"),
    (names.EQUILIBRIUM_POSE, "/equilibrium_pose"),
    (names.IMPEDANCE_EQUILIBRIUM_POSE, "/cartesian_impedance_example_controller/equilibrium_pose"),
    (names.COMPLIANCE_PARAM_SERVER, "/dynamic_reconfigure_compliance_param_node"),
    (ROBOT.gripper + names.GRIPPER_HOMING, "/franka_gripper/homing"),
    (ROBOT.gripper + names.GRIPPER_GRASP, "/franka_gripper/grasp"),
    (ROBOT.gripper + names.GRIPPER_MOVE, "/franka_gripper/move"),
    (ROBOT.gripper + names.GRIPPER_STOP, "/franka_gripper/stop"),
]

#: panda_sim's own names (launch files, RViz configs, the docs and the experiments use them)
PANDA_SIM = [
    (ROBOT.applied_wrench, "/panda_simulator/applied_wrench"),
    (ROBOT.reset_arm, "/panda_simulator/reset"),
    (private(names.SIMULATOR_NODE, names.PAUSE), "/panda_simulator/pause"),
    (private(names.SIMULATOR_NODE, names.RESUME), "/panda_simulator/resume"),
    (private(names.SIMULATOR_NODE, names.STEP), "/panda_simulator/step"),
    (names.OBSTACLES, "/panda_sim/obstacles"),
    (names.CONTROLLER_MARKERS, "/panda_sim/markers"),
    (names.CLOCK, "/clock"),
    (names.DIAGNOSTICS, "/diagnostics"),
    (names.RUN_MARKER, "/reproduce/run"),
    (private(names.CONTROLLER_NODE, names.GOAL), "/panda_controller/goal"),
    (private(names.CONTROLLER_NODE, names.PATH), "/panda_controller/path"),
    (private(names.CONTROLLER_NODE, names.EVENTS), "/panda_controller/events"),
    (private(names.CONTROLLER_NODE, names.FORCE_DETECTED), "/panda_controller/force/detected"),
    (private(names.CONTROLLER_NODE, names.FORCE_FILTERED), "/panda_controller/force/filtered"),
    (private(names.CONTROLLER_NODE, names.law_mode("compliance")),
     "/panda_controller/compliance/mode"),
    (private(names.CONTROLLER_NODE, names.COMPLIANCE_PROFILE),
     "/panda_controller/compliance/profile"),
    (private(names.CONTROLLER_NODE, names.RESET_CONTROLLER), "/panda_controller/reset"),
    (private(names.CONTROLLER_NODE, names.CLEAR_STOP), "/panda_controller/clear_stop"),
    (private(names.CONTROLLER_NODE, names.RESTART_PATH), "/panda_controller/restart_path"),
]


@pytest.mark.parametrize("ours, theirs", PANDA_SIMULATOR + FRANKA_ROS_INTERFACE + FRANKA_ROS
                         + PANDA_SIM, ids=lambda v: v if v.startswith("/") else None)
def test_a_name_is_spelled_as_upstream(ours, theirs):
    assert ours == theirs


def test_a_named_robot_lives_under_its_root():
    r = RobotNames("robot1")
    assert robot_root("/robot1/") == r.root == "/robot1/"
    assert r.robot_state == "/robot1/panda_simulator/custom_franka_state_controller/robot_state"
    assert r.joint_states == "/robot1/joint_states"
    assert r.tf_joint_states == "/robot1/tf_joint_states"
    assert r.robot_estop == "/robot1/sim_estop"
    assert r.gripper_joint_states == "/robot1/franka_gripper/joint_states"
    assert r.error_recovery == ("/robot1/franka_control/error_recovery",
                                "/robot1/panda_simulator/franka_control/error_recovery")
    assert RobotNames("", "/my_ns/").ns == "/my_ns/"


def test_a_client_namespace_stays_relative():
    assert in_namespace("panda_simulator", names.ROBOT_STATE) == \
        "panda_simulator/custom_franka_state_controller/robot_state"
    assert in_namespace("/robot1/panda_simulator/", names.JOINT_COMMANDS) == \
        "/robot1/panda_simulator/motion_controller/arm/joint_commands"


#: the calls whose first argument is a topic, service, action or parameter name
NAMED_CALLS = {"Publisher", "Subscriber", "Service", "ServiceProxy", "ActionServer",
               "SimpleActionServer", "SimpleActionClient", "wait_for_service",
               "wait_for_message", "state_topic_publisher", "get_param"}


def literal_names(source):
    """``(line, text)`` of each string literal in the name argument of a :data:`NAMED_CALLS`
    call, but for a bare ``"~"`` (a private name's prefix) and parameter lookups of the node's
    own ``~parameters``."""
    found = []
    for node in ast.walk(ast.parse(source)):
        if not (isinstance(node, ast.Call) and node.args):
            continue
        f = node.func
        called = f.attr if isinstance(f, ast.Attribute) else getattr(f, "id", "")
        if called not in NAMED_CALLS:
            continue
        for sub in ast.walk(node.args[0]):
            if isinstance(sub, ast.Constant) and isinstance(sub.value, str) and sub.value != "~":
                if called == "get_param" and (sub.value.startswith("~") or sub.value == "/use_sim_time"):
                    continue
                found.append((node.lineno, sub.value))
    return found


@pytest.mark.parametrize("path", sorted((SRC / "ros").glob("*.py")), ids=lambda p: p.name)
def test_the_nodes_spell_no_name_themselves(path):
    found = literal_names(path.read_text(encoding="utf-8"))
    assert not found, f"{path.name}: names spelled in place (use interface_names): {found}"


def test_a_name_spelled_in_place_is_found():
    source = ('import rospy\nrospy.Publisher(ns + "joint_states", X)\n'
              'rospy.Service("~" + names.PAUSE, Y, f)\nrospy.get_param("~robots", [])\n'
              'rospy.Subscriber(f"/{n}/sim_estop", Z, g)\n')
    assert literal_names(source) == [(2, "joint_states"), (5, "/"), (5, "/sim_estop")]

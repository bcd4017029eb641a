"""config/panda_simulator.yaml (panda_simulator's robot parameters) agrees with the model and
the simulator's parameters."""
import os
import pathlib
import xml.etree.ElementTree as ET

import yaml

from panda_sim.sim.parameters import SIM_DEFAULTS

ROOT = os.path.join(os.path.dirname(__file__), "..", "..", "..")


def _load_yaml(relative):
    with open(os.path.join(ROOT, relative)) as f:
        return yaml.safe_load(f)


def test_panda_simulator_parameters_match_the_model():
    """config/panda_simulator.yaml (panda_simulator's robot parameters) says what panda_model
    says: one neutral pose (also the start pose of sim.yaml and sim.launch), one set of
    limits, the joint names."""
    from panda_sim.model.panda_model import (ARM_JOINT_NAMES, FINGER_JOINT_NAMES, NEUTRAL_Q_RAD,
                                       PANDA_LIMITS)
    params = _load_yaml("config/panda_simulator.yaml")
    robot = params["robot_config"]
    assert params["SIMULATOR_"] is True
    assert robot["joint_names"] == list(ARM_JOINT_NAMES)
    assert robot["arm_id"] == "panda"
    assert [robot["neutral_pose"][n] for n in ARM_JOINT_NAMES] == NEUTRAL_Q_RAD.tolist()
    assert set(robot["neutral_pose"]) == set(ARM_JOINT_NAMES)
    assert SIM_DEFAULTS["initial_joint_positions"] == NEUTRAL_Q_RAD.tolist()
    assert _load_yaml("config/sim.yaml")["initial_joint_positions"] == NEUTRAL_Q_RAD.tolist()
    joints = robot["joint_config"]
    for key, values in (("joint_acceleration_limit", PANDA_LIMITS.ddq_max_radps2),
                        ("joint_velocity_limit", PANDA_LIMITS.dq_max_radps),
                        ("joint_effort_limit", PANDA_LIMITS.tau_max_nm)):
        assert [joints[key][n] for n in ARM_JOINT_NAMES] == values.tolist(), key
    for key, values in (("lower", PANDA_LIMITS.q_min_rad), ("upper", PANDA_LIMITS.q_max_rad)):
        limits = joints["joint_position_limit"][key]
        assert [limits[n] for n in ARM_JOINT_NAMES] == values.tolist(), key
    gripper = params["gripper_config"]
    assert gripper["joint_names"] == list(FINGER_JOINT_NAMES)
    assert gripper["default_speed"] == 0.1
    assert gripper["default_grasp_epsilon"] == {"inner": 0.005, "outer": 0.005}
    assert set(params["controllers_config"]) == {"position_controller", "torque_controller",
                                                 "velocity_controller", "default_controller"}


def test_panda_simulator_parameters_are_loaded_at_the_root_by_sim_launch():
    """sim.launch loads the file at the root; nothing franka_ros_interface would misread
    (MoveIt's semantic description, a root /X/type it would list as a controller); the gripper
    address that makes GripperInterface wait for the gripper actions, which the simulator
    serves (panda_sim.ros.gripper_actions)."""
    root = ET.parse(os.path.join(ROOT, "launch/sim.launch")).getroot()
    loads = [r.get("file") for r in root.findall("rosparam") if r.get("command") == "load"]
    assert "$(find panda_sim)/config/panda_simulator.yaml" in loads
    params = _load_yaml("config/panda_simulator.yaml")
    assert "robot_description_semantic" not in params
    assert set(params["franka_gripper"]) == {"robot_ip"}
    assert (pathlib.Path(ROOT) / "src/panda_sim/ros/gripper_actions.py").is_file()
    assert not any(isinstance(v, dict) and "type" in v for v in params.values())
